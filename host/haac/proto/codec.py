"""Encode and decode the drive's CAN frames through the DBC (cantools).

The DBC is package data (``haac/proto/haac.dbc``, in a checkout a link to
firmware/proto/haac.dbc, the one source), read through importlib.resources;
`load_db` is the one loader of it in the package.
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from haac.errors import HaacError, UsageError

if TYPE_CHECKING:  # cantools itself is imported by the first load (it takes ~0.3 s)
    from cantools.database.can import Database, Message

DBC_RESOURCE = resources.files("haac.proto") / "haac.dbc"
DBC_PATH = Path(str(DBC_RESOURCE))

_db_cache: dict[Path | None, Database] = {}


def load_db(path: str | Path | None = None) -> Database:
    """The CAN database, loaded once per path.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        Another DBC file; by default the package's own.

    Returns
    -------
    cantools.database.can.Database
        The messages, signals and value tables (``signal.choices``).

    Raises
    ------
    haac.errors.UsageError
        A given file is missing or is not a DBC cantools can read (one line; bad input).
    haac.errors.HaacError
        The package's own DBC is (a broken installation).
    """
    key = None if path is None else Path(path).resolve()
    db = _db_cache.get(key)
    if db is None:
        where = "the package's haac.dbc" if key is None else str(path)
        error = HaacError if key is None else UsageError
        import cantools.database
        from cantools.database.can import Database

        try:
            text = DBC_RESOURCE.read_text(encoding="ascii") if key is None else key.read_text(encoding="cp1252")
            loaded = cantools.database.load_string(text, database_format="dbc")
        except FileNotFoundError:
            raise error(f"{where}: CAN database (DBC) not found") from None
        except Exception as e:  # noqa: BLE001 - cantools raises several parse errors, OSError
            raise error(f"{where}: cannot load the CAN database (DBC): {e}") from None
        assert isinstance(loaded, Database)
        db = _db_cache[key] = loaded
    return db



def choice_name(message: str, signal: str, value: int) -> str:
    """The name of `value` in the value table of `message`.`signal` in the package's DBC.

    Parameters
    ----------
    message, signal : str
        A message of the DBC and one of its signals.
    value : int
        A raw value.

    Returns
    -------
    str
        Its name in the value table, or the number itself when the table lacks it.
    """
    choices: Mapping[int, object] = load_db().get_message_by_name(message).get_signal_by_name(signal).choices or {}
    return str(choices.get(value, value))

def value_table(message: str, signal: str) -> dict[str, int]:
    """A signal's value table from the DBC, ``{name: raw value}``.

    Parameters
    ----------
    message, signal : str
        A message of the DBC and one of its signals.

    Returns
    -------
    dict of str to int
        Every named value, in the DBC's order (empty when the signal has no table).
    """
    choices: Mapping[int, object] = load_db().get_message_by_name(message).get_signal_by_name(signal).choices or {}
    return {str(name): int(value) for value, name in choices.items()}


def decode(message: Message, data: bytes, scaling: bool = True) -> dict[str, float]:
    """``{signal: value}`` of one frame of `message`: numbers (no choice names), physical or raw.

    Parameters
    ----------
    message : cantools.database.can.Message
        The frame's message.
    data : bytes
        Its payload.
    scaling : bool, default True
        Physical values (True) or raw ones.

    Returns
    -------
    dict
        Every signal's value as a float (an exact integer for an integer raw value).
    """
    out = message.decode(bytes(data), decode_choices=False, scaling=scaling)
    assert isinstance(out, dict)
    return {k: float(v) for k, v in out.items() if isinstance(v, (int, float))}


def parse_fault(data: bytes) -> dict[str, int]:
    """A DriveFault payload as ``{code, state, count, detail}``, decoded with the DBC.

    Parameters
    ----------
    data : bytes
        The frame's payload.
    """
    v = decode(load_db().get_message_by_name("DriveFault"), data)
    return {"code": int(v["FaultCode"]), "state": int(v["State"]), "count": int(v["FaultCount"]),
            "detail": int(v["Detail"])}


class Codec:
    """Message-level helpers around a cantools database.

    ``encode(name, **signals) -> (frame_id, bytes)`` and
    ``decode(frame_id, data) -> (name, dict)`` with scaling applied, as the DBC
    says. Values are checked against the DBC ranges (cantools strict mode).

    Parameters
    ----------
    path : str or pathlib.Path, optional
        Another DBC file; by default the package's own.
    """

    def __init__(self, path: str | Path | None = None) -> None:
        self.db = load_db(path)
        self.by_name: dict[str, Message] = {m.name: m for m in self.db.messages}
        self.by_id: dict[int, Message] = {m.frame_id: m for m in self.db.messages}

    def id(self, name: str) -> int:
        """The frame identifier of message `name`."""
        return int(self.by_name[name].frame_id)

    def encode(self, name: str, **signals: Any) -> tuple[int, bytes]:
        """Frame of message `name` from physical signal values (range-checked).

        Parameters
        ----------
        name : str
            A message of the DBC.
        **signals
            Every signal's physical value (or a choice name).

        Returns
        -------
        tuple of (int, bytes)
            Frame identifier and payload.
        """
        m = self.by_name[name]
        return m.frame_id, bytes(m.encode(signals, scaling=True, strict=True))

    def encode_raw(self, name: str, **raw: int | float) -> tuple[int, bytes]:
        """Frame of message `name` from raw signal values, unchecked (for fault injection).

        Parameters
        ----------
        name : str
            A message of the DBC.
        **raw
            Every signal's raw value (outside its range too).
        """
        m = self.by_name[name]
        return m.frame_id, bytes(m.encode(raw, scaling=False, strict=False))

    def decode(self, frame_id: int, data: bytes, scaling: bool = True) -> tuple[str | None, dict[str, float] | None]:
        """``(name, signals)`` of a frame, or ``(None, None)`` for an identifier the DBC lacks.

        Parameters
        ----------
        frame_id : int
            The frame's identifier.
        data : bytes
            Its payload.
        scaling : bool, default True
            Physical values (True) or raw ones.

        Returns
        -------
        tuple
            Message name and ``{signal: value}`` (numbers, no choice names).
        """
        m = self.by_id.get(frame_id)
        if m is None:
            return None, None
        return m.name, decode(m, data, scaling)
