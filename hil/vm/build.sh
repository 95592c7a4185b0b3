#!/usr/bin/env bash
# hil/vm/build.sh - build (or reuse) the HIL guest: a Debian kernel that has
# SocketCAN modules, plus a busybox initramfs whose /init (hil/vm/init) loads
# virtio, 9p and CAN modules, mounts the host root and runs one job.
#
# Why: the host kernel here (and on many CI runners and containers) is built
# without CAN, so vcan0 cannot exist natively. hil/run-with-vcan boots this
# guest under QEMU/TCG when that is the case. See docs/hil-vm.md.
#
# Everything lands in ${HAAC_VM_DIR:-<repo>/build/vm}; a second run only checks
# a stamp (hash of this script, hil/vm/init, busybox, the module list and the
# kernel package) and returns in well under a second.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
out=${HAAC_VM_DIR:-$repo/build/vm}

# Modules the guest needs; their dependencies are added from modules.dep and
# the load order follows `modprobe --show-depends`. can_dev is a dependency of
# vcan in 6.1; vxcan (a veth-like CAN pair), bcm (python-can's send_periodic),
# isotp, gw and j1939 are cheap and let HIL tests use them too.
MODULE_ROOTS="virtio_pci virtio_console virtio_rng 9pnet_virtio 9p
can can_raw can_bcm can_isotp can_gw can_j1939 can_dev vcan vxcan"
METAPKG=linux-image-amd64

orig_args=("$@")
quiet=0
refresh=0
force=0

usage() {
    cat <<EOF
usage: hil/vm/build.sh [--refresh] [--force] [--quiet]

Builds or reuses the QEMU guest used by hil/run-with-vcan when the host
kernel has no vcan:
  1. resolves the Debian metapackage $METAPKG (from the local apt lists) to
     its concrete kernel package, e.g. linux-image-6.1.0-N-amd64,
  2. downloads it with 'apt-get download', unpacks it with 'dpkg -x' and runs
     'depmod -b' on it,
  3. extracts the ELF kernel (vmlinux) from the bzImage when the kernel can
     PVH-boot (saves ~4.5 s of TCG decompression per boot),
  4. packs an initramfs: busybox-static, hil/vm/init and the virtio, 9p,
     CAN and vcan modules (MODULE_ROOTS in this script, plus dependencies).
Output: $out/guest/{vmlinux or vmlinuz,initramfs.cpio,guest.env}; the deb is kept in
$out/dl. A second run only checks a stamp.

  --refresh   run 'apt-get update' first (pick up a newer kernel)
  --force     rebuild the initramfs even when the stamp matches
  --quiet     print nothing when the cached guest is up to date
  -h, --help  this text

Environment:
  HAAC_VM_DIR         cache directory (default <repo>/build/vm)
  HAAC_VM_KERNEL_PKG  use this kernel package instead of resolving $METAPKG
                      (e.g. linux-image-6.1.0-58-amd64)
Needs: apt-get, dpkg, kmod (depmod, modprobe), cpio, busybox-static;
'apt-get update' needs root. Install them with: bash mk/bootstrap.sh
EOF
}

say() { printf 'vm-build: %s\n' "$*" >&2; }
die() { printf 'vm-build: error: %s\n' "$*" >&2; exit 1; }

while [ $# -gt 0 ]; do
    case $1 in
        --refresh) refresh=1 ;;
        --force) force=1 ;;
        --quiet|-q) quiet=1 ;;
        -h|--help) usage; exit 0 ;;
        *) usage >&2; die "unknown argument: $1" ;;
    esac
    shift
done

need() {  # need TOOL PACKAGE
    command -v "$1" >/dev/null 2>&1 || die "$1 missing (Debian package $2): run bash mk/bootstrap.sh"
}
need apt-get apt
need apt-cache apt
need dpkg dpkg
need depmod kmod
need modprobe kmod
need cpio cpio
need sha256sum coreutils
need flock util-linux

