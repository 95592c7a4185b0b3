"""``haac image``: make keys, sign, verify and show signed firmware images (docs/update.md)."""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

from haac import image as im
from haac.errors import UsageError

NAME = "image"
HELP = "signed firmware images: keygen, sign, verify, info"
DESCRIPTION = ("Signed firmware images for the bootloader (docs/update.md). 'keygen' makes an Ed25519 key pair "
               "(PEM); 'sign' wraps the binaries of the slots (linked for slot A and slot B) into one .himg file "
               "with a header, SHA-256 and signature each; 'verify' checks every image of a file against a public "
               "key (exit 1 on a bad one); 'info' prints the headers (Markdown or --json).")


def _int(text: str) -> int:
    try:
        return int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got '{text}'") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``haac image`` on parser `p`."""
    sub = p.add_subparsers(dest="image_what", metavar="{keygen,sign,verify,slot,info}", parser_class=type(p))
    k = sub.add_parser("keygen", help="a new Ed25519 key pair as PEM files",
                       description="Write a new Ed25519 key pair: KEY (private, PKCS#8 PEM, mode 0600) and KEY.pub "
                       "(public). Existing files are not overwritten.")
    k.add_argument("key", metavar="KEY", type=Path)
    s = sub.add_parser("sign", help="sign slot binaries into a .himg file",
                       description="Sign the binaries linked for slot A and slot B (haac-drive.bin, haac-drive-b.bin "
                       "of build/<target>/) into OUT, one image per slot.")
    s.add_argument("--key", required=True, type=Path, help="private key (PEM)")
    s.add_argument("--slot-a", type=Path, metavar="BIN", help="binary linked for slot A")
    s.add_argument("--slot-b", type=Path, metavar="BIN", help="binary linked for slot B")
    s.add_argument("--board-id", required=True, type=_int, help="the target's IMAGE_BOARD_ID (0x04050001: F405)")
    s.add_argument("--version", required=True, help="firmware version MAJOR.MINOR.PATCH")
    s.add_argument("--param-layout", required=True, type=_int, help="CTRL_PARAMS_LAYOUT_ID of the image")
    s.add_argument("--build-id", help="40 hex digits (default: the checkout's commit, else zeros)")
    s.add_argument("--allow-downgrade", action="store_true",
                   help="the bootloader may start it although it is older than the confirmed image")
    s.add_argument("--out", required=True, type=Path, help="the .himg file")
    v = sub.add_parser("verify", help="check every image of a file against a public key",
                       description="Check the SHA-256 and the signature of every image in FILE with KEY (public or "
                       "private PEM). Exit status 1 and the reason on the first bad one.")
    v.add_argument("file", type=Path, metavar="FILE")
    v.add_argument("--key", required=True, type=Path)
    f = sub.add_parser("slot", help="the bytes of one slot, for an SWD programmer or QEMU",
                       description="Write the slot's contents as they lie in flash (header, status words, code, "
                       "trailer) for the image of FILE linked for SLOT: what a factory programmer writes at the slot's "
                       "address (A 0x08010000, B 0x08080000) next to the bootloader; installed and confirmed unless "
                       "--pending.")
    f.add_argument("file", type=Path, metavar="FILE")
    f.add_argument("--slot", required=True, choices=("A", "B"))
    f.add_argument("--pending", action="store_true", help="installed but not confirmed: it boots on trial")
    f.add_argument("--seq", type=int, default=1, help="install sequence: the higher one is tried first [1]")
    f.add_argument("--corrupt", action="store_true", help="flip one bit of the code (tests: a slot that must not boot)")
    f.add_argument("--out", required=True, type=Path)
    i = sub.add_parser("info", help="print the images' headers", description="Print the header of every image in FILE.")
    i.add_argument("file", type=Path, metavar="FILE")
    i.add_argument("--json", action="store_true", help="JSON instead of Markdown")


def _build_id(text: str | None) -> bytes:
    if text is None:
        try:
            text = subprocess.run(["git", "rev-parse", "HEAD"], check=True, capture_output=True,
                                  text=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return bytes(im.BUILD_ID_BYTES)
    try:
        b = bytes.fromhex(text)
    except ValueError:
        raise UsageError(f"--build-id: expected hex digits, got '{text}'") from None
    if len(b) > im.BUILD_ID_BYTES:
        raise UsageError(f"--build-id: at most {im.BUILD_ID_BYTES} bytes")
    return b


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror}") from None


def run(args: argparse.Namespace) -> int:
    """Run ``haac image`` with the parsed `args`; returns the exit status."""
    what = getattr(args, "image_what", None)
    if what == "keygen":
        try:
            im.keygen(args.key, Path(str(args.key) + ".pub"))
        except im.ImageError as e:
            raise UsageError(str(e)) from None
        print(f"private key: {args.key} (keep it off the drive's build machine and backed up; docs/update.md)")
        print(f"public key:  {args.key}.pub (build the bootloader with UPDATE_KEY={args.key}.pub)")
        return 0
    if what == "sign":
        if args.slot_a is None and args.slot_b is None:
            raise UsageError("give --slot-a BIN and/or --slot-b BIN")
        key = im.load_private(args.key)
        imgs = [im.sign(_read(path), key, board_id=args.board_id, version=im.parse_version(args.version),
                        param_layout=args.param_layout, load_address=im.SLOT_LOAD_ADDRESS[slot],
                        build_id=_build_id(args.build_id),
                        flags=im.FLAG_ALLOW_DOWNGRADE if args.allow_downgrade else 0)
                for slot, path in ((0, args.slot_a), (1, args.slot_b)) if path is not None]
        args.out.write_bytes(b"".join(i.to_bytes() for i in imgs))
        print(f"{args.out}: {len(imgs)} image(s), version {args.version}, "
              + ", ".join(f"slot {'AB'[i.slot or 0]} {len(i.code)} B" for i in imgs))
        return 0
    if what == "verify":
        public = im.load_public(args.key)
        for n, img in enumerate(im.parse(_read(args.file))):
            im.verify(img, public)
            print(f"image {n}: slot {img.describe()['slot']}, version {im.version_text(img.version)}: "
                  "hash and signature OK")
        return 0
    if what == "slot":
        want = "AB".index(args.slot)
        imgs = [i for i in im.parse(_read(args.file)) if i.slot == want]
        if not imgs:
            raise UsageError(f"{args.file}: no image linked for slot {args.slot}")
        raw = bytearray(im.slot_bytes(imgs[0], confirmed=not args.pending, seq=args.seq))
        if args.corrupt:
            raw[im.CODE_OFFSET + len(imgs[0].code) // 2] ^= 1
        args.out.write_bytes(bytes(raw))
        return 0
    if what == "info":
        rows = [img.describe() for img in im.parse(_read(args.file))]
        if args.json:
            print(json.dumps(rows, indent=1))
        else:
            keys = list(rows[0])
            print("| " + " | ".join(keys) + " |")
            print("|" + "---|" * len(keys))
            for r in rows:
                print("| " + " | ".join(str(r[k]) for k in keys) + " |")
        return 0
    raise UsageError("expected a sub-command: keygen, sign, verify or info (see haac image --help)")
