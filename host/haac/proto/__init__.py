"""The CAN protocol on the host side: the DBC (firmware/proto/haac.dbc, package data) loaded
with cantools, frame encoding/decoding for the plant and the tools, the C code
generation wrapper, the controller parameters' table (params) and the protocol documentation
generator."""

from haac.proto.codec import DBC_PATH, Codec, choice_name, decode, load_db, parse_fault

__all__ = ["DBC_PATH", "Codec", "choice_name", "decode", "load_db", "parse_fault"]
