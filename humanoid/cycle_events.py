"""Gait events of the mean cycle (:mod:`humanoid.cycle`) beside the bands of natural walking (issue
14), the CMP–ZMP separation, pops, and the RMS against the CMU 07_01 reference: report figures.

:func:`events_of` reads the events off one cycle's curves (degrees, percent of the cycle):

* knee: at heel strike (0 %); loading peak, the maximum over 0 % to half the toe-off time, and
  where; late-stance minimum, from the loading peak to toe off; at toe off; the swing peak, the
  maximum after toe off, and where; the dip between toe off and the swing peak: the largest fall
  below the running maximum (0 when the knee rises all the way);
* thigh: how far behind vertical it gets (minus the minimum inclination);
* ankle: plantarflexion in loading (minus the minimum over 0–20 %), peak dorsiflexion in stance
  (maximum over 0 % to toe off), plantarflexion at toe off, and the largest ``|angle|`` through
  mid and late swing (the last two thirds of the swing);
* toe (MTP) dorsiflexion at toe off;
* shoulder flexion peak to peak; elbow: its flexion where the shoulder is most flexed (the
  forward swing) minus where it is most extended (the back swing), of the same cycle;
* thorax and pelvis yaw: each one's peak to peak, their correlation over the cycle, the lag
  between the thorax and the counter-rotating pelvis (the size of the circular shift, percent of
  the cycle, best correlating the thorax with the pelvis negated), the thorax's
  yaw peak to peak over the pelvis's, and their relative phase: how far the thorax's first
  harmonic trails the pelvis's (degrees, −180 to 180; 0 in phase, 180 a mirror: the relative
  Fourier phase at the thorax's main frequency of Lamoth, Beek & Meijer 2002, Gait Posture 16);
* head: largest ``|pitch|`` and ``|yaw|`` (from neutral, from the travel direction) and their
  peaks to peak; the head pitch's dominant harmonic per stride, and how far its second
  harmonic (twice per stride, the nods) trails the trunk's rise and fall's (``trunk_rise``),
  percent of the cycle, −25 to 25; trunk pitch: its peak to peak and its dominant harmonic per
  stride (2 = twice per cycle). Harmonics are of the curve less its chord (0 % to 100 %).

:data:`NATURAL_GAIT` holds each figure's band. **The one switch**: a norm's ``hard`` flag; True
makes a value outside its band fail the report (a check), False shows it as informative. All are
informative until the walk generator meets them; the thorax–pelvis correlation is a check (a thorax
that mirrors the pelvis, −1, is what issue 14 found; people's, and CMU 07_01's −0.80, never are).
The trunk's pitch, peak to peak, was a check for a while and is not: a walk of six footprints
leaning 8° forward (the trunk_lean knob's range is 0–10°) read 4.3° over its two cycles, the
lean's own rise and fall at the start and the stop counted as pitch (the cycle less its chord,
as the harmonics take it, reads 2.3° and 3.5°; a measure made so is for a later change).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Mapping

import numpy as np

from . import cmp, compiled
from .balance import G
from .cycle import LENGTHS, PCT, GaitCycle, gait_cycle, rms_against
from .errors import HumanoidError
from .gait import GaitNorm
from .report import Figure, Report, finite_or_none, in_band

__all__ = ["NATURAL_GAIT", "REFERENCE_CURVES", "reference_curves", "events_of", "cycle_events", "pop_ratio",
           "cmp_zmp_p90", "natural_gait_figures"]

_ISSUE = "issue 14 (natural gait), on REFERENCE.md §4"
_HM = "issue 14 (natural gait)"
_CMU = "RMS over the mean cycle against CMU 07_01 (humanoid/data/cmu_07_01_cycle.json)"
_TRUNK = ("issue 14; Lamoth, Beek & Meijer 2002 (Gait Posture 16), van Emmerik & Wagenaar 1996 (J. Biomech. 29), "
          "Thorstensson et al. 1984 (Acta Physiol. Scand. 121)")
_HEAD = "issue 14; Pozzo, Berthoz & Lefort 1990 (Exp. Brain Res. 82), Hirasaki et al. 1999 (Exp. Brain Res. 127)"

#: The bands of natural walking. Flip ``hard`` to True (here, and only here) to make a band a check.
NATURAL_GAIT: tuple[GaitNorm, ...] = (
    GaitNorm("cycle.knee_heel_strike", "knee flexion at heel strike", "deg", "≤ 8", (None, 8.0), False, _ISSUE),
    GaitNorm("cycle.knee_loading_peak", "knee loading peak", "deg", "12–22", (12.0, 22.0), False, _ISSUE),
    GaitNorm("cycle.knee_loading_peak_pct", "knee loading peak, when", "%", "8–18", (8.0, 18.0), False, _ISSUE),
    GaitNorm("cycle.knee_late_stance_min", "knee minimum in late stance", "deg", "≤ 10", (None, 10.0), False, _ISSUE),
    GaitNorm("cycle.knee_toe_off", "knee flexion at toe off", "deg", "35–45", (35.0, 45.0), False, _ISSUE),
    GaitNorm("cycle.knee_swing_dip", "knee dip between toe off and the swing peak", "deg", "0 (≤ 1)", (None, 1.0), False, _HM),
    GaitNorm("cycle.knee_swing_peak", "knee swing peak", "deg", "58–70", (58.0, 70.0), False, _ISSUE),
    GaitNorm("cycle.knee_swing_peak_pct", "knee swing peak, when", "%", "68–76", (68.0, 76.0), False, _ISSUE),
    GaitNorm("cycle.thigh_behind_vertical", "thigh behind vertical, late stance", "deg", "≥ 15", (15.0, None), False, _HM),
    GaitNorm("cycle.ankle_loading_plantarflexion", "ankle plantarflexion in loading", "deg", "5–10", (5.0, 10.0), False, _ISSUE),
    GaitNorm("cycle.ankle_peak_dorsiflexion", "ankle peak dorsiflexion in stance", "deg", "8–15", (8.0, 15.0), False, _HM),
    GaitNorm("cycle.ankle_plantarflexion_toe_off", "ankle plantarflexion at toe off", "deg", "15–25", (15.0, 25.0), False, _ISSUE),
    GaitNorm("cycle.ankle_swing_max_abs", "ankle |angle| in mid and late swing", "deg", "≤ 10", (None, 10.0), False, _HM),
    GaitNorm("cycle.toe_dorsiflexion_toe_off", "toe (MTP) dorsiflexion at toe off", "deg", "40–60", (40.0, 60.0), False, _HM),
    GaitNorm("cycle.shoulder_flexion_ptp", "shoulder flexion swing, peak to peak", "deg", "35–50 at 1.3 m/s", (35.0, 50.0), False, _ISSUE),
    GaitNorm("cycle.elbow_forward_minus_back", "elbow flexion, forward swing minus back swing", "deg", "more flexed forward (> 0)", (0.0, None), False, _ISSUE),
    GaitNorm("cycle.thorax_yaw_ptp", "thorax transverse rotation, peak to peak", "deg", "≈ 7–10 at normal speed", (5.0, 12.0), False, _TRUNK),
    GaitNorm("cycle.pelvis_yaw_ptp", "pelvis transverse rotation, peak to peak", "deg", "≈ 8–10 (REFERENCE.md §4: ±4)", (6.0, 14.0), False, _TRUNK),
    GaitNorm("cycle.thorax_pelvis_correlation", "thorax against pelvis yaw, correlation", "", "not a mirror (> −0.95); counter-rotating (< 0) at normal speed", (-0.95, None), True, _HM),
    GaitNorm("cycle.thorax_pelvis_lag", "thorax yaw's phase against the pelvis's counter-rotation, |lag|", "%", "a lag (≥ 1)", (1.0, None), False, _HM),
    GaitNorm("cycle.thorax_pelvis_phase", "thorax rotation trailing the pelvis's, relative phase", "deg", "in phase (0) slow, towards anti-phase (180) fast; 100–165 at 1.3 m/s", (100.0, 165.0), False, _TRUNK),
    GaitNorm("cycle.thorax_pelvis_amplitude", "thorax yaw over pelvis yaw, peak to peak", "", "its own amplitude (0.6–1.25)", (0.6, 1.25), False, _TRUNK),
    GaitNorm("cycle.head_pitch_max_abs", "head pitch from neutral, largest", "deg", "≤ 3", (None, 3.0), False, _HEAD),
    GaitNorm("cycle.head_yaw_max_abs", "head yaw from the travel direction, largest", "deg", "≤ 3", (None, 3.0), False, _HEAD),
    GaitNorm("cycle.head_pitch_ptp", "head pitch, peak to peak", "deg", "not frozen, small nods (0.5–4)", (0.5, 4.0), False, _HEAD),
    GaitNorm("cycle.head_yaw_ptp", "head yaw, peak to peak", "deg", "not frozen (≥ 0.5)", (0.5, None), False, _HEAD),
    GaitNorm("cycle.head_pitch_per_stride", "head pitch oscillations per stride", "", "2", (2.0, 2.0), False, _HEAD),
    GaitNorm("cycle.head_pitch_lag", "head nods trailing the trunk's rise and fall", "%", "a lag (0–15)", (0.0, 15.0), False, _HEAD),
    GaitNorm("cycle.trunk_pitch_ptp", "trunk pitch, peak to peak", "deg", "≈ 2–4", (2.0, 4.0), False, _TRUNK),
    GaitNorm("cycle.trunk_pitch_per_stride", "trunk pitch oscillations per stride", "", "2", (2.0, 2.0), False, _TRUNK),
    GaitNorm("cycle.inner_knee_heel_strike", "inner knee at heel strike in turns", "deg", "as straight walking, ±5 (≤ 13)", (None, 13.0), False, _HM),
    GaitNorm("cycle.rms_thigh", "thigh inclination RMS against CMU 07_01", "deg", "≤ 6", (None, 6.0), False, _CMU),
    GaitNorm("cycle.rms_hip", "hip flexion RMS against CMU 07_01", "deg", "≤ 8", (None, 8.0), False, _CMU),
    GaitNorm("cycle.rms_knee", "knee flexion RMS against CMU 07_01", "deg", "(held to the events)", None, False, _CMU),
    GaitNorm("cycle.rms_ankle", "ankle RMS against CMU 07_01", "deg", "≤ 6", (None, 6.0), False, _CMU),
    GaitNorm("cmp_zmp_separation_p90", "CMP–ZMP separation, 90th percentile of frames", "cm", "≤ 9 (Herr & Popovic 2008)", (None, 9.0), False, _HM),
    GaitNorm("pop_ratio", "a joint's largest angular acceleration over its 99th percentile, worst joint", "", "≤ 1.5", (None, 1.5), False, _HM),
)

#: The stored mean curves of CMU 07_01 (radians over 101 samples), written by :func:`reference_curves`.
REFERENCE_CURVES = Path(__file__).resolve().parent / "data" / "cmu_07_01_cycle.json"


_READ: dict = {}  # (path, mtime, size) -> the curves of the file as last read


def reference_curves(path=REFERENCE_CURVES) -> dict[str, np.ndarray]:
    """The stored reference mean curves ``{name: (101,) radians}``, new arrays (the file is parsed
    again only when it changed: every walk's report takes the RMS against it)."""
    from .files import read_json

    try:
        st = os.stat(path)
        key = (os.fspath(path), st.st_mtime_ns, st.st_size)
    except (OSError, TypeError, ValueError):
        key = None  # (read_json says what is wrong with it)
    curves = _READ.get(key) if key is not None else None
    if curves is None:
        data = read_json(path, "reference curves")
        curves = {k: np.asarray(v, dtype=np.float64) for k, v in data["mean_rad"].items()}
        if key is not None:
            _READ.clear()
            _READ[key] = curves
    return {k: v.copy() for k, v in curves.items()}


def write_reference_curves(cycle: GaitCycle, path, *, source: str) -> Path:
    """Store a cycle's mean curves (radians; the angles, not the lengths) as the reference JSON."""
    names = [n for n in cycle.curves if n not in LENGTHS]
    data = {"source": source, "definitions": "humanoid.cycle (module docstring)", "pct": PCT.tolist(),
            "cycles": {n: cycle.count(n) for n in names},
            "toe_off_pct": cycle.toe_off_pct(),
            "mean_rad": {n: [round(float(x), 7) for x in cycle.mean(n)] for n in names}}
    p = Path(path)
    p.write_text(json.dumps(data, indent=1) + "\n")
    return p


def _at(curves, pct):
    """``np.interp(pct[c], PCT, curves[c])`` for every row ``c`` at once (numpy's own formula)."""
    rows = np.arange(curves.shape[0])
    j = np.clip(np.searchsorted(PCT, pct, side="right") - 1, 0, PCT.size - 1)
    jn = np.minimum(j + 1, PCT.size - 1)
    lo, hi = curves[rows, j], curves[rows, jn]
    with np.errstate(invalid="ignore", divide="ignore"):
        v = (hi - lo) / (PCT[jn] - PCT[j]) * (pct - PCT[j]) + lo
    return np.where(pct < PCT[0], curves[:, 0], np.where((j == PCT.size - 1) | (PCT[j] == pct), lo, v))


def _win(lo, hi):
    """``(C, 101)`` masks of the samples within ``[lo, hi]`` (each ``(C,)``), as ``events_of`` cuts them."""
    return (PCT >= np.asarray(lo)[:, None] - 1e-9) & (PCT <= np.asarray(hi)[:, None] + 1e-9)


def _argmax_in(curves, w):
    """Per row, the first index of the largest value where ``w``: (rows, index)."""
    rows = np.arange(curves.shape[0])
    return rows, np.argmax(np.where(w, curves, -np.inf), axis=1)


def _ptp(c):
    return c.max(axis=1) - c.min(axis=1)


def _events(curves: Mapping[str, np.ndarray], to: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The events of :func:`events_of` for ``C`` cycles at once: ``curves`` by name ``(C, 101)``
    (degrees), ``to (C,)`` toe off (percent, NaN for none); ``{key: (values (C,), measured (C,))}``."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    has_to = np.isfinite(to)
    C = to.size
    every = np.ones(C, bool)
    t = np.where(has_to, to, 50.0)  # (a stand-in where there is no toe off; those rows are not measured)
    k = curves.get("knee")
    if k is not None:
        out["cycle.knee_heel_strike"] = (k[:, 0].copy(), every)
        if has_to.any():
            rows, i = _argmax_in(k, _win(np.zeros(C), t / 2.0))
            out["cycle.knee_loading_peak"], out["cycle.knee_loading_peak_pct"] = (k[rows, i], has_to), (PCT[i], has_to)
            out["cycle.knee_late_stance_min"] = (np.where(_win(PCT[i], t), k, np.inf).min(axis=1), has_to)
            k_to = _at(k, t)
            out["cycle.knee_toe_off"] = (k_to, has_to)
            rows, j = _argmax_in(k, _win(t, np.full(C, 100.0)))
            out["cycle.knee_swing_peak"], out["cycle.knee_swing_peak_pct"] = (k[rows, j], has_to), (PCT[j], has_to)
            # the knee from toe off to the swing peak: its value at toe off, then the samples after
            # toe off up to the peak's; the largest fall below the running maximum
            idx = np.arange(PCT.size)
            seg = _win(t, PCT[j]) & (PCT > t[:, None])
            first = np.where(seg.any(axis=1), np.argmax(seg, axis=1), PCT.size)
            path = np.concatenate((k_to[:, None], np.where(idx < first[:, None], k_to[:, None], k)), axis=1)
            fall = np.maximum.accumulate(path, axis=1) - path
            keep = np.concatenate((every[:, None], seg), axis=1)
            out["cycle.knee_swing_dip"] = (np.where(keep, fall, 0.0).max(axis=1), has_to)
    th = curves.get("thigh")
    if th is not None:
        out["cycle.thigh_behind_vertical"] = (-th.min(axis=1), every)
    a = curves.get("ankle")
    if a is not None:
        out["cycle.ankle_loading_plantarflexion"] = (-a[:, _win(np.zeros(1), np.full(1, 20.0))[0]].min(axis=1), every)
        if has_to.any():
            out["cycle.ankle_peak_dorsiflexion"] = (np.where(_win(np.zeros(C), t), a, -np.inf).max(axis=1), has_to)
            out["cycle.ankle_plantarflexion_toe_off"] = (-_at(a, t), has_to)
            w = _win(t + (100.0 - t) / 3.0, np.full(C, 100.0))
            out["cycle.ankle_swing_max_abs"] = (np.where(w, np.abs(a), -np.inf).max(axis=1), has_to)
    toe = curves.get("toe")
    if toe is not None and has_to.any():
        out["cycle.toe_dorsiflexion_toe_off"] = (_at(toe, t), has_to)
    sh = curves.get("shoulder")
    if sh is not None:
        out["cycle.shoulder_flexion_ptp"] = (_ptp(sh), every)
        el = curves.get("elbow")
        if el is not None and el.shape == sh.shape:
            rows = np.arange(C)
            out["cycle.elbow_forward_minus_back"] = (el[rows, np.argmax(sh, axis=1)] - el[rows, np.argmin(sh, axis=1)], every)
    py, ty = curves.get("pelvis_yaw"), curves.get("thorax_yaw")
    if py is not None and ty is not None:
        p = py[:, :100] - py[:, :100].mean(axis=1, keepdims=True)
        q = ty[:, :100] - ty[:, :100].mean(axis=1, keepdims=True)
        moves = (_ptp(p) > 1e-9) & (_ptp(q) > 1e-9)
        if moves.any():
            # np.corrcoef(p, q)[0, 1], row by row
            pc, qc = p - p.mean(axis=1, keepdims=True), q - q.mean(axis=1, keepdims=True)
            with np.errstate(invalid="ignore", divide="ignore"):
                r = (np.einsum("ij,ij->i", pc, qc) / 99.0 / np.sqrt(np.einsum("ij,ij->i", pc, pc) / 99.0)
                     / np.sqrt(np.einsum("ij,ij->i", qc, qc) / 99.0))
                amp = _ptp(ty) / _ptp(py)
            out["cycle.thorax_pelvis_correlation"] = (np.clip(r, -1.0, 1.0), moves)
            # xc[s] = Σᵢ q[i] · −p[i − s] (circular): the cross-correlation, by the FFT
            xc = -np.fft.irfft(np.fft.rfft(q, axis=1) * np.conj(np.fft.rfft(p, axis=1)), n=100, axis=1)
            s = np.argmax(xc, axis=1)
            out["cycle.thorax_pelvis_lag"] = (np.abs(np.where(s <= 50, s, s - 100)).astype(np.float64), moves)
            out["cycle.thorax_pelvis_amplitude"] = (amp, moves)
            a_p, a_t = _harmonic(py, 1), _harmonic(ty, 1)
            out["cycle.thorax_pelvis_phase"] = (np.degrees(np.angle(a_p * np.conj(a_t))), moves)
        out["cycle.pelvis_yaw_ptp"], out["cycle.thorax_yaw_ptp"] = (_ptp(py), every), (_ptp(ty), every)
    for n in ("head_pitch", "head_yaw"):
        c = curves.get(n)
        if c is not None:
            out[f"cycle.{n}_max_abs"] = (np.abs(c).max(axis=1), every)
            out[f"cycle.{n}_ptp"] = (_ptp(c), every)
    tp = curves.get("trunk_pitch")
    if tp is not None:
        out["cycle.trunk_pitch_ptp"] = (_ptp(tp), every)
        out["cycle.trunk_pitch_per_stride"] = _dominant(tp)
    hp, rise = curves.get("head_pitch"), curves.get("trunk_rise")
    if hp is not None:
        out["cycle.head_pitch_per_stride"] = _dominant(hp)
        if rise is not None:
            h_p, h_r = _harmonic(hp, 2), _harmonic(rise, 2)
            nods = (np.abs(h_p) > 1e-9) & (np.abs(h_r) > 1e-12)
            # x = |h| cos(2θ + arg h) peaks at θ = −arg h / 2: the nods trail the rise by (arg h_r − arg h_p) / 2
            out["cycle.head_pitch_lag"] = (np.angle(h_r * np.conj(h_p)) / (4 * np.pi) * 100.0, nods)
    return out


def _spectrum(c) -> np.ndarray:
    """Per row, the discrete Fourier transform of the cycle less its chord (0 % to 100 %), ``(C, 51)``."""
    x = c - (c[:, :1] + (PCT / 100.0) * (c[:, -1:] - c[:, :1]))
    return np.fft.rfft(x[:, :100], axis=1)


def _harmonic(c, k: int) -> np.ndarray:
    """Per row, the complex amplitude of harmonic ``k`` of the cycle less its chord (0 % to 100 %):
    the row is ``|h| cos(2π k p / 100 + arg h)`` in it, ``p`` the percent."""
    return _spectrum(c)[:, k] / 50.0


def _dominant(c):
    """Per row, the dominant harmonic (1–6 per cycle) of the cycle less its chord, and which rows move."""
    amp = np.abs(_spectrum(c))[:, 1:7]
    return (1 + np.argmax(amp, axis=1)).astype(np.float64), amp.max(axis=1) > 1e-9


def events_of(curves: Mapping[str, np.ndarray], toe_off_pct: float | None) -> dict[str, float | None]:
    """The events of one cycle (module docstring): ``{figure key: value}`` (degrees, percent of
    the cycle, ratios). ``curves`` by angle name, each ``(101,)`` in **degrees** (``trunk_rise`` in metres)."""
    to = toe_off_pct if toe_off_pct is not None and math.isfinite(toe_off_pct) else math.nan
    ev = _events({n: np.asarray(c, dtype=np.float64)[None, :] for n, c in curves.items()}, np.array([to]))
    return {k: (float(v[0]) if ok[0] else None) for k, (v, ok) in ev.items()
            if ok[0] or k in ("cycle.trunk_pitch_per_stride", "cycle.head_pitch_per_stride")}


def cycle_events(cycle: GaitCycle) -> dict[str, tuple[float | None, tuple[float, ...]]]:
    """Every event of :func:`events_of`: ``{key: (value on the mean cycle, per-cycle values)}``."""
    deg = {n: 1.0 if n in LENGTHS else 180.0 / np.pi for n in cycle.curves}  # (lengths stay metres)
    mean = {n: cycle.mean(n) * deg[n] for n in cycle.curves}
    ev = events_of(mean, cycle.toe_off_pct())
    C = cycle.count("knee")
    per = _events({n: c * deg[n] for n, c in cycle.curves.items() if c.shape[0] == C},
                  np.asarray(cycle.toe_off["knee"], dtype=np.float64)) if C else {}
    return {k: (v, tuple(per[k][0][per[k][1]].tolist()) if k in per else ()) for k, v in ev.items()}


def inner_knee_heel_strike(cycle: GaitCycle, min_turn: float = math.radians(10.0)) -> tuple[float | None, int]:
    """Mean knee flexion (degrees) at the heel strikes of the foot on the inside of a turn, and how
    many: strikes starting a complete cycle over which the travel direction turns by more than
    ``min_turn`` (radians; left turns make the left foot the inner one). (None, 0) on a straight walk."""
    ang = cycle.angles
    heading = np.unwrap(np.arctan2(ang.direction[:, 0], ang.direction[:, 1]))  # increasing: turning left
    vals = []
    for s, sign in (("l", 1.0), ("r", -1.0)):
        hs = np.asarray(cycle.events.heel_strikes.get(s, ()), dtype=np.int64)
        if hs.size < 2:
            continue
        turn = heading[hs[1:]] - heading[hs[:-1]]
        inner = hs[:-1][sign * turn > min_turn]
        vals += np.degrees(ang.values[f"{s}_knee"][inner]).tolist()
    return (float(np.mean(vals)) if vals else None), len(vals)


def pop_ratio(posed, joints=None) -> tuple[float | None, str]:
    """Pops: per joint, its largest angular acceleration over its own 99th percentile; the largest
    such ratio over ``joints`` (indices; by default the joints of the body's roles, or every joint
    that moves), and where.

    Angular velocity from the relative rotation of successive frames of the joint-local rotations
    (``log(q_t⁻¹ q_{t+1}) / Δt`` as a rotation vector), acceleration its difference over the
    mid-interval times: the file as it plays, unfiltered (so a capture's marker noise counts too)."""
    q = np.asarray(posed.clip.local_rot, dtype=np.float64)
    t = np.asarray(posed.times, dtype=np.float64)
    if t.size < 4:
        return None, "too few frames"
    idx = np.arange(q.shape[1]) if joints is None else np.asarray(sorted(set(int(j) for j in joints)), dtype=np.int64)
    # quat.to_rotvec(quat.mul(quat.conj(q[:-1]), q[1:])), the same operations in the same order
    # (humanoid.kernels.rates or its numpy twin), the angle by numpy's arctan2 between them
    K = compiled.pick("humanoid.kernels.rates", t.size)
    rw, sv, u = K.relative_log(q, idx)
    acc = K.accelerations(t, np.arctan2(sv, rw), u, sv)  # (T-2, J)
    p99 = np.percentile(acc, 99, axis=0)
    moving = p99 > 1e-6
    if not moving.any():
        return None, "nothing moves"
    ratio = acc[:, moving].max(axis=0) / p99[moving]
    j = int(np.argmax(ratio))
    f = int(np.argmax(acc[:, moving][:, j]))
    name = posed.skeleton.names[int(idx[moving][j])]
    return float(ratio[j]), (f"{name} at frame {f + 1}: {acc[f, np.flatnonzero(moving)[j]]:.0f} rad/s², its 99th "
                             f"percentile {p99[moving][j]:.0f} rad/s² ({int(moving.sum())} joints)")


def cmp_zmp_p90(posed, schedule=None, *, g: float = G) -> tuple[float | None, str]:
    """90th percentile over frames (with a contact, when a schedule says) of the CMP–ZMP distance,
    cm (:mod:`humanoid.cmp`); on the support height when a schedule is given, else at y = 0 over
    every frame (:func:`natural_gait_figures` passes the schedule its events trusted)."""
    if posed.com is None:
        return None, "no segment masses"
    t = posed.times
    gh = 0.0
    keep = np.ones(t.size, bool)
    if schedule is not None:
        pos = posed.sites(schedule.sites)[..., 1]
        c = schedule.contact
        n = c.sum(axis=-1)
        gh = np.where(n > 0, np.where(c, pos, 0.0).sum(axis=-1) / np.maximum(n, 1), 0.0)
        keep = n > 0
    sep = cmp.separation(t, posed.segment_centres, posed.masses, g=g, ground_height=gh)[keep]
    sep = sep[np.isfinite(sep)]
    if sep.size == 0:
        return None, "no frame to measure"
    return float(np.percentile(sep, 90) * 100), (f"{sep.size} frames, segment paths low-passed at {cmp.CUTOFF:g} Hz; "
                                                  f"median {np.median(sep) * 100:.1f} cm, largest {sep.max() * 100:.1f} cm")


def natural_gait_figures(posed, schedule=None, *, roles=None, g: float = G, norms=NATURAL_GAIT,
                         reference: Mapping[str, np.ndarray] | None = None) -> Report:
    """The figures of :data:`NATURAL_GAIT` for a posed clip; a note instead when it has no gait cycle.

    ``reference`` is the mean curves to take the RMS against (the stored CMU 07_01 ones by default).
    """
    notes = []
    try:
        cyc = gait_cycle(posed, roles, schedule)
    except HumanoidError as exc:
        cyc = None
        notes.append(f"natural-gait figures of the cycle skipped: {exc}")
    values: dict[str, tuple] = {}
    details: dict[str, str] = {}
    if cyc is not None and cyc.count("knee"):
        for k, (v, samples) in cycle_events(cyc).items():
            values[k] = (v, samples)
        n = cyc.count("knee")
        for k in values:
            details[k] = f"mean cycle of {n} ({cyc.events.method} events)"
        v, cnt = inner_knee_heel_strike(cyc)
        values["cycle.inner_knee_heel_strike"] = (v, ())
        details["cycle.inner_knee_heel_strike"] = f"{cnt} heel strikes inside a turn" if cnt else "no turn"
        ref = reference_curves() if reference is None else reference
        for name, r in rms_against(cyc, ref).items():
            values[f"cycle.rms_{name}"] = (math.degrees(r), ())
            details[f"cycle.rms_{name}"] = f"{n} cycles against the reference mean"
        notes.extend(cyc.notes)
    elif cyc is not None:
        notes.append("natural-gait figures of the cycle skipped: no complete gait cycle")
    trusted = schedule if cyc is not None and cyc.events.method == "contacts" else None
    v, det = cmp_zmp_p90(posed, trusted, g=g)
    values["cmp_zmp_separation_p90"], details["cmp_zmp_separation_p90"] = (v, ()), det
    body = None
    if cyc is not None:
        sk = posed.skeleton
        body = sorted({sk.index(n) for n in (roles or cyc.roles).values() if n in sk})
    v, det = pop_ratio(posed, body)
    values["pop_ratio"], details["pop_ratio"] = (v, ()), det
    figures = []
    for norm in norms:
        v, samples = values.get(norm.key, (None, ()))
        v = finite_or_none(v)
        figures.append(Figure(norm.key, v, norm.unit, norm.normal, band=norm.band, hard=norm.hard,
                              passed=in_band(v, norm.band), detail=details.get(norm.key, "not measurable in this clip"),
                              samples=samples, source=norm.source))
    return Report((), tuple(figures), tuple(notes))
