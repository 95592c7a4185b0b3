"""Signed firmware images: the format of firmware/boot/image.h, signing and checks.

An image for one slot is ``header (256 B) || code || trailer`` where the trailer is the SHA-256
of header and code (32 B) and an Ed25519 signature (64 B) of ``b"HAACIMG1" + hash``. A ``.himg``
file holds one such image per slot (the code is linked for its slot's address), one after the
other. Keys are PEM files (PKCS#8 private, SubjectPublicKeyInfo public), made by
``haac image keygen``; docs/update.md says how to keep them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import struct
from pathlib import Path

from cryptography.exceptions import InvalidSignature
from cryptography.hazmat.primitives import serialization
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey, Ed25519PublicKey

from haac.errors import HaacError

MAGIC = 0x474D4948
FORMAT = 1
HEADER_BYTES = 256
STATUS_BYTES = 256
# slot offsets (image.h): the header, then the status words, then the image
STATUS_OFFSET = HEADER_BYTES
CODE_OFFSET = STATUS_OFFSET + STATUS_BYTES
HASH_BYTES = 32
SIG_BYTES = 64
TRAILER_BYTES = HASH_BYTES + SIG_BYTES
BUILD_ID_BYTES = 20
SIG_TAG = b"HAACIMG1"
FLAG_ALLOW_DOWNGRADE = 1
_HEADER = struct.Struct("<IHHIIIIII20s")

#: Board ids (chip << 16 | board), as the target files give them (IMAGE_BOARD_ID).
BOARDS = {0x04050001: "haac-servo STM32F405", 0x02050001: "haac-servo STM32F205"}

#: The slots' vector tables (firmware/drivers/stm32/flash_layout.h: slot base + 0x200).
SLOT_LOAD_ADDRESS = {0: 0x08010200, 1: 0x08080200}
SLOT_BYTES = {0: 0x70000, 1: 0x80000}


class ImageError(HaacError):
    """An image that is malformed, or fails a check; the message says which."""

    exit_code = 1


@dataclasses.dataclass(frozen=True)
class Image:
    """One slot's signed image, as it is sent to a drive."""

    board_id: int
    version: int
    param_layout: int
    flags: int
    load_address: int
    build_id: bytes
    code: bytes
    digest: bytes
    signature: bytes

    @property
    def slot(self) -> int | None:
        """The slot the code is linked for (0 = A, 1 = B), or None."""
        for s, a in SLOT_LOAD_ADDRESS.items():
            if a == self.load_address:
                return s
        return None

    def header(self) -> bytes:
        """The 256-byte header."""
        raw = _HEADER.pack(MAGIC, FORMAT, HEADER_BYTES, len(self.code), self.board_id, self.version,
                           self.param_layout, self.flags, self.load_address, self.build_id)
        return raw + bytes(HEADER_BYTES - len(raw))

    def to_bytes(self) -> bytes:
        """header || code || SHA-256 || signature: what UpdateBegin's size counts."""
        return self.header() + self.code + self.digest + self.signature

    def describe(self) -> dict[str, object]:
        """The header's fields, for ``haac image info`` (JSON-friendly)."""
        return {"slot": "AB"[self.slot] if self.slot is not None else None,
                "board_id": f"0x{self.board_id:08X}", "board": BOARDS.get(self.board_id, "unknown"),
                "version": version_text(self.version), "param_layout": f"0x{self.param_layout:02X}",
                "allow_downgrade": bool(self.flags & FLAG_ALLOW_DOWNGRADE),
                "load_address": f"0x{self.load_address:08X}", "build_id": self.build_id.hex(),
                "code_bytes": len(self.code), "sha256": self.digest.hex()}


def version_text(v: int) -> str:
    """``major.minor.patch`` of a header's version word."""
    return f"{v >> 24}.{(v >> 16) & 0xFF}.{v & 0xFFFF}"


