"""The report's figures as PNG bytes (matplotlib Figure objects, no pyplot state).

``fig11.png``        Fig. 11 style: RMS acceleration and displacement vs motor speed;
``fig-severity.png`` velocity RMS vs speed over the zone bands A-D;
``fig-psd.png``      the Welch PSD of every speed, one panel per label;
``fig-campbell.png`` speed-frequency map (PSD in dB) with order lines and fixed-frequency lines.

Deterministic: the PNG carries no software tag or date.
"""

from __future__ import annotations

import io
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ZONE_COLORS = {"A": "#2e7d32", "B": "#9ccc65", "C": "#ffa726", "D": "#e53935"}
MARKERS = "osD^v<>ph*"


def _figure(w: float, h: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), dpi=100)


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue()


def _labels_with_rows(doc: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    return [(lab, v) for lab, v in doc["labels"].items() if v["rows"]]


def fig11(doc: dict[str, Any]) -> bytes:
    """Fig. 11 style: RMS acceleration and displacement vs motor speed, one line per label."""
    fig = _figure(7.0, 6.0)
    ax_a, ax_d = fig.subplots(2, 1, sharex=True)
    for i, (lab, v) in enumerate(doc["labels"].items()):
        rows = v["rows"]
        if not rows:
            continue
        sp = [r["speed_rpm"] for r in rows]
        m = MARKERS[i % len(MARKERS)]
        ax_a.plot(sp, [r["rms_accel_g"] for r in rows], marker=m, label=lab)
        ax_d.plot(sp, [r["rms_disp_mm"] for r in rows], marker=m, label=lab)
        sm = v["summary"]
        color = ax_a.lines[-1].get_color()
        ax_a.axhline(sm["mean_accel_g"], color=color, linestyle=":", linewidth=0.8)
        ax_d.axhline(sm["mean_disp_mm"], color=color, linestyle=":", linewidth=0.8)
    s = doc["settings"]
    ax_a.set_ylabel("RMS acceleration (g)")
    ax_d.set_ylabel("RMS displacement (mm)")
    ax_d.set_xlabel("motor speed (rpm)")
    ax_a.set_title(f"Torsional vibration per speed (high-pass {s['highpass_hz']:g} Hz, order {s['order']}, "
                   f"zero-phase; dotted: mean)", fontsize=9)
    for ax in (ax_a, ax_d):
        ax.grid(True, linewidth=0.5, alpha=0.5)
        if ax.lines:
            ax.legend(fontsize=8)
    fig.tight_layout()
    return _png(fig)


def severity(doc: dict[str, Any]) -> bytes:
    """Velocity RMS per speed over the coloured zone bands of the selected class."""
    sev = doc["settings"]["severity"]
    lim = sev["limits_mm_s"]
    fig = _figure(7.0, 4.2)
    ax = fig.subplots()
    vmax = max([r["rms_velocity_mm_s"] for _, v in _labels_with_rows(doc) for r in v["rows"]] + [lim[1]])
    top = max(1.25 * vmax, 1.1 * lim[1])
    edges = [0.0, *lim, max(top, lim[2] * 1.1)]
    for z, lo, hi in zip("ABCD", edges[:-1], edges[1:]):
        ax.axhspan(lo, hi, color=ZONE_COLORS[z], alpha=0.25, linewidth=0)
        if lo < top:
            ax.text(1.005, (lo + min(hi, top)) / 2, z, transform=ax.get_yaxis_transform(), va="center", fontsize=9)
    for i, (lab, v) in enumerate(_labels_with_rows(doc)):
        rows = v["rows"]
        ax.plot([r["speed_rpm"] for r in rows], [r["rms_velocity_mm_s"] for r in rows],
                marker=MARKERS[i % len(MARKERS)], color="k" if i == 0 else None, label=lab)
    ax.set_ylim(0, top)
    ax.set_xlabel("motor speed (rpm)")
    ax.set_ylabel("RMS velocity (mm/s)")
    ax.set_title(f"Velocity severity, class {sev['class']} (A/B {lim[0]:g}, B/C {lim[1]:g}, C/D {lim[2]:g} mm/s); "
                 f"band-limited {sev['band_hz'][0]:g}-{sev['band_hz'][1]:g} Hz", fontsize=9)
    ax.grid(True, linewidth=0.5, alpha=0.5)
    if ax.lines:
        ax.legend(fontsize=8)
    fig.tight_layout()
    return _png(fig)


def _cmap(n: int) -> list[tuple[float, float, float, float]]:
    from matplotlib import colormaps

    cm = colormaps["viridis"]
    return [cm(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def psd(doc: dict[str, Any]) -> bytes:
    """The pooled Welch PSD of every speed (colour = speed), one panel per label."""
    labs = _labels_with_rows(doc)
    fig = _figure(8.0, 3.2 * max(len(labs), 1))
    axes = np.atleast_1d(fig.subplots(max(len(labs), 1), 1, squeeze=False)[:, 0])
    p = doc["settings"]["psd"]
    for ax, (lab, v) in zip(axes, labs):
        rows = [(r, q) for r, q in zip(v["rows"], doc["_spectra"][lab]) if q is not None]
        for c, (r, q) in zip(_cmap(len(rows)), rows):
            ax.semilogy(q.f_hz[1:], q.density[1:], color=c, linewidth=0.7, label=f"{r['speed_rpm']:g} rpm")
        for ln in v["fixed_lines"]:
            ax.axvline(ln["f_hz"], color="#d81b60", linestyle="--", linewidth=0.9)
            ax.text(ln["f_hz"], 1.0, f" {ln['f_hz']:.1f} Hz (not an order)", transform=ax.get_xaxis_transform(),
                    color="#d81b60", fontsize=7, va="top")
        ax.set_title(f"{lab}: Welch PSD per speed (Hann, {p['nperseg']} samples, {p['resolution_hz']:.3g} Hz)",
                     fontsize=9)
        ax.set_ylabel("PSD (g$^2$/Hz)")
        ax.grid(True, which="major", linewidth=0.5, alpha=0.5)
        if rows:
            ax.set_xlim(0, rows[0][1].f_hz[-1])
            ax.legend(fontsize=6, ncol=2 if len(rows) > 8 else 1, loc="upper right")
    axes[-1].set_xlabel("frequency (Hz)")
    fig.tight_layout()
    return _png(fig)


def _edges(values: npt.ArrayLike) -> npt.NDArray[np.float64]:
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        return np.array([v[0] - 50.0, v[0] + 50.0])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate(([v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]))


def campbell(doc: dict[str, Any]) -> bytes:
    """Speed (y) - frequency (x) map of the PSD in dB, with order lines f = k rpm / 60 and fixed lines."""
    labs = _labels_with_rows(doc)
    fig = _figure(8.0, 3.6 * max(len(labs), 1))
    axes = np.atleast_1d(fig.subplots(max(len(labs), 1), 1, squeeze=False)[:, 0])
    for ax, (lab, v) in zip(axes, labs):
        pairs = [(r, q) for r, q in zip(v["rows"], doc["_spectra"][lab]) if q is not None]
        if not pairs:
            continue
        rows = [r for r, _ in pairs]
        f = pairs[0][1].f_hz
        z = np.array([10 * np.log10(np.maximum(q.density, 1e-30)) for _, q in pairs])
        sp = [r["speed_rpm"] for r in rows]
        lo, hi = np.percentile(z[:, 1:], [5, 99.9])
        df = f[1] - f[0]
        fe = np.concatenate((f - df / 2, [f[-1] + df / 2]))
        mesh = ax.pcolormesh(fe, _edges(sp), z, vmin=lo, vmax=hi, cmap="magma", shading="flat", rasterized=True)
        fig.colorbar(mesh, ax=ax, pad=0.01).set_label("PSD (dB re 1 g$^2$/Hz)", fontsize=8)
        ye = _edges(sp)
        orders = {1, 2, 3}
        orders |= {pk["integer_order"] for r in rows for pk in r["peaks"] if pk["integer_order"]}
        kmax = int(f[-1] / (min(sp) / 60.0)) if min(sp) > 0 else 0
        for k in range(1, min(kmax, 40) + 1):
            strong = k in orders
            if not strong and k > 12:
                continue
            ax.plot([k * ye[0] / 60, k * ye[-1] / 60], [ye[0], ye[-1]], color="white",
                    linewidth=0.9 if strong else 0.4, alpha=0.9 if strong else 0.35, linestyle="--")
            if strong:
                x = min(k * ye[-1] / 60, f[-1])
                y = ye[-1] if k * ye[-1] / 60 <= f[-1] else 60 * f[-1] / k
                ax.annotate(f"{k}x", (x, y), xytext=(-2, -2), textcoords="offset points", color="white",
                            fontsize=7, ha="right", va="top")
        for o in v.get("fractional_orders", []):
            k = o["order"]
            ax.plot([k * ye[0] / 60, k * ye[-1] / 60], [ye[0], ye[-1]], color="#b2ff59", linewidth=0.9,
                    linestyle="-.")
            if k * ye[-1] / 60 <= f[-1]:
                ax.annotate(f"{k:.3g}x", (k * ye[-1] / 60, ye[-1]), xytext=(2, -10), textcoords="offset points",
                            color="#b2ff59", fontsize=7)
        for ln in v["fixed_lines"]:
            ax.axvline(ln["f_hz"], color="#00e5ff", linewidth=1.0, linestyle=":")
            ax.text(ln["f_hz"], ye[0], f" {ln['f_hz']:.1f} Hz", color="#00e5ff", fontsize=7, va="bottom")
        ax.set_xlim(0, f[-1])
        ax.set_ylim(ye[0], ye[-1])
        ax.set_ylabel("motor speed (rpm)")
        ax.set_title(f"{lab}: Campbell diagram (dashed: orders k x rpm/60; dash-dot: fractional orders; "
                     "dotted: fixed-frequency lines)",
                     fontsize=9)
    axes[-1].set_xlabel("frequency (Hz)")
    fig.tight_layout()
    return _png(fig)


def render_all(doc: dict[str, Any]) -> dict[str, bytes]:
    """{file name: PNG bytes} of every figure."""
    return {"fig11.png": fig11(doc), "fig-severity.png": severity(doc), "fig-psd.png": psd(doc),
            "fig-campbell.png": campbell(doc)}
