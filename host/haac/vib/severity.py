"""Vibration severity zones A-D from the velocity RMS, in the manner of ISO 10816-1 / ISO 20816-1.

ISO 10816-1:1995 (general guidelines, measurements on non-rotating parts)
judges a machine by the broadband RMS vibration velocity over 10-1000 Hz and
sorts it into four evaluation zones:

  A  vibration of newly commissioned machines;
  B  acceptable for unrestricted long-term operation;
  C  unsatisfactory for long-term continuous operation (limited period);
  D  severe enough to cause damage.

Its informative Annex B gives typical zone boundaries per machine class
(``CLASSES``; the same values as ISO 2372:1974 and VDI 2056). ISO
20816-1:2016, which replaces it, keeps the zones and leaves the boundaries
to the machine-specific parts (e.g. ISO 20816-3 / 10816-3 for industrial
machines above 15 kW), so ``--zone-limits`` takes the boundaries of another
part or of a site's own acceptance rule.

"In the manner of": the standards measure on bearing housings, broadband
10-1000 Hz. Here the sensor is the joint's circumferential accelerometer and
the band is the chain's, [high-pass, fs/2]: at 800 Hz only up to 400 Hz, and
from 2 Hz so that 300 rpm (5 Hz) counts. Reports say "band-limited" and give
the band. docs/vibration.md has the table with its sources.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from haac.errors import UsageError

ZONES = ("A", "B", "C", "D")
ZONE_MEANING = {
    "A": "newly commissioned",
    "B": "unrestricted long-term operation",
    "C": "limited operation",
    "D": "damage may occur",
}
STANDARD_BAND_HZ = (10.0, 1000.0)

# class -> (A/B, B/C, C/D) boundaries in mm/s RMS, and what the class covers
CLASSES = {
    "I": ((0.71, 1.8, 4.5), "small machines, e.g. production electric motors up to 15 kW; "
                            "parts integrally connected to a machine"),
    "II": ((1.12, 2.8, 7.1), "medium machines, 15-75 kW without special foundations; rigidly mounted "
                             "machines up to 300 kW on special foundations"),
    "III": ((1.8, 4.5, 11.2), "large machines on rigid, heavy foundations"),
    "IV": ((2.8, 7.1, 18.0), "large machines on relatively soft foundations"),
}
SOURCE = "ISO 10816-1:1995, Annex B (informative), typical zone boundaries; values as in ISO 2372:1974"
DEFAULT_CLASS = "I"  # the joint's servo motor is about 1 kW


def limits_for(machine_class: str = DEFAULT_CLASS, zone_limits: Sequence[float] | None = None) -> dict[str, Any]:
    """(limits (A/B, B/C, C/D) in mm/s, description) for a class, or for explicit limits.

    Parameters
    ----------
    machine_class : str
        A key of CLASSES ("I".."IV").
    zone_limits : sequence of float, optional
        Three increasing positive boundaries A/B, B/C, C/D in mm/s; they replace the class's.

    Returns
    -------
    dict
        ``class``, ``limits_mm_s``, ``source`` and ``description``.

    Raises
    ------
    UsageError
        An unknown class, or limits that are not three increasing positive numbers.
    """
    if zone_limits is not None:
        lim = tuple(float(v) for v in zone_limits)
        if len(lim) != 3 or not all(v > 0 for v in lim) or not (lim[0] < lim[1] < lim[2]):
            raise UsageError(f"--zone-limits: expected three increasing positive boundaries A/B,B/C,C/D in mm/s, "
                             f"got {','.join(f'{v:g}' for v in lim)}")
        return {"class": "custom", "limits_mm_s": list(lim), "source": "--zone-limits",
                "description": "boundaries given on the command line"}
    if machine_class not in CLASSES:
        raise UsageError(f"--machine-class must be one of {', '.join(CLASSES)}, got {machine_class!r}")
    lim, desc = CLASSES[machine_class]
    return {"class": machine_class, "limits_mm_s": list(lim), "source": SOURCE, "description": desc}


def zone(v_mm_s: float | None, limits: Sequence[float]) -> str | None:
    """Zone letter of a velocity RMS: A below the first boundary, D at or above the last; None for None.

    Parameters
    ----------
    v_mm_s : float or None
        The velocity RMS, mm/s (None or NaN gives None).
    limits : sequence of float
        The boundaries A/B, B/C, C/D, mm/s.
    """
    if v_mm_s is None or v_mm_s != v_mm_s:
        return None
    for letter, bound in zip(ZONES, limits):
        if v_mm_s < bound:
            return letter
    return "D"


def worst(zones: Iterable[str | None]) -> str | None:
    """The worst of several zone letters (None if there are none)."""
    zs = [z for z in zones if z]
    return max(zs) if zs else None
