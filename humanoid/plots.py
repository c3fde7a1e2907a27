"""Gait plots of a surveyed clip (matplotlib, Agg): joint angles over the gait cycle, and a top view.

:func:`gait_cycles` cuts a joint angle into gait cycles (each from a heel strike to the
same foot's next heel strike) and resamples each onto 0–100 % of the cycle;
:func:`plot_gait` draws, for the hip, knee and ankle, the mean ± one standard deviation
over the cycles of each side against the normal bands of REFERENCE.md §4
(:data:`NORMAL_BANDS`), and under them a top view of the centre of mass's and the ZMP's
ground paths over the footprints and the support polygons.

The normal bands are what §4 states at gait events (heel strike 0 %, loading response
≈10 %, heel off ≈40 %, toe off ≈60 %, mid swing ≈80 %): a bar at each event, joined into
an envelope by a smooth (monotone cubic) curve where §4 gives the value at the start and
the end of the cycle. The envelope between the events is a sketch: §4 gives no values
there (the knee's extension in mid stance, for one, is not in it).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .survey import Survey

__all__ = ["NORMAL_BANDS", "CYCLE_PANELS", "gait_cycles", "plot_gait", "plot_cycle"]

#: REFERENCE.md §4, by joint: ``(percent of the cycle, low, high, what)`` in degrees
#: (flexion, dorsiflexion positive). The swing peak of the knee is placed at 70 %, early swing
#: between toe off (60 %) and mid swing (80 %); §4 says only "in swing".
NORMAL_BANDS: dict[str, tuple[tuple[float, float, float, str], ...]] = {
    "hip": (
        (0.0, 20.0, 30.0, "20–30° flexion at heel strike"),
        (50.0, -12.0, -8.0, "≈10° extension at ≈50 %"),
        (100.0, 20.0, 30.0, "heel strike"),
    ),
    "knee": (
        (0.0, 0.0, 5.0, "≈0–5° at heel strike"),
        (10.0, 15.0, 20.0, "15–20° in loading response"),
        (60.0, 37.0, 43.0, "≈40° at toe off"),
        (70.0, 60.0, 70.0, "60–70° peak in swing"),
        (100.0, 0.0, 5.0, "heel strike"),
    ),
    "ankle": (
        (40.0, 5.0, 10.0, "5–10° dorsiflexion before heel off"),
        (60.0, -25.0, -20.0, "20–25° plantarflexion at toe off"),
    ),
}

_SIDE_COLORS = {"l": (0.16, 0.42, 0.85), "r": (0.95, 0.52, 0.10)}
_SIDE_NAMES = {"l": "left", "r": "right"}
_PCT = np.linspace(0.0, 100.0, 101)


def gait_cycles(angle: np.ndarray, times: np.ndarray, heel_strikes) -> np.ndarray:
    """One row per gait cycle: ``angle`` from each heel strike to the next, resampled to 0..100 % (101 points).

    Parameters
    ----------
    angle : array_like, shape (T,)
    times : array_like, shape (T,)
        Seconds.
    heel_strikes : sequence of int
        Frames of one foot's heel strikes, increasing.

    Returns
    -------
    ndarray, shape (C, 101)

    Examples
    --------
    >>> t = np.arange(0, 2.01, 0.01)
    >>> cyc = gait_cycles(np.sin(2 * np.pi * t), t, [0, 100, 200])
    >>> cyc.shape, bool(np.allclose(cyc[0], np.sin(2 * np.pi * np.linspace(0, 1, 101)), atol=1e-3))
    ((2, 101), True)
    """
    angle = np.asarray(angle, dtype=np.float64)
    times = np.asarray(times, dtype=np.float64)
    hs = [int(h) for h in heel_strikes]
    rows = []
    for a, b in zip(hs[:-1], hs[1:]):
        if b <= a:
            raise ValueError(f"heel strikes must increase, got {a} then {b}")
        u = 100.0 * (times[a : b + 1] - times[a]) / (times[b] - times[a])
        rows.append(np.interp(_PCT, u, angle[a : b + 1]))
    return np.array(rows).reshape(-1, _PCT.size)


def _output(out) -> tuple[Path, str]:
    """The output path and its extension, checked: ``.png``, ``.pdf`` or ``.svg`` in a folder that exists."""
    path = Path(os.fspath(out))
    ext = path.suffix.lower()
    if ext not in (".png", ".pdf", ".svg"):
        raise ValueError(f"output {str(path)!r}: the extension must be .png, .pdf or .svg")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"output {str(path)!r}: no directory {str(path.parent)!r}")
    return path, ext


def _envelope(bands):
    """Low and high curves over 0..100 % through the band's anchors, or None without both ends."""
    from scipy.interpolate import PchipInterpolator

    pct = np.array([b[0] for b in bands])
    if pct[0] > 0 or pct[-1] < 100:
        return None
    lo = PchipInterpolator(pct, [b[1] for b in bands])(_PCT)
    hi = PchipInterpolator(pct, [b[2] for b in bands])(_PCT)
    return lo, hi