# busybox-static installs /bin/busybox; a dynamic busybox would not run in
# the initramfs (no libc there), so insist on the static one.
busybox=${HAAC_VM_BUSYBOX:-/bin/busybox}
[ -x "$busybox" ] || die "busybox missing ($busybox; Debian package busybox-static): run bash mk/bootstrap.sh"
if command -v file >/dev/null 2>&1 && ! file -L "$busybox" | grep -q 'statically linked'; then
    die "$busybox is not statically linked: install busybox-static (bash mk/bootstrap.sh)"
fi

mkdir -p "$out/dl" "$out/kernel" "$out/guest"
exec 9>"$out/.lock"
flock 9    # one build at a time; concurrent runners wait here
rm -rf "$out"/kernel/.unpack.* "$out"/kernel/*.new "$out"/guest/.stage.* "$out"/guest/*.new   # a killed build's leftovers

guest_env=$out/guest/guest.env
have_guest=0
if [ -f "$guest_env" ] && [ -f "$out/guest/initramfs.cpio" ] \
   && { [ -f "$out/guest/vmlinux" ] || [ -f "$out/guest/vmlinuz" ]; }; then
    have_guest=1
fi

apt_update() {
    if [ "$(id -u)" -ne 0 ]; then
        say "apt-get update needs root; skipped"
        return 1
    fi
    say "apt-get update"
    apt-get update -qq >&2
}

# Prints "PACKAGE VERSION" of the concrete kernel, or nothing. apt-cache takes
# about a second here (no pkgcache.bin in this image), so the answer is cached
# in $out/resolved together with a fingerprint of the apt lists and of
# HAAC_VM_KERNEL_PKG; it is asked again only when those change.
lists_fingerprint() {
    local d
    d=$(apt-config shell d Dir::State::lists/d 2>/dev/null | sed -n "s/^d='\(.*\)'$/\1/p")
    { echo "${HAAC_VM_KERNEL_PKG:-}"; ls -l --time-style=+%s "${d:-/var/lib/apt/lists/}" 2>/dev/null; } \
        | sha256sum | cut -d' ' -f1
}
resolve_kernel() {
    local fp pkg ver line
    fp=$(lists_fingerprint)
    if [ -f "$out/resolved" ] && [ "$(cut -d' ' -f1 "$out/resolved")" = "$fp" ]; then
        cut -d' ' -f2- "$out/resolved"
        return 0
    fi
    if [ -n "${HAAC_VM_KERNEL_PKG:-}" ]; then
        pkg=$HAAC_VM_KERNEL_PKG
        ver=$(apt-cache show --no-all-versions "$pkg" 2>/dev/null | sed -n 's/^Version: //p' | head -n1)
    else
        # The candidate's Depends names the concrete package and its exact
        # version: "Depends: linux-image-6.1.0-58-amd64 (= 6.1.194-1)".
        line=$(apt-cache show --no-all-versions "$METAPKG" 2>/dev/null | sed -n 's/^Depends: //p' | head -n1 \
               | tr ',|' '\n\n' | sed 's/^[[:space:]]*//' \
               | grep -E '^linux-image-[0-9][^[:space:]]*-amd64[[:space:]]*\(=' | head -n1 || true)
        pkg=${line%%[[:space:]]*}
        ver=$(printf '%s\n' "$line" | sed -n 's/.*(=[[:space:]]*\([^)[:space:]]*\)).*/\1/p')
    fi
    [ -n "$pkg" ] && [ -n "$ver" ] || return 0
    echo "$fp $pkg $ver" > "$out/resolved"
    printf '%s %s\n' "$pkg" "$ver"
}

[ "$refresh" = 1 ] && { apt_update || true; }
resolved=$(resolve_kernel)
if [ -z "$resolved" ] && [ "$have_guest" = 0 ] && [ "$refresh" = 0 ]; then
    # A fresh machine or container may have empty apt lists.
    apt_update || true
    resolved=$(resolve_kernel)