def parse_version(text: str) -> int:
    """The version word of ``major.minor.patch``; ImageError for anything else."""
    try:
        major, minor, patch = (int(x) for x in text.split("."))
    except ValueError:
        raise ImageError(f"version '{text}': expected MAJOR.MINOR.PATCH") from None
    if not (0 <= major < 256 and 0 <= minor < 256 and 0 <= patch < 65536):
        raise ImageError(f"version '{text}': major and minor 0..255, patch 0..65535")
    return major << 24 | minor << 16 | patch


def digest_of(header: bytes, code: bytes) -> bytes:
    """SHA-256 of header || code.

    Parameters
    ----------
    header : bytes
        The image's header (`Image.header`).
    code : bytes
        Its code.
    """
    return hashlib.sha256(header + code).digest()


def sign(code: bytes, key: Ed25519PrivateKey, *, board_id: int, version: int, param_layout: int,
         load_address: int, build_id: bytes = bytes(BUILD_ID_BYTES), flags: int = 0) -> Image:
    """Sign `code` (the slot's binary from its vector table on) into an Image.

    Parameters
    ----------
    code : bytes
        The code, padded with 0xFF to a multiple of 4 bytes.
    key : Ed25519PrivateKey
        The signing key.
    board_id : int
        The board it is for (chip << 16 | board, a key of BOARDS).
    version : int
        The version word (`parse_version`).
    param_layout : int
        The parameter-layout id: the layout of the stored parameters the firmware expects.
    load_address : int
        The address the code is linked for (SLOT_LOAD_ADDRESS).
    build_id : bytes
        The build's id, cut or zero-padded to BUILD_ID_BYTES.
    flags : int
        FLAG_* bits (FLAG_ALLOW_DOWNGRADE).
    """
    if len(code) == 0 or len(code) % 4:
        code = code + b"\xff" * (-len(code) % 4)
    unsigned = Image(board_id, version, param_layout, flags, load_address,
                     build_id[:BUILD_ID_BYTES].ljust(BUILD_ID_BYTES, b"\0"), code, b"", b"")
    d = digest_of(unsigned.header(), code)
    return dataclasses.replace(unsigned, digest=d, signature=key.sign(SIG_TAG + d))


def slot_bytes(img: Image, *, confirmed: bool = True, seq: int = 1) -> bytes:
    """The slot as an SWD programmer (or QEMU's loader) writes it: header, status words, code, trailer.

    Parameters
    ----------
    img : Image
        The signed image.
    confirmed : bool
        The status words say confirmed: a factory image that the bootloader boots without a
        trial (firmware/boot/boot.h); False leaves it to be tried.
    seq : int
        The install sequence the status words say installed with: the newer slot is tried
        first.
    """
    status = bytearray(b"\xff" * (CODE_OFFSET - STATUS_OFFSET))
    struct.pack_into("<I", status, 0x00, seq & 0xFFFF | (~seq & 0xFFFF) << 16)
    if confirmed:
        struct.pack_into("<I", status, 0x30, 0x5945534B)
    return img.header() + bytes(status) + img.code + img.digest + img.signature


def parse(data: bytes) -> list[Image]:
    """The images of a .himg file (or of one image's bytes), in order."""
    out: list[Image] = []
    pos = 0
    while pos < len(data):
        if len(data) - pos < HEADER_BYTES:
            raise ImageError(f"truncated: {len(data) - pos} bytes at {pos}, a header has {HEADER_BYTES}")
        (magic, fmt, hbytes, size, board, version, layout, flags, load,
         build) = _HEADER.unpack_from(data, pos)
        if magic != MAGIC:
            raise ImageError(f"no image header at byte {pos} (magic 0x{magic:08X})")
        if fmt != FORMAT or hbytes != HEADER_BYTES:
            raise ImageError(f"image format {fmt} with a {hbytes}-byte header: this tool reads format {FORMAT}")
        end = pos + HEADER_BYTES + size + TRAILER_BYTES
        if end > len(data):
            raise ImageError(f"truncated: the header at byte {pos} says {size} bytes of code, "
                             f"{len(data) - pos - HEADER_BYTES - TRAILER_BYTES} are there")
        code = data[pos + HEADER_BYTES:pos + HEADER_BYTES + size]
        d = data[end - TRAILER_BYTES:end - SIG_BYTES]
        sig = data[end - SIG_BYTES:end]
        out.append(Image(board, version, layout, flags, load, build, code, d, sig))
        pos = end
    if not out:
        raise ImageError("empty file")
    return out