def plot_gait(survey: "Survey", out, *, title: str | None = None, dpi: int = 110) -> Path:
    """Write the gait figure of a surveyed clip to ``out`` (``.png``, ``.pdf`` or ``.svg``).

    Top: hip, knee and ankle sagittal angles (degrees; definitions in
    :func:`humanoid.gait.gait_figures`) over the normalised gait cycle, mean ± one
    standard deviation per side, toe off marked, with the normal bands of REFERENCE.md §4.
    Bottom: a top view (forward along the walk to the right, the walker's left up) of the
    CoM's and the ZMP's ground paths over the footprints and the support polygons.
    Written to a temporary file beside ``out`` and renamed over it.

    Raises ``ValueError`` for another extension.
    """
    # A bare Figure renders with Agg (or the vector backends) by itself: no pyplot, no global backend.
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon

    path, ext = _output(out)

    clip = survey.clip
    t = clip.times
    gait = survey.gait
    # the top view at equal scale: its panel is as tall as the walk is wide (within limits)
    xz = np.concatenate([survey.com[:, [0, 2]]] + [fp.outline[:, [0, 2]] for fp in survey.footprints])
    view_lo, view_hi = xz.min(axis=0) - 0.15, xz.max(axis=0) + 0.15
    span = np.maximum(view_hi - view_lo, 0.6)
    mid = 0.5 * (view_lo + view_hi)
    view_lo, view_hi = mid - span / 2, mid + span / 2
    top_h = float(np.clip(11.0 * span[0] / span[1], 1.4, 6.0))
    fig = Figure(figsize=(12.0, 4.2 + top_h + 0.9), dpi=dpi, layout="constrained")
    grid = fig.add_gridspec(2, 3, height_ratios=(4.2, top_h))
    deg = 180.0 / np.pi
    n_cycles = {}
    for col, joint in enumerate(("hip", "knee", "ankle")):
        ax = fig.add_subplot(grid[0, col])
        bands = NORMAL_BANDS[joint]
        env = _envelope(bands)
        if env is not None:
            ax.fill_between(_PCT, env[0], env[1], color="0.85", lw=0, zorder=0,
                            label="normal (REFERENCE §4, sketch)")
        for pct, lo, hi, _what in bands:
            ax.plot([pct, pct], [lo, hi], color="0.45", lw=5, solid_capstyle="butt", zorder=1,
                    label="normal at the event (§4)" if pct == bands[0][0] else None)
        drawn = False
        if gait is not None:
            for s in ("l", "r"):
                foot = _SIDE_NAMES[s]
                hs = gait.heel_strikes.get(foot, np.zeros(0, int))
                key = f"{s}_{joint}"
                if key not in gait.angles or len(hs) < 2:
                    continue
                cyc = gait_cycles(gait.angles[key] * deg, t, hs)
                n_cycles[foot] = len(cyc)
                mean, sd = cyc.mean(axis=0), cyc.std(axis=0)
                color = _SIDE_COLORS[s]
                ax.fill_between(_PCT, mean - sd, mean + sd, color=color, alpha=0.22, lw=0, zorder=2)
                ax.plot(_PCT, mean, color=color, lw=2.0, zorder=3, label=f"{foot} (n = {len(cyc)})")
                drawn = True
                to = _toe_off_percent(gait, foot, hs, t)
                if to is not None:
                    ax.axvline(to, color=color, lw=1.0, ls="--", zorder=2)
        ax.set_xlim(0, 100)
        ax.set_xlabel("gait cycle (%), heel strike to heel strike")
        ax.set_ylabel({"hip": "hip flexion (°)", "knee": "knee flexion (°)", "ankle": "ankle dorsiflexion (°)"}[joint])
        ax.set_title(joint, fontsize=11)
        ax.grid(True, color="0.92", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        if col == 0:
            ax.legend(fontsize=8, loc="upper center", frameon=False)
        if not drawn:
            why = "no two-footed gait to measure" if gait is None else "no complete gait cycle detected"
            ax.text(0.5, 0.5, why, transform=ax.transAxes, ha="center", va="center", color="0.3")

    # ---- top view: forward (+Z) to the right, the walker's left (+X) up
    ax = fig.add_subplot(grid[1, :])
    for k in range(0, clip.num_frames, max(1, clip.num_frames // 120)):
        poly = survey.support[k]
        if len(poly) >= 3:
            ax.add_patch(Polygon(poly[:, ::-1], closed=True, fc=(0.98, 0.84, 0.10, 0.06), ec=(0.85, 0.7, 0.0, 0.25), lw=0.6))
    for fp in survey.footprints:
        color = {"left": _SIDE_COLORS["l"], "right": _SIDE_COLORS["r"]}.get(fp.foot, (0.4, 0.4, 0.4))
        ax.add_patch(Polygon(fp.outline[:, [2, 0]], closed=True, fc=(*color, 0.45), ec=color, lw=1.2))
    com = survey.com
    what = "CoM" if survey.annotation.has_masses else "pelvis (no segment masses)"
    ax.plot(com[:, 2], com[:, 0], color=(0.55, 0.15, 0.70), lw=1.8, label=f"{what} (ground track)")
    note = ""
    if survey.zmp is not None:
        near = survey.zmp_drawable()
        zz = np.where(near[:, None], survey.zmp, np.nan)
        ax.plot(zz[:, 1], zz[:, 0], color=(0.10, 0.65, 0.25), lw=1.3, label="ZMP (multi-body)")
        hidden = int((~near).sum())
        if hidden:
            note = (f"; the ZMP is not drawn at {hidden} of {len(near)} frames where it is more than "
                    f"{0.3 * survey.annotation.stature:.2f} m from the CoM or jumps "
                    "(noise of twice-differentiated positions)")
    ax.plot([], [], color=(0.85, 0.7, 0.0), lw=4, alpha=0.5, label="support polygons")
    ax.plot([], [], color=_SIDE_COLORS["l"], lw=6, alpha=0.6, label="left footprints")
    ax.plot([], [], color=_SIDE_COLORS["r"], lw=6, alpha=0.6, label="right footprints")
    ax.set_xlim(view_lo[1], view_hi[1])
    ax.set_ylim(view_lo[0], view_hi[0])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("z (m), forward")
    ax.set_ylabel("x (m), left")
    ax.set_title("top view", fontsize=11, loc="left")
    ax.grid(True, color="0.92", lw=0.8)
    ax.legend(fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=6, frameon=False, borderaxespad=0.2)

    meta = clip.skeleton.meta
    name = title if title is not None else meta.get("usd_source", meta.get("source", clip.skeleton.name))
    cycles = ", ".join(f"{n} {foot}" for foot, n in n_cycles.items()) or "none"
    fig.suptitle(f"{os.path.basename(str(name))}: {clip.num_frames} frames at {clip.fps:g} fps, "
                 f"stature {survey.annotation.stature:.2f} m; gait cycles: {cycles}", fontsize=12)
    fig.text(0.5, -0.01,
             "Angles as in humanoid.gait.gait_figures, mean ± 1 SD over each side's cycles; dashed: mean toe off. "
             "Grey: normal adult walking, shared/REFERENCE.md §4 (dark bars: the values §4 gives at heel strike, "
             "loading response ≈10 %, heel off ≈40 %, toe off ≈60 % and in swing; light envelope: a smooth sketch "
             "joining them)" + note + ".",
             ha="center", va="top", fontsize=8, wrap=True, color="0.25")
    from .atomic import replacing

    with replacing(path) as tmp:
        fig.savefig(tmp, format=ext[1:], bbox_inches="tight", pad_inches=0.15)
    return path


def _toe_off_percent(gait, foot: str, hs, t) -> float | None:
    to = gait.toe_offs.get(foot, np.zeros(0, int))
    vals = []
    for a, b in zip(hs[:-1], hs[1:]):
        inside = to[(to > a) & (to < b)]
        if inside.size:
            vals.append(100.0 * (t[inside[0]] - t[a]) / (t[b] - t[a]))
    return float(np.mean(vals)) if vals else None


#: The mean-cycle panels of :func:`plot_cycle`: angle name, axis label.
CYCLE_PANELS = (
    ("thigh", "thigh inclination (°), forward +"),
    ("hip", "hip flexion (°)"),
    ("knee", "knee flexion (°)"),
    ("ankle", "ankle dorsiflexion (°)"),
    ("toe", "toe (MTP) dorsiflexion (°)"),
    ("shoulder", "shoulder flexion (°)"),
)


def plot_cycle(cycle, out, *, reference=None, labels=("file", "reference"), title: str | None = None,
               dpi: int = 110) -> Path:
    """Write the mean sagittal curves of a :class:`humanoid.cycle.GaitCycle` over the cycle to ``out``
    (``.png``, ``.pdf``, ``.svg``): mean ± 1 SD over its cycles, beside a reference cycle's mean ± 1 SD
    (dashed) and the normal bands of REFERENCE.md §4 (:data:`NORMAL_BANDS`), the RMS of the mean
    curves in each panel's title. Written atomically; ``ValueError`` for another extension."""
    from matplotlib.figure import Figure

    from .atomic import replacing
    from .cycle import PCT, rms_against

    path, ext = _output(out)
    deg = 180.0 / np.pi
    rms = rms_against(cycle, reference, names=[n for n, _ in CYCLE_PANELS]) if reference is not None else {}
    fig = Figure(figsize=(13.0, 7.6), dpi=dpi, layout="constrained")
    for k, (name, ylabel) in enumerate(CYCLE_PANELS):
        ax = fig.add_subplot(2, 3, k + 1)
        bands = NORMAL_BANDS.get(name, ())
        env = _envelope(bands) if bands else None
        if env is not None:
            ax.fill_between(PCT, env[0], env[1], color="0.88", lw=0, zorder=0, label="normal (§4, sketch)")
        for pct, lo, hi, _what in bands:
            ax.plot([pct, pct], [lo, hi], color="0.45", lw=5, solid_capstyle="butt", zorder=1,
                    label="normal at the event (§4)" if pct == bands[0][0] else None)
        for cyc, label, color, ls in ((reference, labels[1], (0.2, 0.2, 0.2), "--"), (cycle, labels[0], (0.16, 0.42, 0.85), "-")):
            if cyc is None or name not in cyc.curves:
                continue
            m, sd = cyc.mean(name) * deg, cyc.sd(name) * deg
            ax.fill_between(PCT, m - sd, m + sd, color=color, alpha=0.15, lw=0, zorder=2)
            ax.plot(PCT, m, color=color, lw=2.0, ls=ls, zorder=3, label=f"{label} (n = {cyc.count(name)})")
            to = cyc.toe_off_pct(name)
            if to is not None:
                ax.axvline(to, color=color, lw=0.9, ls=":", zorder=2)
        head = name if name not in rms else f"{name}: RMS {rms[name] * deg:.1f}°"
        ax.set_title(head, fontsize=11)
        ax.set_xlim(0, 100)
        ax.set_xlabel("gait cycle (%), heel strike to heel strike")
        ax.set_ylabel(ylabel)
        ax.grid(True, color="0.92", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.8)
        if name not in cycle.curves:
            ax.text(0.5, 0.5, "not measured", transform=ax.transAxes, ha="center", va="center", color="0.3")
        if k == 0:
            ax.legend(fontsize=8, loc="upper right", frameon=False)
    fig.suptitle(title or f"{labels[0]}" + (f" against {labels[1]}" if reference is not None else ""), fontsize=12)
    fig.text(0.5, -0.01, "Angles as defined in humanoid.cycle, mean ± 1 SD over cycles; dotted: mean toe off. "
             "Grey: normal adult walking, shared/REFERENCE.md §4.", ha="center", va="top", fontsize=8, color="0.25")
    with replacing(path) as tmp:
        fig.savefig(tmp, format=ext[1:], bbox_inches="tight", pad_inches=0.15)
    return path
