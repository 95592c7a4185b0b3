"""Firmware update over CANopen, the host's side: CiA 302-3's program download through the
`canopen` package's SDO client (docs/update.md "On the bus (CANopen)"). The DBC protocol's side
is haac.flash; both report with its FirmwareInfo and FlashError."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence

import can

from haac import image as im
from haac.flash import BOOT_TIMEOUT_S, ERASE_TIMEOUT_S, VERIFY_TIMEOUT_S, FirmwareInfo, FlashError
from haac.proto import codec

PROGRAM_DATA, PROGRAM_CONTROL, PROGRAM_IDENT, FLASH_STATUS, FIRMWARE = 0x1F50, 0x1F51, 0x1F56, 0x1F57, 0x2008
PROGRAM_STOP, PROGRAM_START, PROGRAM_CLEAR, PROGRAM_CONFIRM = 0, 1, 3, 0x80
STATE_CLEARED, STATE_INSTALLED = 6, 4
FLASH_ERRORS = {1: "no valid program", 2: "data format unknown", 3: "data format or CRC error",
                4: "flash not cleared before write", 5: "flash write error", 6: "address error (the other slot's image?)",
                7: "flash secured", 8: "unspecified (an older version?)"}
CHUNK_BYTES = 7 * 146  # whole 7-byte segments: canopen's block stream takes no short one but the last
POLL_S = 0.05


def host_filters(nodes: Sequence[int]) -> list[dict[str, int]]:
    """The kernel filters of the master's socket: what it takes from these nodes, not the rest of a
    busy bus.

    Parameters
    ----------
    nodes : sequence of int
        The node-IDs updated.

    Returns
    -------
    list of dict
        python-can's ``can_filters``: each node's SDO answers, EMCYs, boot-up and heartbeats.
    """
    return [{"can_id": base + n, "can_mask": 0x7FF} for n in nodes for base in (0x580, 0x080, 0x700)]


class Heard:
    """What the master's socket took from each node, and how far its receive thread ran behind.

    A python-can listener (called by the notifier with each frame) for the time-out messages: a node
    that answers on the bus while its master hears nothing, or hears it seconds late, points at the host.
    """

    def __init__(self) -> None:
        self.frames: dict[int, int] = {}
        self.lag_s = 0.0  # the longest time from a frame's reception by the kernel to its turn here

    def __call__(self, msg: can.Message) -> None:
        n = msg.arbitration_id & 0x7F
        self.frames[n] = self.frames.get(n, 0) + 1
        if msg.timestamp:
            self.lag_s = max(self.lag_s, time.time() - msg.timestamp)

    def text(self, node: int) -> str:
        """The frames of `node` the master took, and the receive thread's longest lag."""
        return (f"the master took {self.frames.get(node, 0)} frames of this node; its receive thread ran "
                f"up to {self.lag_s:.1f} s behind the bus")


def flash_status_text(status: int) -> str:
    """0x1F57 in words: the CiA 302-3 error and the drive's own check result."""
    err = (status >> 1) & 0x7F
    reason = (status >> 8) & 0xFF
    text = FLASH_ERRORS.get(err, f"error {err}") if err else "no error"
    if reason:
        text += f" ({codec.choice_name('UpdateAck', 'Reason', reason)})"
    return text


@dataclasses.dataclass
class CanopenUpdate:
    """One drive's update by CiA 302-3 through the `canopen` package's SDO client: the result."""

    node: int
    images: Sequence[im.Image]
    before: FirmwareInfo | None = None
    info: FirmwareInfo | None = None
    image: im.Image | None = None
    error: str | None = None
    payload: bytes = b""
    sent: int = 0
    t_start: float = 0.0
    t_data: float = 0.0
    t_end: float = 0.0
    resumes: int = 0
    sdo_timeout_s: float = 0.3  # canopen's own; a slow host or a crowded bus needs more
    silent: bool = False  # the drive stopped answering (an SDO time-out), as opposed to refusing

    @property
    def ok(self) -> bool:
        """Whether the new image runs, confirmed."""
        return self.error is None and self.t_end > 0.0


def _firmware(sdo) -> FirmwareInfo:  # type: ignore[no-untyped-def]
    return FirmwareInfo(slot=sdo[FIRMWARE][2].raw, trial=bool(sdo[FIRMWARE][3].raw), reason=sdo[FIRMWARE][4].raw,
                        param_layout=0, version=sdo[FIRMWARE][1].raw)


def _wait_status(sdo, timeout_s: float, want_state: int) -> int:  # type: ignore[no-untyped-def]
    """Poll 0x1F57 until it is not busy; its last value (FlashError on a time-out or another state)."""
    end = time.monotonic() + timeout_s
    while True:
        status = int(sdo[FLASH_STATUS][1].raw)
        if not status & 1:
            if (status >> 16) & 0xFF != want_state:
                raise FlashError(flash_status_text(status))
            return status
        if time.monotonic() > end:
            raise FlashError(f"0x1F57 still busy after {timeout_s:.0f} s")
        time.sleep(POLL_S)