fi
if [ -z "$resolved" ]; then
    if [ "$have_guest" = 1 ] && [ -z "${HAAC_VM_KERNEL_PKG:-}" ]; then
        say "warning: apt does not know $METAPKG (no apt lists? offline?); using the cached guest"
        # shellcheck disable=SC1090
        . "$guest_env"
        [ "$quiet" = 1 ] || say "guest up to date: kernel $HAAC_VM_KVER ($HAAC_VM_KPKG $HAAC_VM_KPKG_VERSION)"
        exit 0
    fi
    die "kernel package not found: apt knows no ${HAAC_VM_KERNEL_PKG:-$METAPKG} (run 'apt-get update' as root; is a Debian amd64 mirror configured?)"
fi
kpkg=${resolved% *}
kpkg_ver=${resolved#* }
kver=${kpkg#linux-image-}

init=$here/init
[ -f "$init" ] || die "missing $init"
want=$( { cat "${BASH_SOURCE[0]}" "$init" "$here/extract_vmlinux.py" "$busybox"; echo "$MODULE_ROOTS $kpkg $kpkg_ver"; } | sha256sum | cut -d' ' -f1)

if [ "$force" = 0 ] && [ "$have_guest" = 1 ] && [ "$(sed -n 's/^HAAC_VM_STAMP=//p' "$guest_env")" = "'$want'" ]; then
    [ "$quiet" = 1 ] || say "guest up to date: kernel $kver ($kpkg $kpkg_ver), $out/guest"
    exit 0
fi

# ---- 1. the kernel: download, unpack, depmod, keep vmlinuz + the modules ----
kdir=$out/kernel/${kpkg}_$kpkg_ver
roots_hash=$( { echo "$MODULE_ROOTS"; cat "$here/extract_vmlinux.py"; } | sha256sum | cut -d' ' -f1)
if [ ! -f "$kdir/.complete" ] || [ "$(cat "$kdir/.complete")" != "$roots_hash" ]; then
    deb=$(ls "$out/dl/${kpkg}_${kpkg_ver//:/%3a}_"*.deb 2>/dev/null | head -n1 || true)
    if [ -z "$deb" ]; then
        say "downloading $kpkg $kpkg_ver (apt-get download)"
        # Sandbox::User=root: root downloads into a directory _apt cannot
        # write, which would only produce a warning.
        if ! (cd "$out/dl" && apt-get download -q -o APT::Sandbox::User=root "$kpkg=$kpkg_ver" >&2); then
            # The security archive drops superseded versions: refresh and retry once.
            if apt_update && resolved=$(resolve_kernel) && [ -n "$resolved" ] && [ "$resolved" = "$kpkg $kpkg_ver" ]; then
                (cd "$out/dl" && apt-get download -q -o APT::Sandbox::User=root "$kpkg=$kpkg_ver" >&2) || true
            elif [ -n "$resolved" ]; then
                say "apt now serves ${resolved}; re-run"
                exec 9>&-
                exec "${BASH_SOURCE[0]}" "${orig_args[@]}"
            fi
        fi
        deb=$(ls "$out/dl/${kpkg}_${kpkg_ver//:/%3a}_"*.deb 2>/dev/null | head -n1 || true)
        if [ -z "$deb" ]; then
            if [ "$have_guest" = 1 ]; then
                say "warning: could not download $kpkg $kpkg_ver; using the cached guest"
                exit 0
            fi
            die "kernel package not downloadable: $kpkg $kpkg_ver (apt-get download failed; network or mirror?)"
        fi
    fi
    say "unpacking $(basename "$deb")"
    tree=$(mktemp -d "$out/kernel/.unpack.XXXXXX")
    trap 'rm -rf "$tree"' EXIT
    dpkg -x "$deb" "$tree"
    [ -f "$tree/boot/vmlinuz-$kver" ] || die "$deb has no boot/vmlinuz-$kver: not a kernel image package?"
    [ -d "$tree/lib/modules/$kver" ] || die "$deb has no lib/modules/$kver"
    depmod -b "$tree" "$kver"
    rm -rf "$kdir.new"
    mkdir -p "$kdir.new/modules"
    cp "$tree/boot/vmlinuz-$kver" "$kdir.new/vmlinuz"
    cp "$tree/boot/config-$kver" "$kdir.new/config" 2>/dev/null || true
    # The bzImage decompresses itself slowly under TCG (~4.5 s); a PVH-capable
    # kernel boots from its ELF image directly (docs/hil-vm.md).
    if grep -qx 'CONFIG_PVH=y' "$kdir.new/config" 2>/dev/null && command -v python3 >/dev/null 2>&1; then
        python3 "$here/extract_vmlinux.py" "$kdir.new/vmlinuz" "$kdir.new/vmlinux" \
            || { say "warning: no vmlinux extracted; booting the bzImage (slower)"; rm -f "$kdir.new/vmlinux"; }
    fi
    # Dependency closure in load order, de-duplicated, builtins skipped.
    : > "$kdir.new/load.order"
    for m in $MODULE_ROOTS; do
        deps=$(modprobe -d "$tree" -S "$kver" --show-depends "$m" 2>&1) \
            || die "module $m not in $kpkg: $deps"
        while read -r kind path _; do
            [ "$kind" = insmod ] || continue    # "builtin NAME": nothing to load
            name=$(basename "$path")
            case $name in
                *.ko) cp "$path" "$kdir.new/modules/$name" ;;
                *.ko.xz) name=${name%.xz}; xz -dc "$path" > "$kdir.new/modules/$name" ;;
                *.ko.gz) name=${name%.gz}; gzip -dc "$path" > "$kdir.new/modules/$name" ;;
                *.ko.zst) name=${name%.zst}; need zstd zstd; zstd -qdc "$path" > "$kdir.new/modules/$name" ;;
                *) die "unexpected module file $path" ;;
            esac
            grep -qxF "$name" "$kdir.new/load.order" || echo "$name" >> "$kdir.new/load.order"
        done <<<"$deps"
    done
    echo "$roots_hash" > "$kdir.new/.complete"
    rm -rf "$kdir"
    mv "$kdir.new" "$kdir"
    rm -rf "$tree"
    trap - EXIT
    # Keep only the current kernel and its deb.
    for d in "$out/kernel"/*; do
        [ "$d" = "$kdir" ] || rm -rf "$d"
    done
    for f in "$out/dl"/*.deb; do
        [ -e "$f" ] && [ "$f" != "$deb" ] && rm -f "$f"
    done
fi

# ---- 2. the initramfs ----
say "packing initramfs (busybox, hil/vm/init, $(wc -l < "$kdir/load.order") modules)"
stage=$(mktemp -d "$out/guest/.stage.XXXXXX")
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,sbin,dev,proc,sys,tmp,ctl,mnt/root,lib/modules}
cp "$busybox" "$stage/bin/busybox"
for applet in $("$busybox" --list); do
    [ "$applet" = busybox ] || ln -s busybox "$stage/bin/$applet"
done
cp "$init" "$stage/init"
chmod 0755 "$stage/init"
cp "$kdir"/modules/*.ko "$kdir/load.order" "$stage/lib/modules/"
(cd "$stage" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc --quiet -R 0:0) > "$out/guest/initramfs.cpio.new"
boot=vmlinuz
[ -f "$kdir/vmlinux" ] && boot=vmlinux
# Renames only: a runner that is starting QEMU right now opens either the old
# or the new file, never a missing one.
if [ ! "$kdir/$boot" -ef "$out/guest/$boot" ]; then
    ln -f "$kdir/$boot" "$out/guest/$boot.new" 2>/dev/null || cp "$kdir/$boot" "$out/guest/$boot.new"
    mv -f "$out/guest/$boot.new" "$out/guest/$boot"
fi
mv -f "$out/guest/initramfs.cpio.new" "$out/guest/initramfs.cpio"
rm -rf "$stage"
trap - EXIT
cat > "$guest_env.new" <<EOF
# Written by hil/vm/build.sh; read by hil/run-with-vcan.
HAAC_VM_KVER='$kver'
HAAC_VM_KPKG='$kpkg'
HAAC_VM_KPKG_VERSION='$kpkg_ver'
HAAC_VM_BOOT='$boot'
HAAC_VM_STAMP='$want'
EOF
mv "$guest_env.new" "$guest_env"
say "guest ready: kernel $kver ($kpkg $kpkg_ver), $out/guest"
