#!/usr/bin/env bash
# cmocka-cross.sh - fetch cmocka's Debian source package and cross-build it for
# the emulated Cortex-M targets of `make target-test`.
#
#   bash mk/cmocka-cross.sh OUTDIR [CROSS_COMPILE]
#
# Produces (idempotent; a second run only checks the stamp):
#   OUTDIR/include/cmocka.h
#   OUTDIR/armv7e-m+fp/libcmocka.a   -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
#   OUTDIR/armv7-m/libcmocka.a       -mcpu=cortex-m3 -mfloat-abi=soft
#
# Why this way: Debian ships cmocka only for the host, and no other registry
# this project can reach serves it; the source package is served by the same
# Debian mirrors as the binaries. apt-get verifies the downloaded files against
# the signed Sources index. Third-party code stays under OUTDIR (build/), never
# in the repository. cmocka is one C file, so it is compiled directly with a
# config.h written here for newlib (no CMake run, no host probing that would
# describe the wrong machine). Debian's only patch touches the documentation
# build, so the upstream tarball is used as is.
#
# Environment: CMOCKA_SRC_TARBALL=path uses a local cmocka_*.orig.tar.xz
# instead of downloading (offline machines).
set -euo pipefail

out=${1:?usage: cmocka-cross.sh OUTDIR [CROSS_COMPILE]}
cross=${2:-arm-none-eabi-}
cc="${cross}gcc"
ar="${cross}ar"
version=1.1.5
say() { printf 'cmocka-cross: %s\n' "$*"; }

mkdir -p "$out"
out=$(cd "$out" && pwd)
stamp="$out/.stamp"
want="cmocka $version $("$cc" -dumpfullversion 2>/dev/null || "$cc" -dumpversion) $(sha256sum "$0" | cut -c1-16)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] &&
   [ -f "$out/armv7e-m+fp/libcmocka.a" ] && [ -f "$out/armv7-m/libcmocka.a" ]; then
    exit 0
fi

# ---- 1. the source tarball ----
src="$out/src"
mkdir -p "$src"
tarball=$(ls "$src"/cmocka_"$version"*.orig.tar.* 2>/dev/null | head -n1 || true)
if [ -z "$tarball" ] && [ -n "${CMOCKA_SRC_TARBALL:-}" ]; then
    cp "$CMOCKA_SRC_TARBALL" "$src/" && tarball="$src/$(basename "$CMOCKA_SRC_TARBALL")"
fi
if [ -z "$tarball" ]; then
    # A private deb-src list for the running release, so the system's apt
    # configuration is neither needed nor touched.
    codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
    codename=${codename:-bookworm}
    apt_dir="$out/apt"
    mkdir -p "$apt_dir/lists/partial"
    # the mirror the system already uses, else Debian's default
    mirror=$(grep -hs '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null |
             awk '{print $2}' | grep -v security | grep '/debian/\?$' | head -n1 || true)
    mirror=${mirror:-http://deb.debian.org/debian}
    cat > "$apt_dir/sources.list" <<EOF
deb-src $mirror $codename main
EOF
    aptopts=(-o "Dir::Etc::SourceList=$apt_dir/sources.list" -o "Dir::Etc::SourceParts=/dev/null"
             -o "Dir::State::Lists=$apt_dir/lists" -o "APT::Sandbox::User=root")
    say "fetching cmocka's Debian source ($codename)"
    apt-get "${aptopts[@]}" -qq update
    (cd "$src" && apt-get "${aptopts[@]}" -qq source --download-only cmocka >/dev/null)
    tarball=$(ls "$src"/cmocka_*.orig.tar.* 2>/dev/null | grep -v '\.asc$' | head -n1 || true)
    if [ -z "$tarball" ]; then
        say "apt-get source gave no cmocka tarball in $src" >&2
        exit 1
    fi
fi
rm -rf "$src/tree"
mkdir -p "$src/tree"
tar -xf "$tarball" -C "$src/tree" --strip-components=1
got=$(sed -n 's/^project(cmocka VERSION \([0-9.]*\).*/\1/p' "$src/tree/CMakeLists.txt")
if [ "$got" != "$version" ]; then
    say "expected cmocka $version, the tarball is ${got:-unknown}" >&2
    exit 1
fi

# ---- 2. config.h for newlib on bare metal ----
# No TLS (no thread pointer on bare metal), no clock_gettime (no wall clock
# under semihosting that means anything), no strsignal; signal() exists in
# newlib but no signal is ever raised on the target.
mkdir -p "$out/include"
cat > "$out/config.h" <<'EOF'
/* cmocka configuration for arm-none-eabi + newlib (written by mk/cmocka-cross.sh) */
#define HAVE_ASSERT_H 1
#define HAVE_INTTYPES_H 1
#define HAVE_MALLOC_H 1
#define HAVE_MEMORY_H 1
#define HAVE_SETJMP_H 1
#define HAVE_SIGNAL_H 1
#define HAVE_STDARG_H 1
#define HAVE_STDDEF_H 1
#define HAVE_STDINT_H 1
#define HAVE_STDIO_H 1
#define HAVE_STDLIB_H 1
#define HAVE_STRINGS_H 1
#define HAVE_STRING_H 1
#define HAVE_SYS_TYPES_H 1
#define HAVE_TIME_H 1
#define HAVE_UNISTD_H 1
#define HAVE_CALLOC 1
#define HAVE_EXIT 1
#define HAVE_FPRINTF 1
#define HAVE_SNPRINTF 1
#define HAVE_VSNPRINTF 1
#define HAVE_FREE 1
#define HAVE_LONGJMP 1
#define HAVE_MALLOC 1
#define HAVE_MEMCPY 1
#define HAVE_MEMSET 1
#define HAVE_PRINTF 1
#define HAVE_SETJMP 1
#define HAVE_SIGNAL 1
#define HAVE_STRCMP 1
#define HAVE_STRCPY 1
#define WORDS_SIZEOF_VOID_P 4
EOF
cp "$src/tree/include/cmocka.h" "$out/include/"

# ---- 3. one library per architecture ----
build_one() {
    local name=$1; shift
    local dir="$out/$name"
    mkdir -p "$dir"
    "$cc" "$@" -mthumb -std=gnu99 -O2 -g -ffunction-sections -fdata-sections \
        -DHAVE_CONFIG_H -I"$out" -I"$src/tree/include" \
        -c "$src/tree/src/cmocka.c" -o "$dir/cmocka.o"
    rm -f "$dir/libcmocka.a"
    "$ar" rcs "$dir/libcmocka.a" "$dir/cmocka.o"
    say "built $dir/libcmocka.a"
}
build_one "armv7e-m+fp" -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
build_one "armv7-m" -mcpu=cortex-m3 -mfloat-abi=soft
echo "$want" > "$stamp"
