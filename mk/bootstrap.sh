#!/usr/bin/env bash
# Install what `make test` and `make demo` need on a Debian machine:
#   1. Debian packages listed in mk/debian-packages.txt that are missing
#      (apt-get; as root, or through sudo when it is available),
#   2. a virtual environment in .venv from host/requirements.txt (pinned),
#      with the host package installed in editable mode.
# Idempotent: a second run only checks. Set HAAC_SKIP_APT=1 to skip step 1.
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf 'bootstrap: %s\n' "$*"; }

pkgs=$(sed -e 's/#.*//' mk/debian-packages.txt | awk 'NF {print $1}')
if [ "${HAAC_SKIP_APT:-0}" != "1" ] && command -v dpkg-query >/dev/null 2>&1; then
    missing=()
    for p in $pkgs; do
        if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
            missing+=("$p")
        fi
    done
    if [ ${#missing[@]} -gt 0 ]; then
        say "installing Debian packages: ${missing[*]}"
        sudo=""
        if [ "$(id -u)" -ne 0 ]; then
            if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
                say "need root (or sudo) to install: ${missing[*]}" >&2; exit 1
            fi
        fi
        export DEBIAN_FRONTEND=noninteractive
        $sudo apt-get update -qq
        $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
        say "Debian packages installed"
    else
        say "Debian packages present"
    fi
fi

py=${PYTHON:-python3}
stamp=.venv/.haac-requirements
want=$(cat host/requirements.txt host/pyproject.toml 2>/dev/null | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    say "creating .venv from host/requirements.txt"
    "$py" -m venv .venv
    .venv/bin/python -m pip install -q --upgrade pip >/dev/null
    .venv/bin/python -m pip install -q -r host/requirements.txt
    if [ -f host/pyproject.toml ]; then
        if ! .venv/bin/python -m pip install -q --no-deps --no-build-isolation -e host \
                >.venv/.haac-install.log 2>&1; then
            cat .venv/.haac-install.log >&2; exit 1
        fi
    fi
    echo "$want" > "$stamp"
    say ".venv ready"
else
    say ".venv up to date"
fi
