"""``haac ident apply``: an identification's P-hat as a drive's PHat0, with the projection box
PMin/PMax around it (docs/identification.md, section 3)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from haac.errors import HaacError, UsageError

NAMES = ("PHat0", "PMin", "PMax")  # ParamSet.ParamId names, in the order of Seed's fields


@dataclass(frozen=True)
class Seed:
    """What `apply` writes: P-hat(0) and the projection box, per parameter of the model."""

    model: str
    p_hat0: tuple[float, ...]
    p_min: tuple[float, ...]
    p_max: tuple[float, ...]

    def params(self) -> list[tuple[str, int, float]]:
        """As a Scenario's extra parameters (name, index, value), box first."""
        out = []
        for i in range(len(self.p_hat0)):
            out += [("p_min", i, self.p_min[i]), ("p_max", i, self.p_max[i]), ("p_hat0", i, self.p_hat0[i])]
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"model": self.model, "p_hat0": list(self.p_hat0), "p_min": list(self.p_min),
                "p_max": list(self.p_max)}


def read_ident(path: str | Path) -> dict[str, Any]:
    """ident.json of ``haac ident dynamics``, checked.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    dict
        Its contents.

    Raises
    ------
    UsageError
        The file is missing or unreadable, not JSON, for a model `apply` does not seed, or its
        p_hat / ci95_halfwidth are not the model's number of finite values.
    """
    from haac.ident import dynamics, model as modelmod
    try:
        res = json.loads(Path(path).read_text())
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror}") from None
    except ValueError as e:
        raise UsageError(f"{path}: not JSON ({e})") from None
    if not isinstance(res, dict) or "p_hat" not in res:
        raise UsageError(f"{path}: not an ident.json of haac ident dynamics (no p_hat)")
    model = res.get("model")
    if model not in dynamics.MODELS:
        raise UsageError(f"{path}: model {model!r}: apply seeds the arm's P-hat ({', '.join(dynamics.MODELS)})")
    m = modelmod.INFO[model].m
    for key in ("p_hat", "ci95_halfwidth"):
        v = res.get(key)
        if not (isinstance(v, list) and len(v) == m and
                all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)):
            raise UsageError(f"{path}: {key} must be {m} finite numbers (model {model})")
    return res


def box(p_hat, half, margin_pct: float) -> tuple[list[float], list[float]]:
    """The projection box around P-hat.

    Parameters
    ----------
    p_hat, half : sequence of float
        The estimate and the half-widths of its 95 % intervals.
    margin_pct : float
        The box's least half-width in % of |P-hat|.

    Returns
    -------
    (list of float, list of float)
        p_min, p_max: P-hat -/+ max(margin % of |P-hat|, 3 x the 95 % half-width).
    """
    w = [max(margin_pct / 100.0 * abs(p), 3.0 * h) for p, h in zip(p_hat, half)]
    return [p - x for p, x in zip(p_hat, w)], [p + x for p, x in zip(p_hat, w)]


def seed(res: dict[str, Any], margin_pct: float = 20.0, where: str = "ident.json") -> Seed:
    """The Seed of an ident.json (read_ident), each value checked against the drive's ranges.

    Parameters
    ----------
    res : dict
        read_ident's result.
    margin_pct : float, default 20
        As `box`.
    where : str
        Named in the errors.

    Raises
    ------
    UsageError
        A value the drive would refuse (outside the parameter's range of haac.proto.params).
    """
    from haac.proto.params import check
    p = [float(x) for x in res["p_hat"]]
    lo, hi = box(p, res["ci95_halfwidth"], margin_pct)
    for name, values in (("p_hat0", p), ("p_min", lo), ("p_max", hi)):
        for i, v in enumerate(values):
            try:
                check(name, i, v)
            except ValueError as e:
                raise UsageError(f"{where}: {e}") from None
    return Seed(res["model"], tuple(p), tuple(lo), tuple(hi))


def write(drive: Any, s: Seed, store: bool = True) -> int | None:
    """Write `s` to an idle drive and optionally store it.

    The box is widened first (PMax to the larger of the old and new), so that every write keeps
    PMin <= PMax on the drive.

    Parameters
    ----------
    drive : haac.drive.Drive
        The drive.
    s : Seed
        What to write.
    store : bool, default True
        Command Store afterwards (the values are then loaded at the drive's next boot).

    Returns
    -------
    int or None
        The sequence number of the stored record, None without `store`.

    Raises
    ------
    HaacError
        The drive refused a write (not idle, a range) or the store, or did not answer.
    """
    from haac.drive.device import DriveError
    try:
        for i in range(len(s.p_hat0)):
            drive.set("PMax", max(s.p_max[i], drive.get("PMax", i)), i)
            drive.set("PMin", s.p_min[i], i)
            drive.set("PMax", s.p_max[i], i)
            drive.set("PHat0", s.p_hat0[i], i)
        return None if not store else drive.store()
    except DriveError as e:
        raise HaacError(f"node {drive.node}: {e}") from None


def read(drive: Any, m: int = 3) -> dict[str, list[float]]:
    """PHat0, PMin and PMax of the drive's first `m` parameters: {name: values}.

    Parameters
    ----------
    drive : Drive
        The drive (haac.drive.Drive or anything with its ``get(name, index)``).
    m : int
        The model's number of parameters.
    """
    return {name: [float(drive.get(name, i)) for i in range(m)] for name in NAMES}
