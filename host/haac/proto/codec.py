"""Encode and decode the drive's CAN frames through the DBC (cantools)."""

from pathlib import Path

import cantools

from haac.errors import HaacError

REPO = Path(__file__).resolve().parents[3]
DBC_PATH = REPO / "firmware" / "proto" / "haac.dbc"

_db_cache = {}


def load_db(path=DBC_PATH):
    path = Path(path)
    if path not in _db_cache:
        if not path.exists():
            raise HaacError(f"{path}: CAN database not found (is this a checkout of the project?)")
        _db_cache[path] = cantools.database.load_file(str(path))
    return _db_cache[path]


class Codec:
    """Message-level helpers around a cantools database.

    ``encode(name, **signals) -> (frame_id, bytes)`` and
    ``decode(frame_id, data) -> (name, dict)`` with scaling applied, as the DBC
    says. Values are checked against the DBC ranges (cantools strict mode).
    """

    def __init__(self, path=DBC_PATH):
        self.db = load_db(path)
        self.by_name = {m.name: m for m in self.db.messages}
        self.by_id = {m.frame_id: m for m in self.db.messages}

    def id(self, name):
        return self.by_name[name].frame_id

    def encode(self, name, **signals):
        m = self.by_name[name]
        return m.frame_id, m.encode(signals, scaling=True, strict=True)

    def encode_raw(self, name, **raw):
        m = self.by_name[name]
        return m.frame_id, m.encode(raw, scaling=False, strict=False)

    def decode(self, frame_id, data, scaling=True):
        m = self.by_id.get(frame_id)
        if m is None:
            return None, None
        return m.name, m.decode(bytes(data), decode_choices=False, scaling=scaling)
