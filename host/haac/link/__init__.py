"""How the host reaches the drive: every way is a `Link` (haac.link.base), frames as
``(id, bytes)``, as python-can's interfaces are each a ``BusABC``.

- ``base``: the `Link` interface and the configuration requests over any link
  (`command`, `param_set`, `traj_set`, waiting for the drive's Ack);
- ``sil``: `SilLink`, the in-process drive (haac.drive.sil);
- ``can``: `CanLink`, the drive on a SocketCAN interface (python-can), bus log;
- ``faults``: `FaultLink`, seeded faults on the sensor stream of another link,
  the fault scenarios, and ``flood`` (a second node on the bus);
- ``bus``: `LinkBus`, any link seen as a python-can bus (for haac.drive.Drive).

The in-process drive as a python-can bus of its own is haac.drive.silbus.SilBus.

Only ``base`` and ``sil`` are imported here: python-can takes about a second to import.
"""

from haac.link.base import Frame, Link, ack_text, command, param_set, traj_set
from haac.link.sil import SilLink

__all__ = ["Frame", "Link", "SilLink", "ack_text", "command", "param_set", "traj_set"]
