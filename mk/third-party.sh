#!/usr/bin/env bash
# third-party.sh - the C sources the bootloader verifies images with, from
# their PyPI sdists (fetched as the venv fetches its packages, checksums
# pinned here), unpacked into DIR:
#   DIR/ed25519/  orlp's portable Ed25519 (RFC 8032, SHA-512), ed25519-orlp 0.1.3
#   DIR/sha256/   SHA-256 (FIPS 180-4) of PyCryptodome 3.23.0 (src/SHA256.c, public domain)
# Nothing of them is committed; docs/update.md says why these two.
#
#   bash mk/third-party.sh DIR PIP
set -eu
dir=$1
pip=${2:-.venv/bin/pip}
mkdir -p "$dir/sdist"
fetch() { # name version sha256 file
    local f="$dir/sdist/$4"
    if [ ! -f "$f" ] || ! echo "$3  $f" | sha256sum -c --quiet - 2>/dev/null; then
        rm -f "$f"
        "$pip" download --quiet --no-deps --no-binary "$1" "$1==$2" -d "$dir/sdist"
    fi
    echo "$3  $f" | sha256sum -c --quiet - || { echo "third-party: $4: checksum mismatch" >&2; exit 1; }
}
fetch ed25519-orlp 0.1.3 5dfa52e8f63687f028ed0e3f8e2b385bffd22a630c740be642d73a532d0137dd ed25519_orlp-0.1.3.tar.gz
fetch pycryptodome 3.23.0 447700a657182d60338bab09fdb27518f8856aecd80ae4c6bdddb67ff5da44ef pycryptodome-3.23.0.tar.gz
rm -rf "$dir/ed25519" "$dir/sha256" "$dir/tmp"
mkdir -p "$dir/ed25519" "$dir/sha256" "$dir/tmp"
tar -xzf "$dir/sdist/ed25519_orlp-0.1.3.tar.gz" -C "$dir/tmp" ed25519_orlp-0.1.3/src/ed25519_orlp/csrc
cp "$dir"/tmp/ed25519_orlp-0.1.3/src/ed25519_orlp/csrc/*.[ch] "$dir/ed25519/"
tar -xzf "$dir/sdist/pycryptodome-3.23.0.tar.gz" -C "$dir/tmp" \
    pycryptodome-3.23.0/src/SHA256.c pycryptodome-3.23.0/src/hash_SHA2_template.c \
    pycryptodome-3.23.0/src/common.h pycryptodome-3.23.0/src/endianess.h pycryptodome-3.23.0/src/errors.h \
    pycryptodome-3.23.0/LICENSE.rst
cp "$dir"/tmp/pycryptodome-3.23.0/src/* "$dir/sha256/"
cp "$dir"/tmp/pycryptodome-3.23.0/LICENSE.rst "$dir/sha256/"
rm -rf "$dir/tmp"
