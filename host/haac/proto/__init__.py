"""The CAN protocol on the host side: the DBC (firmware/proto/haac.dbc) loaded
with cantools, frame encoding/decoding for the plant and the tools, the C code
generation wrapper and the protocol documentation generator."""

from haac.proto.codec import DBC_PATH, Codec, load_db  # noqa: F401