def _new_image(sdo, image: im.Image) -> FirmwareInfo:  # type: ignore[no-untyped-def]
    """0x2008 read until the image runs (the drive resets meanwhile: no answer for a while)."""
    from canopen.sdo.exceptions import SdoCommunicationError

    end = time.monotonic() + BOOT_TIMEOUT_S
    info = None
    while time.monotonic() < end:
        try:
            info = _firmware(sdo)
        except SdoCommunicationError:
            continue  # resetting
        if info.version == image.version and info.slot == image.slot:
            return info
        time.sleep(POLL_S)
    raise FlashError("the new image did not report its version" + (f" (last: {info.text()})" if info else ""))


def load_eds():  # type: ignore[no-untyped-def]
    """The drive's object dictionary from its EDS, without a node-ID: one for all the nodes updated.

    Parsing it takes 0.1 s here and seconds on a slow host; once, before the master's socket opens, so
    that no thread parses while answers wait in the socket.
    """
    import canopen

    from haac.hil.canopen_master import EDS_PATH

    return canopen.import_od(str(EDS_PATH))


def flash_canopen_node(network, update: CanopenUpdate,  # type: ignore[no-untyped-def]
                       progress: Callable[[int], None] | None = None, od=None) -> None:
    """Update one drive on `network` (a connected ``canopen.Network``); the outcome in `update`.

    The steps of CiA 302-3 with the drive's objects: NMT pre-operational; 0x2008 the running image
    (an image on trial is refused); 0x1F51 = 3 (clear the other slot), 0x1F57 until cleared; the
    image linked for that slot into 0x1F50:1 by SDO block download; 0x1F57 until checked; 0x1F56
    must be the image's SHA-256 prefix; 0x1F51 = 1 (start), the boot-up, 0x2008 the new version and
    slot, 0x1F51 = 0x80 (confirm) when it is on trial, 0x2008 confirmed.

    Parameters
    ----------
    network : canopen.Network
        The connected network the drive is on.
    update : CanopenUpdate
        The drive, its images, and the outcome filled in.
    progress : callable, optional
        Called with the bytes sent so far during the download.
    od : canopen.ObjectDictionary, optional
        The drive's object dictionary (:func:`load_eds`); loaded here when not given.
    """
    import canopen
    from canopen.sdo.exceptions import SdoAbortedError, SdoCommunicationError

    u = update
    u.t_start = time.monotonic()
    node = canopen.RemoteNode(u.node, od if od is not None else load_eds())
    network.add_node(node)
    sdo = node.sdo
    sdo.RESPONSE_TIMEOUT = u.sdo_timeout_s
    try:
        node.nmt.state = "PRE-OPERATIONAL"
        u.before = u.info = _firmware(sdo)
        if u.before.trial:
            raise FlashError(f"the running image ({u.before.text()}) is on trial: it must confirm first")
        target = 0 if u.before.slot == 1 else 1
        found = [i for i in u.images if i.slot == target]
        if not found:
            raise FlashError(f"the drive runs slot {'AB'[1 - target]}: the file has no image linked for slot "
                             f"{'AB'[target]}")
        u.image = found[0]
        u.payload = u.image.to_bytes()
        sdo[PROGRAM_CONTROL][1].raw = PROGRAM_CLEAR
        _wait_status(sdo, ERASE_TIMEOUT_S, STATE_CLEARED)
        u.t_data = time.monotonic()
        with sdo[PROGRAM_DATA][1].open("wb", size=len(u.payload), block_transfer=True) as f:
            for o in range(0, len(u.payload), CHUNK_BYTES):
                f.write(u.payload[o:o + CHUNK_BYTES])
                u.sent = min(o + CHUNK_BYTES, len(u.payload))
                if progress is not None:
                    progress(u.sent)
        _wait_status(sdo, VERIFY_TIMEOUT_S, STATE_INSTALLED)
        ident = int(sdo[PROGRAM_IDENT][1].raw)
        if ident != int.from_bytes(u.image.digest[:4], "little"):
            raise FlashError(f"0x1F56 is {ident:08X}, not the image's SHA-256 prefix "
                             f"{int.from_bytes(u.image.digest[:4], 'little'):08X}")
        sdo[PROGRAM_CONTROL][1].raw = PROGRAM_START
        u.info = _new_image(sdo, u.image)
        if u.info.trial:
            sdo[PROGRAM_CONTROL][1].raw = PROGRAM_CONFIRM
            u.info = _firmware(sdo)
            if u.info.trial:
                raise FlashError(f"the new image did not confirm: {u.info.text()}")
        u.t_end = time.monotonic()
    except SdoAbortedError as e:
        u.error = f"node {u.node}: the drive refused: {e}"
        try:
            status = int(sdo[FLASH_STATUS][1].raw)
            if status & 0xFFFE:
                u.error += f"; 0x1F57: {flash_status_text(status)}"
        except (SdoAbortedError, SdoCommunicationError):
            pass
    except SdoCommunicationError as e:
        u.error = f"node {u.node}: no answer: {e}"
        u.silent = True
    except FlashError as e:
        u.error = f"node {u.node}: {e}"
