"""The argument checks and conversions the walk's two kernel tiers share.

:mod:`generators.walk.kernels` (numba) and :mod:`generators.walk.kernels_numpy` (its numpy
twin) accept the same arguments and refuse the same ones with the same ``ValueError``: both
wrappers call these, so the two cannot drift apart. numpy only (no numba import).
"""

from __future__ import annotations

import numpy as np

#: The kernels both tiers define, with the same signatures (each module's ``__all__``).
KERNELS = ("clamp_feet", "foot_track", "gaussian_weights", "interp_columns", "leg_chain", "parabolic_opening", "pelvis_curve",
           "pelvis_frames", "preview_servo", "reach_envelope", "swing_measures", "upper_body_pose")

__all__ = ["KERNELS", "f64", "as_i64", "leg_chain_args", "swing_args", "interp_args", "reach_args", "track_args", "roll_shape_args", "DEFAULT_ROLL", "curve_args"]


def f64(a) -> np.ndarray:
    """``a`` as a C-contiguous float64 array (the kernels' argument type), copied only if needed."""
    return np.ascontiguousarray(a, dtype=np.float64)


def as_i64(a) -> np.ndarray:
    """``a`` as a flat C-contiguous int64 array (joint lists)."""
    return np.ascontiguousarray(a, dtype=np.int64).reshape(-1)


def leg_chain_args(T: int, slots, centres, solved, seg, col: int, clamp):
    """:func:`~generators.walk.kernels.leg_chain`'s joint tables and clamp, checked.

    Returns
    -------
    slots, which, solved : ndarray of int64, ``(n,)``, ``(m,)``, ``(4,)``
        Parent slots, the slots whose segment centres are wanted (all ``n`` by default), and
        the slots of hip, knee, ankle and toes.
    weight, lo_x, scale : ndarray ``(T,)``, ndarray ``(T,)``, float
        The ankle clamp (a zero weight, i.e. none, without ``clamp``); its bound per frame.
    """
    slots = np.ascontiguousarray(slots, dtype=np.int64)
    n = slots.size
    which = np.arange(n, dtype=np.int64) if centres is None else np.ascontiguousarray(centres, dtype=np.int64)
    m = which.size
    if (np.any(slots >= np.arange(n)) or seg.shape[0] != T or not (0 <= col and col + m <= seg.shape[1]) or not seg.flags.c_contiguous
            or (m and (which.min() < 0 or which.max() >= n))):
        raise ValueError("leg_chain: parents must come first, centres among the n slots, and seg a C-contiguous (T, K >= col + m, 3) array")
    weight, lo_x, scale = (np.zeros(T), np.zeros(T), 1.0) if clamp is None else (f64(clamp[0]), bound_args(T, clamp[1]), float(clamp[2]))
    return slots, which, np.ascontiguousarray(solved, dtype=np.int64), weight, lo_x, scale


def bound_args(n: int, lo_x) -> np.ndarray:
    """The ankle clamp's bound ``lo_x``, one per frame or one for all: ``(n,)`` float64."""
    lo = np.asarray(lo_x, dtype=np.float64)
    if lo.ndim > 1 or (lo.ndim == 1 and lo.size != n):
        raise ValueError(f"the ankle clamp's bound must be a number or one per frame ({n}), got shape {lo.shape}")
    return np.ascontiguousarray(np.broadcast_to(lo, (n,)))


def swing_args(n: int, ground, swing, n_swings: int, need):
    """:func:`~generators.walk.kernels.swing_measures`'s ground, swing indices and wanted
    measures, checked: ``(flat, low0 (n,), heel0 (n,), swing (n,) int64, need (4,) bool)``
    (zero clearances on flat ground, where they are not used)."""
    flat = np.ndim(ground) == 0
    low0, heel0 = (np.zeros(n), np.zeros(n)) if flat else (f64(ground[0]), f64(ground[1]))
    swing = np.ascontiguousarray(swing, dtype=np.int64)
    if swing.size and (swing.min() < 0 or swing.max() >= n_swings):
        raise ValueError("swing_measures: swing indices must lie in 0..n_swings-1")
    return flat, low0, heel0, swing, np.array(need, dtype=np.bool_).reshape(4)


def interp_args(xp, fp):
    """:func:`~generators.walk.kernels.interp_columns`'s ``xp (H, n)`` and ``fp (H,)``, checked."""
    xp, fp = f64(xp), f64(fp)
    if xp.ndim != 2 or fp.shape != xp.shape[:1]:
        raise ValueError("interp_columns: xp (H, n) and fp (H,)")
    return xp, fp


def reach_args(root_xz, hip_offsets, ankles, d_max):
    """:func:`~generators.walk.kernels.reach_envelope`'s arrays, checked: ``root_xz (T, 2)``,
    ``hip_offsets`` and ``ankles`` ``(S, T, 3)``, ``d_max (S,)`` per leg or ``(S, T)`` per leg and
    frame (returned as ``(S, T)``)."""
    root_xz, hip, ank, dm = f64(root_xz), f64(hip_offsets), f64(ankles), f64(d_max)
    if hip.shape != ank.shape or hip.ndim != 3 or hip.shape[1:] != (root_xz.shape[0], 3) or dm.shape not in (hip.shape[:1], hip.shape[:2]):
        raise ValueError("reach_envelope: root_xz (T, 2), hip_offsets and ankles (S, T, 3), d_max (S,) or (S, T)")
    return root_xz, hip, ank, np.ascontiguousarray(np.broadcast_to(dm.reshape(hip.shape[0], -1), hip.shape[:2]))


def track_args(on, powers) -> np.ndarray:
    """:func:`~generators.walk.kernels.foot_track`'s bump exponents ``(2, 2)`` as int64, checked
    (and that there is a stance)."""
    if np.size(on) < 1:
        raise ValueError("foot_track: at least one stance")
    p = np.asarray(powers)
    if p.shape != (2, 2) or not np.all(p == np.round(p)) or np.any(p < 0):
        raise ValueError(f"foot_track: powers must be two pairs of non-negative integers (a, b) of τ^a (1 − τ)^b, got {powers!r}")
    return np.ascontiguousarray(p, dtype=np.int64)


#: the scripted heel rise's ``(c, e)``: ``1.5τ² − 0.5τ³``
DEFAULT_ROLL = (1.5, -0.5)


def roll_shape_args(on, shape) -> np.ndarray:
    """:func:`~generators.walk.kernels.foot_track`'s heel-rise shapes ``(S, 2)`` as float64
    (:data:`DEFAULT_ROLL` for every stance when None), checked finite."""
    n = int(np.size(on))
    if shape is None:
        return np.tile(np.array(DEFAULT_ROLL), (n, 1))
    c = np.ascontiguousarray(shape, dtype=np.float64)
    if c.shape != (n, 2) or not np.all(np.isfinite(c)):
        raise ValueError(f"foot_track: roll_shape must be ({n}, 2) finite values, got {shape!r}")
    return c


def curve_args(half: int, size: int = 1) -> tuple[int, int]:
    """The opening's half window (``>= 0``) and the running maximum's width (``>= 1``), checked."""
    half, size = int(half), int(size)
    if half < 0 or size < 1:
        raise ValueError(f"pelvis curve: half >= 0 and size >= 1 samples, got half={half}, size={size}")
    return half, size