def verify(img: Image, public: Ed25519PublicKey) -> None:
    """Raise ImageError unless the hash and the signature hold.

    Parameters
    ----------
    img : Image
        The image.
    public : Ed25519PublicKey
        The key it must be signed with.
    """
    if digest_of(img.header(), img.code) != img.digest:
        raise ImageError("the SHA-256 in the trailer is not the image's")
    try:
        public.verify(img.signature, SIG_TAG + img.digest)
    except InvalidSignature:
        raise ImageError("the signature is not this key's") from None


def load_private(path: Path) -> Ed25519PrivateKey:
    """An Ed25519 private key from a PEM file (unencrypted)."""
    try:
        key = serialization.load_pem_private_key(Path(path).read_bytes(), password=None)
    except (OSError, ValueError, TypeError) as e:
        raise ImageError(f"{path}: not an unencrypted PEM private key ({e})") from None
    if not isinstance(key, Ed25519PrivateKey):
        raise ImageError(f"{path}: not an Ed25519 key")
    return key


def load_public(path: Path) -> Ed25519PublicKey:
    """An Ed25519 public key from a PEM file (a private key's file gives its public half)."""
    raw = Path(path).read_bytes()
    try:
        if b"PRIVATE KEY" in raw:
            return load_private(path).public_key()
        key = serialization.load_pem_public_key(raw)
    except (OSError, ValueError) as e:
        raise ImageError(f"{path}: not a PEM public key ({e})") from None
    if not isinstance(key, Ed25519PublicKey):
        raise ImageError(f"{path}: not an Ed25519 key")
    return key


def public_bytes(key: Ed25519PublicKey) -> bytes:
    """The 32 raw bytes of a public key (what the bootloader holds)."""
    return key.public_bytes(serialization.Encoding.Raw, serialization.PublicFormat.Raw)


def keygen(private_path: Path, public_path: Path) -> None:
    """A new key pair into two PEM files (the private one mode 0600); refuses to overwrite.

    Parameters
    ----------
    private_path : Path
        The private key's file.
    public_path : Path
        The public key's file.
    """
    for p in (private_path, public_path):
        if Path(p).exists():
            raise ImageError(f"{p} exists: not overwritten")
    key = Ed25519PrivateKey.generate()
    Path(private_path).parent.mkdir(parents=True, exist_ok=True)
    Path(private_path).touch(mode=0o600)
    Path(private_path).write_bytes(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                                     serialization.NoEncryption()))
    Path(public_path).write_bytes(key.public_key().public_bytes(serialization.Encoding.PEM,
                                                               serialization.PublicFormat.SubjectPublicKeyInfo))


def key_c_source(public: Ed25519PublicKey, origin: str) -> str:
    """The bootloader's key as C (image.h's image_public_key).

    Parameters
    ----------
    public : Ed25519PublicKey
        The key.
    origin : str
        Where it came from, named in the file's comment.
    """
    b = public_bytes(public)
    rows = ",\n".join("    " + ", ".join(f"0x{x:02X}u" for x in b[i:i + 8]) for i in range(0, 32, 8))
    return ("/* The public key images are verified with; generated from " + origin + " (mk/update.mk). */\n"
            "#include \"image.h\"\n\nconst uint8_t image_public_key[32] = {\n" + rows + ",\n};\n")
