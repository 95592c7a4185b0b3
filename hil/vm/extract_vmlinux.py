#!/usr/bin/env python3
"""Extract the uncompressed ELF kernel (vmlinux) from an x86 bzImage.

Why: under TCG the bzImage's own XZ decompressor takes about 4.5 s of the
guest's boot. A kernel built with CONFIG_PVH=y (Debian's is) can instead be
given to QEMU as the ELF image, which QEMU loads directly through the PVH
entry point. The payload is found by its compression magic; each candidate
offset is decompressed until one yields an ELF file.

usage: extract_vmlinux.py BZIMAGE OUTPUT   (exit 1 if no payload is found)
"""
import gzip
import lzma
import struct
import sys
import zlib

ELF_MAGIC = b"\x7fELF"
PVH_NOTE_TYPE = 18  # XEN_ELFNOTE_PHYS32_ENTRY


def _xz(data):
    return lzma.LZMADecompressor(format=lzma.FORMAT_XZ).decompress(data)


def _lzma(data):
    return lzma.LZMADecompressor(format=lzma.FORMAT_ALONE).decompress(data)


def _gzip(data):
    return zlib.decompressobj(16 + zlib.MAX_WBITS).decompress(data)


# zstd and lz4 are not in the standard library; Debian's x86 kernels use XZ.
CODECS = [
    (b"\xfd7zXZ\x00", _xz),
    (b"\x1f\x8b\x08", _gzip),
    (b"\x5d\x00\x00", _lzma),
]


def has_pvh_note(elf):
    """True if the ELF has a Xen PHYS32_ENTRY note (so QEMU can PVH-boot it)."""
    if elf[4] != 2 or elf[5] != 1:  # 64-bit little endian only
        return False
    phoff, = struct.unpack_from("<Q", elf, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", elf, 0x36)
    for i in range(phnum):
        p_type, _, p_offset, _, _, p_filesz = struct.unpack_from(
            "<IIQQQQ", elf, phoff + i * phentsize)
        if p_type != 4:  # PT_NOTE
            continue
        pos, end = p_offset, p_offset + p_filesz
        while pos + 12 <= end:
            namesz, descsz, ntype = struct.unpack_from("<III", elf, pos)
            name = elf[pos + 12:pos + 12 + namesz].rstrip(b"\0")
            if name == b"Xen" and ntype == PVH_NOTE_TYPE:
                return True
            pos += 12 + ((namesz + 3) & ~3) + ((descsz + 3) & ~3)
    return False


def extract(image):
    for magic, decode in CODECS:
        start = 0
        while True:
            off = image.find(magic, start)
            if off < 0:
                break
            start = off + 1
            try:
                out = decode(image[off:])
            except (lzma.LZMAError, zlib.error, gzip.BadGzipFile, EOFError):
                continue
            if out.startswith(ELF_MAGIC):
                return out
    return None


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    with open(argv[1], "rb") as f:
        image = f.read()
    elf = extract(image)
    if elf is None:
        print(f"extract_vmlinux: no ELF payload found in {argv[1]}", file=sys.stderr)
        return 1
    if not has_pvh_note(elf):
        print(f"extract_vmlinux: the kernel in {argv[1]} has no PVH entry note", file=sys.stderr)
        return 1
    with open(argv[2], "wb") as f:
        f.write(elf)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
