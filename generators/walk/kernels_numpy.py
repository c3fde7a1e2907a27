"""The numpy twin of :mod:`generators.walk.kernels`: the same functions, the same signatures.

What short clips run on (under :data:`humanoid.compiled.COMPILED_FRAMES` frames, or
``HUMANOID_KERNELS=numpy``): no numba import and nothing to compile; :func:`humanoid.compiled.pick`
chooses per call, and the walk passes its clip's frame count to every call so that one walk
runs on one tier. Each function is whole-array numpy over the frames (and over the candidate
lifts of :func:`swing_measures`), written with the kernels' arithmetic in their order, so most
results are the kernels' to the last bit; where they are not (the transcendental functions,
which numpy may evaluate with its own SIMD code; the envelope sweep of the parabolic opening,
done here by its windowed definition; the preview servo, a recursion summed here by doubling),
they differ by float64 rounding. The tests hold the two tiers equal (``tests/test_walk_kernel_twins.py``).

The arguments are checked as the kernels check them (:mod:`generators.walk.kernel_args`).
Quaternions (w, x, y, z), active rotations.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from humanoid.ik import reach_height
from humanoid.kernels_numpy.fk import fk_subtree, points
from humanoid.kernels_numpy.quat import qmul, rotate

from .kernel_args import KERNELS, as_i64, bound_args, curve_args, f64, interp_args, leg_chain_args, reach_args, roll_shape_args, swing_args, track_args

__all__ = list(KERNELS)

_LOG2 = math.log(2.0)  # (libm's, as the kernels' np.log(2.0))


def _conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _quat(w, x, y, z) -> np.ndarray:
    """A ``(..., 4)`` array from components (arrays or scalars, broadcast)."""
    w, x, y, z = np.broadcast_arrays(*(np.asarray(c, dtype=np.float64) for c in (w, x, y, z)))
    return np.stack((w, x, y, z), axis=-1)


def _ipow(x, n: int):
    """``x**n`` for an integer ``n >= 0`` as numba computes it: the product by squaring from 1
    (``x**3`` is ``x·(x·x)``), so the twins agree to the last bit (numpy's power calls pow())."""
    r, a = None, x
    while n:
        if n & 1:
            r = a if r is None else r * a
        n >>= 1
        if n:
            a = a * a
    return np.ones_like(x) if r is None else r


def _clip01(x):
    return np.minimum(np.maximum(x, 0.0), 1.0)


def _unit(x, y, z):
    """``(x, y, z)`` over its length, at least ``1e-12`` (the kernels' normalisation)."""
    n = np.maximum(np.sqrt(x * x + y * y + z * z), 1e-12)
    return x / n, y / n, z / n


# ---------------------------------------------------------------------- leg IK


def _frame_y_x(p: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The rotations ``(..., 4)`` whose +Y column is ``p (..., 3)`` and +X column ``s`` made
    orthogonal to it (Shepperd's method, ``w ≥ 0``), as the kernel's ``_frame_y_x``."""
    px, py, pz = _unit(p[..., 0], p[..., 1], p[..., 2])
    sx, sy, sz = s[..., 0], s[..., 1], s[..., 2]
    d = sx * px + sy * py + sz * pz
    sx, sy, sz = _unit(sx - d * px, sy - d * py, sz - d * pz)
    tx, ty, tz = sy * pz - sz * py, sz * px - sx * pz, sx * py - sy * px  # s × p
    m00, m01, m02 = sx, px, tx
    m10, m11, m12 = sy, py, ty
    m20, m21, m22 = sz, pz, tz
    tr = m00 + m11 + m22
    # the largest of the trace and the diagonal picks the formula (the first on ties: strict >)
    k = np.zeros(tr.shape, dtype=np.int64)
    best = tr
    for i, m in enumerate((m00, m11, m22), 1):
        bigger = m > best
        k = np.where(bigger, i, k)
        best = np.where(bigger, m, best)
    cands = (
        (1 + tr, m21 - m12, m02 - m20, m10 - m01),
        (m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20),
        (m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21),
        (m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22),
    )
    w, x, y, z = (np.choose(k, [c[i] for c in cands]) for i in range(4))
    n = np.sqrt(w * w + x * x + y * y + z * z)
    n = np.where(w < 0, -n, n)
    return _quat(w / n, x / n, y / n, z / n)


def _leg_frames(h, ank, foot, a: float, b: float, lo: float, hi: float):
    """World rotations ``(..., 4)`` of thigh and shank for hips ``h (..., 3)`` and ankles
    ``ank`` with the feet at ``foot (..., 4)`` (the kernel's ``_leg_frames``: the foot's
    levelled forward is the knee's pole)."""
    g = rotate(foot, np.array([0.0, 0.0, 1.0]))
    gx, gy, gz = g[..., 0], 0.0, g[..., 2]
    dx, dy, dz = ank[..., 0] - h[..., 0], ank[..., 1] - h[..., 1], ank[..., 2] - h[..., 2]
    d_full = np.sqrt(dx * dx + dy * dy + dz * dz)
    n = np.maximum(d_full, 1e-12)
    ux, uy, uz = dx / n, dy / n, dz / n
    d = np.minimum(np.maximum(d_full, lo), hi)
    pu = gx * ux + gy * uy + gz * uz
    px, py, pz = _unit(gx - pu * ux, gy - pu * uy, gz - pu * uz)
    ca = np.minimum(np.maximum((a * a + d * d - b * b) / (2 * a * d), -1.0), 1.0)
    sa = np.sqrt(1.0 - ca * ca)
    knee = np.stack((h[..., 0] + a * (ca * ux + sa * px), h[..., 1] + a * (ca * uy + sa * py), h[..., 2] + a * (ca * uz + sa * pz)), -1)
    hinge = np.stack(_unit(py * uz - pz * uy, pz * ux - px * uz, px * uy - py * ux), -1)  # the hinge f × u
    return _frame_y_x(h - knee, hinge), _frame_y_x(knee - ank, hinge)


def _pitch_clamp(shank, foot, w, lo_x, scale: float):
    """Where, and to what, the ankle clamp pitches the feet ``foot (..., 4)`` under shanks at
    ``shank (..., 4)`` with weights ``w (...)`` (the kernel's ``_pitch_clamp``): the mask
    ``(...)`` and the feet ``(..., 4)``, those not pitched as given."""
    q = qmul(_conj(shank), foot)  # the ankle's local rotation
    q = np.where((q[..., 0] < 0.0)[..., None], -q, q)
    qw, qx, qy, qz = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    vn = np.sqrt(qx * qx + qy * qy + qz * qz)
    with np.errstate(invalid="ignore", divide="ignore"):  # (vn ~ 0: those feet are left alone below)
        ang = 2.0 * np.arctan2(vn, qw)
        rx, ry, rz = ang * qx / vn, ang * qy / vn, ang * qz / vn
        # the C¹ lower bound on the x (dorsiflexion) component, blended in by weight
        changed = ~(vn < 1e-15) & ~(rx >= lo_x + scale)
        soft = np.where(rx <= lo_x - scale, lo_x, lo_x + (rx - lo_x + scale) ** 2 / (4.0 * scale))
        rx = rx + w * (soft - rx)
        th = np.sqrt(rx * rx + ry * ry + rz * rz)
        h = 0.5 * th
        k = np.where(th > 1e-12, np.sin(h) / th, 0.5)
    pitched = qmul(shank, _quat(np.cos(h), k * rx, k * ry, k * rz))
    return changed, np.where(changed[..., None], pitched, foot)


def _clamp_foot(h, ank, foot, w, lo_x, scale: float, a: float, b: float, lo: float, hi: float):
    """:func:`clamp_feet` on ``(...)`` arrays (broadcast): the feet ``(..., 4)``."""
    _, shank = _leg_frames(h, ank, foot, a, b, lo, hi)
    changed, pitched = _pitch_clamp(shank, foot, w, lo_x, scale)
    return np.where((changed & ~(w <= 0.0))[..., None], pitched, foot)


def _reach(a: float, b: float, max_reach: float):
    """The leg's shortest and longest hip-ankle distance the IK solves for (the kernels')."""
    return abs(a - b) + 1e-6, (a + b) * max_reach


def leg_chain(pelvis_rot, pelvis_pos, hip_offset, thigh: float, shank: float, ankle_pos, foot_rot, toe_rot,
              slots, offsets, rest_rot, com, solved, seg, col: int, *, max_reach: float = 0.9995, clamp=None,
              centres=None) -> np.ndarray:
    """One leg of a walk pass: IK of hip, knee and ankle, the toes, then the leg's forward
    kinematics and segment centres (see :func:`generators.walk.kernels.leg_chain`).

    Parameters
    ----------
    pelvis_rot : ndarray, shape (T, 4)
        The pelvis (the hip's parent) world rotation; ``pelvis_pos (T, 3)`` its position.
    hip_offset : ndarray, shape (3,)
    thigh, shank : float
        Bone lengths.
    ankle_pos : ndarray, shape (T, 3)
    foot_rot, toe_rot : ndarray, shape (T, 4)
        The foot's world rotation and the toes' local one.
    slots : ndarray of int, shape (n,)
        The leg's joints' parent slots, parents first (-1: the pelvis).
    offsets, com : ndarray, shape (n, 3)
        Rest offsets and segment centres; ``rest_rot (n, 4)`` for the joints not solved.
    solved : ndarray of int, shape (4,)
        The slots of hip, knee, ankle and toes.
    seg : ndarray, shape (T, K, 3)
        Receives the segment centres at ``seg[:, col:col + m]``.
    clamp : (ndarray (T,), float, float), optional
        The ankle clamp ``(weight, lo_x, scale)`` (see :func:`clamp_feet`).
    centres : ndarray of int, shape (m,), optional
        The slots whose centres are written (all ``n`` by default).

    Returns
    -------
    ndarray, shape (T, n, 4)
        The leg's local rotations.
    """
    T = np.shape(pelvis_rot)[0]
    slots, which, solved, weight, lo_x, scale = leg_chain_args(T, slots, centres, solved, seg, col, clamp)
    a, b = float(thigh), float(shank)
    lo, hi = _reach(a, b, float(max_reach))
    pr, pp, ankle, foot = f64(pelvis_rot), f64(pelvis_pos), f64(ankle_pos), f64(foot_rot)
    hip = pp + rotate(pr, f64(hip_offset))
    th, sh = _leg_frames(hip, ankle, foot, a, b, lo, hi)
    on = np.flatnonzero(weight > 0.0)
    if on.size:  # the feet the clamp pitches, and their legs solved again (the others keep theirs)
        changed, pitched = _pitch_clamp(sh[on], foot[on], weight[on], lo_x[on], scale)
        redo = on[changed]
        if redo.size:
            foot = foot.copy()
            foot[redo] = pitched[changed]
            th[redo], sh[redo] = _leg_frames(hip[redo], ankle[redo], foot[redo], a, b, lo, hi)
    rots = np.empty((T, slots.size, 4))
    rots[:] = f64(rest_rot)
    rots[:, solved[0]] = qmul(_conj(pr), th)
    rots[:, solved[1]] = qmul(_conj(th), sh)
    rots[:, solved[2]] = qmul(_conj(sh), foot)
    rots[:, solved[3]] = f64(toe_rot)
    wr, wp = fk_subtree(rots, np.arange(slots.size), slots, f64(offsets), pr, pp)
    seg[:, col:col + which.size] = points(wr, wp, which, f64(com)[which])
    return rots


def clamp_feet(hip, thigh: float, shank: float, ankle, foot_rot, weight, lo_x, scale: float, *,
               max_reach: float = 0.9995) -> np.ndarray:
    """Foot rotations whose ankle bends no further than ``lo_x`` about its hinge (a C¹ bound
    blended in by ``weight``; see :func:`generators.walk.kernels.clamp_feet`).

    Parameters
    ----------
    hip, ankle : ndarray, shape (T, 3)
    thigh, shank : float
    foot_rot : ndarray, shape (T, 4)
    weight : ndarray, shape (T,)
        0: the foot as given.
    lo_x : float or ndarray, shape (T,)
        The bound on the ankle's rotation vector's x component, for all frames or per frame.
    scale : float
        The width of the bound's soft part.

    Returns
    -------
    ndarray, shape (T, 4)
        The feet, those left alone bit for bit.
    """
    a, b = float(thigh), float(shank)
    return _clamp_foot(f64(hip), f64(ankle), f64(foot_rot), f64(weight), bound_args(np.shape(hip)[0], lo_x), float(scale), a, b,
                       *_reach(a, b, float(max_reach)))


def _per_swing(out, swing, values, ufunc) -> None:
    """``out[h, swing[f]] = ufunc(out[h, swing[f]], values[h, f])`` for all ``f`` (exact: min or max)."""
    if swing.size:
        ufunc.at(out, (np.arange(out.shape[0])[:, None], swing[None, :]), values)


def swing_measures(hip, thigh: float, shank: float, ankle, shift, foot_rot, toe_rot, weight, lo_x, scale: float,
                   mtp_from_ankle, heel_points, fore_points, ground, swing, n_swings: int, windows, *, max_reach: float = 0.9995,
                   need=(True, True, True, True)) -> np.ndarray:
    """Per candidate lift and swing: the peak knee flexion and the lowest forefoot and heel
    points (see :func:`generators.walk.kernels.swing_measures`).

    Parameters
    ----------
    hip, ankle : ndarray, shape (n, 3)
        Over ``n`` swing frames.
    shift : ndarray, shape (H, n)
        Candidate ankle lifts.
    foot_rot, toe_rot : ndarray, shape (n, 4)
    weight : ndarray, shape (n,)
        The ankle clamp's weight (flat ground), with ``lo_x`` (one bound, or ``(n,)``), ``scale``.
    mtp_from_ankle : ndarray, shape (3,)
    heel_points, fore_points : ndarray, shape (k, 3)
        Sole points from the ankle and from the ball joint.
    ground : float or (ndarray (n,), ndarray (n,))
        A height (flat), or the unlifted clearances ``(low0, heel0)`` (uneven ground).
    swing : ndarray of int, shape (n,)
        Each frame's swing, in ``0..n_swings-1``.
    windows : ndarray of bool, shape (n, 3)
        The frames of the early and mid forefoot and of the heel measure.
    need : (4,) bool
        The measures computed (the others NaN).

    Returns
    -------
    ndarray, shape (H, n_swings, 4)
        Knee peak (0 for a swing without frames), lowest forefoot early and mid, lowest heel
        (``inf`` without frames in the window).
    """
    hip, ankle, shift = f64(hip), f64(ankle), f64(shift)
    flat, low0, heel0, swing, need = swing_args(hip.shape[0], ground, swing, n_swings, need)
    windows = np.ascontiguousarray(windows, dtype=np.bool_)
    a, b = float(thigh), float(shank)
    H = shift.shape[0]
    out = np.empty((H, int(n_swings), 4))
    out[..., 0] = 0.0 if need[0] else np.nan
    out[..., 1:] = np.where(need[1:], np.inf, np.nan)
    if need[0]:  # every frame: the knee from the hip-ankle distance
        dx, dz = ankle[:, 0] - hip[:, 0], ankle[:, 2] - hip[:, 2]
        dy = ankle[:, 1] + shift - hip[:, 1]
        cosk = np.minimum(np.maximum((a * a + b * b - (dx * dx + dy * dy + dz * dz)) / (2.0 * a * b), -1.0), 1.0)
        _per_swing(out[..., 0], swing, np.pi - np.arccos(cosk), np.maximum)
    sel = np.flatnonzero((need[1] & windows[:, 0]) | (need[2] & windows[:, 1]) | (need[3] & windows[:, 2]))
    if not sel.size:
        return out
    lift = shift[:, sel]
    if flat:  # the raised foot, pitched by the clamp, and its lowest points on the ground
        raised = np.broadcast_to(ankle[sel], lift.shape + (3,)).copy()
        raised[..., 1] += lift
        ay = raised[..., 1]
        q = _clamp_foot(hip[sel], raised, f64(foot_rot)[sel], f64(weight)[sel], bound_args(hip.shape[0], lo_x)[sel], float(scale), a, b,
                        *_reach(a, b, float(max_reach)))
        gy = float(ground)
        heel = np.min(ay[..., None] + rotate(q[..., None, :], f64(heel_points))[..., 1], axis=-1, initial=np.inf) - gy
        my = rotate(q, f64(mtp_from_ankle))[..., 1]
        toes = qmul(q, f64(toe_rot)[sel])
        low = np.min((ay + my)[..., None] + rotate(toes[..., None, :], f64(fore_points))[..., 1], axis=-1, initial=np.inf) - gy
    else:  # the soles rise with the lift
        low, heel = low0[sel] + lift, heel0[sel] + lift
    for m, v in ((1, low), (2, low), (3, heel)):
        if need[m]:
            w = windows[sel, m - 1]
            _per_swing(out[..., m], swing[sel][w], v[:, w], np.minimum)
    return out


def interp_columns(x: float, xp, fp) -> np.ndarray:
    """``np.interp(x, xp[:, k], fp)`` for every column ``k``.

    Parameters
    ----------
    x : float
    xp : ndarray, shape (H, n)
    fp : ndarray, shape (H,)

    Returns
    -------
    ndarray, shape (n,)
    """
    xp, fp = interp_args(xp, fp)
    # one call per column (a swing each): np.interp itself, whatever the order of the column
    return np.array([np.interp(float(x), xp[:, k], fp) for k in range(xp.shape[1])], dtype=np.float64)


# ---------------------------------------------------------------------- foot tracks


def _smooth5(x):
    return 10.0 * _ipow(x, 3) - 15.0 * _ipow(x, 4) + 6.0 * _ipow(x, 5)


def _pivot(anchor, heading, piv, ankle_off, pitch, rate):
    """Ankle positions and velocities ``(m, 3)`` of feet pitched toe-up by ``pitch (m,)`` (rate
    ``rate``) about the pivot ``piv`` (foot frame), on anchors ``(m, 3)`` with ``heading (m,)``."""
    hq = _quat(np.cos(heading / 2), 0.0, np.sin(heading / 2), 0.0)
    r = rotate(_quat(np.cos(-pitch / 2), np.sin(-pitch / 2), 0.0, 0.0), ankle_off - piv)
    q = rotate(hq, piv + r)
    w = -rate
    v = rotate(hq, np.stack((np.zeros_like(w), -w * r[..., 2], w * r[..., 1]), -1))
    return anchor + q, v


def _heel_strike_at(on, flat, roll_in, pitch0: float, k, t):
    d = np.maximum(flat[k] - on[k], 1e-9)
    tau = _clip01((t - on[k]) / d)
    theta = pitch0 * roll_in[k]
    return theta * (1 - tau) ** 2, -2 * theta * (1 - tau) / d


def _heel_off_at(ho, off, roll_out, soft, shape, pitch0: float, k, t):
    d = np.maximum(off[k] - ho[k], 1e-9)
    tau = _clip01((t - ho[k]) / d)
    theta = pitch0 * roll_out[k]
    c, e = shape[k, 0], shape[k, 1]
    q = 1.0 - c - e
    # (the kernel's two rolls: at rest at toe off before a step up, still rolling otherwise)
    s = soft[k]
    pitch = np.where(s, -theta * tau * tau * (3 - 2 * tau), -theta * (c * tau**2 + e * _ipow(tau, 3) + q * _ipow(tau, 4)))
    rate = np.where(s, -6 * theta * tau * (1 - tau) / d, -theta * (2.0 * c * tau + 3.0 * e * tau**2 + 4.0 * q * _ipow(tau, 3)) / d)
    return pitch, rate


def _overshoot_knot(p0, m0, mid, lo):
    """Where each swing's first half comes to rest at ``lo`` instead of overshooting below it (the
    compiled kernel's ``_overshoot_knot``): ``3 (lo − p0) / m0``, or 0."""
    p0, m0, mid = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64) for x in (p0, m0, mid)))
    A, B = 0.5 * m0, 0.5 * mid
    qa, qb, qc = 6 * p0 + 3 * A + 3 * B, -6 * p0 - 4 * A - 2 * B, A
    low = np.minimum(p0, 0.0)
    disc = qb * qb - 4 * qa * qc
    real = (disc >= 0.0) & (qa != 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = np.sqrt(np.where(real, disc, 0.0))
        for r in ((-qb - sq) / (2 * qa), (-qb + sq) / (2 * qa)):
            inside = real & (r > 0.0) & (r < 1.0)
            f = (2 * r**3 - 3 * r**2 + 1) * p0 + (r**3 - 2 * r**2 + r) * A + (r**3 - r**2) * B
            low = np.where(inside, np.minimum(low, f), low)
        tb = 3.0 * (lo - p0) / m0
    dips = (m0 < 0.0) & (lo < p0) & (low < lo) & (tb < 0.45)
    return np.where(dips, tb, 0.0)


def _pitch_profile(tau, p0, m0, p1, m1, lo=-np.inf):
    mid = p1 - p0
    first = tau <= 0.5
    a, b = np.where(first, p0, 0.0), np.where(first, 0.0, p1)
    ma, mb = np.where(first, m0, mid), np.where(first, mid, m1)
    u = np.where(first, tau / 0.5, (tau - 0.5) / 0.5)
    u2, u3 = u**2, _ipow(u, 3)
    out = (2 * u3 - 3 * u2 + 1) * a + (u3 - 2 * u2 + u) * 0.5 * ma + (-2 * u3 + 3 * u2) * b + (u3 - u2) * 0.5 * mb
    tb = _overshoot_knot(p0, m0, mid, lo) * first
    rest = tb > 0.0  # (the heel-up roll slowed to rest at lo, then on towards level)
    if rest.any():
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.where(tau <= tb, tau / tb, (tau - tb) / (0.5 - tb))
        one = (2 * u**3 - 3 * u**2 + 1) * p0 + (u**3 - 2 * u**2 + u) * tb * m0 + (-2 * u**3 + 3 * u**2) * lo
        two = (2 * u**3 - 3 * u**2 + 1) * lo + (u**3 - u**2) * (0.5 - tb) * mid
        out = np.where(rest, np.where(tau <= tb, one, two), out)
    return out


def _toe_floor(x):
    """The toes' world pitch kept from pointing down (the compiled kernel's ``_toe_floor``)."""
    eps = 0.03
    x = np.asarray(x, dtype=np.float64)
    ramp = x * x * x / (eps * eps) - x * x * x * x / (2.0 * eps * eps * eps)
    return np.where(x <= 0.0, 0.0, np.where(x < eps, ramp, x - 0.5 * eps))


def foot_track(t, anchor, heading, on, off, flat, heel_off_t, soft, roll_in, roll_out, lift, bumps, powers, ankle_off,
               heel_off, mtp_off, heel_strike_pitch: float, toe_off_pitch: float, step_up: float, roll_shape=None,
               lowest_pitch: float = -np.inf):
    """A foot track at times ``t`` (see :func:`generators.walk.kernels.foot_track`).

    Parameters
    ----------
    t : ndarray, shape (T,)
    anchor : ndarray, shape (S, 3)
        The stances' anchors; ``heading``, ``on``, ``off``, ``flat``, ``heel_off_t``, ``soft``
        (bool), ``roll_in``, ``roll_out`` ``(S,)`` each.
    lift : ndarray, shape (S-1, 2)
        The swings' early and mid lifts.
    bumps : ndarray, shape (2,)
        The lift bumps' normalisers; ``powers (2, 2)`` their exponents ``(a, b)`` of ``τ^a (1 − τ)^b``.
    ankle_off, heel_off, mtp_off : ndarray, shape (3,)
        The foot model's offsets from its anchor.
    heel_strike_pitch, toe_off_pitch, step_up : float
    roll_shape : ndarray, shape (S, 2), optional
        Each heel rise's ``(c, e)`` of ``θ (c τ² + e τ³ + (1 − c − e) τ⁴)`` (default ``(1.5, −0.5)``).
    lowest_pitch : float, optional
        The most heel-up a swinging foot pitches (a first half that would overshoot it comes to rest there).

    Returns
    -------
    pos : ndarray, shape (T, 3)
        The ankle.
    pitch, heading, toe, phase : ndarray, shape (T,)
        Toe-up pitch, heading, the toe segment's own pitch, swing phase (NaN in stance).
    swing : ndarray of bool, shape (T,)
    """
    powers = track_args(on, powers)
    t, anchor, heading, on, off, flat, ho = (f64(v) for v in (t, anchor, heading, on, off, flat, heel_off_t))
    soft, roll_in, roll_out = np.ascontiguousarray(soft, dtype=np.bool_), f64(roll_in), f64(roll_out)
    shape = roll_shape_args(on, roll_shape)
    lift, bumps = f64(np.reshape(lift, (-1, 2))), f64(bumps)
    ankle_off, heel_off, mtp_off = f64(ankle_off), f64(heel_off), f64(mtp_off)
    hs_pitch, to_pitch, step_up = float(heel_strike_pitch), float(toe_off_pitch), float(step_up)
    T, S = t.size, on.size
    pos, pitch, head, toe, phase = np.empty((T, 3)), np.empty(T), np.empty(T), np.empty(T), np.full(T, np.nan)
    k = np.minimum(np.maximum(np.searchsorted(on, t, side="right") - 1, 0), S - 1)
    swing = (t > off[k]) & (k < S - 1)

    # stance k: heel strike, flat, heel off
    st = ~swing
    ks, ts = k[st], t[st]
    hs, late = ts < flat[ks], ts > ho[ks]
    p = np.zeros(ts.size)
    p[hs] = _heel_strike_at(on, flat, roll_in, hs_pitch, ks[hs], ts[hs])[0]
    off_roll = ~hs & late
    p[off_roll] = _heel_off_at(ho, off, roll_out, soft, shape, to_pitch, ks[off_roll], ts[off_roll])[0]
    pos[st] = _pivot(anchor[ks], heading[ks], np.where(late[:, None], mtp_off, heel_off), ankle_off, p, np.zeros_like(p))[0]
    pitch[st], head[st] = p, heading[ks]
    toe[st] = np.where(late, 0.0, p)  # the toes turn with the foot at heel strike, stay flat at heel off

    # the swings between stances a and b = a + 1
    ka, tf = k[swing], t[swing]
    kb = ka + 1
    t_off, t_on = off[ka], on[kb]
    T_sw = t_on - t_off
    tau = (tf - t_off) / T_sw
    phase[swing] = tau
    p0, r0 = _heel_off_at(ho, off, roll_out, soft, shape, to_pitch, ka, t_off)
    p1, r1 = _heel_strike_at(on, flat, roll_in, hs_pitch, kb, t_on)
    P0, V0 = _pivot(anchor[ka], heading[ka], mtp_off, ankle_off, p0, r0)
    P1, V1 = _pivot(anchor[kb], heading[kb], heel_off, ankle_off, p1, r1)
    u3, u4, u5 = _ipow(tau, 3), _ipow(tau, 4), _ipow(tau, 5)
    h0 = (1 - 10 * u3 + 15 * u4 - 6 * u5)[:, None]
    h1 = (tau - 6 * u3 + 8 * u4 - 3 * u5)[:, None]
    h4 = (-4 * u3 + 7 * u4 - 3 * u5)[:, None]
    h5 = 10 * u3 - 15 * u4 + 6 * u5
    Tc = T_sw[:, None]
    xyz = h0 * P0 + h1 * Tc * V0 + h4 * Tc * V1 + h5[:, None] * P1
    x, y, z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    rise = P1[:, 1] - P0[:, 1]
    up = rise > step_up
    sh = _smooth5(_clip01((tau - 0.2) / 0.8))  # a step up: the foot rises first, moves forward after
    x = np.where(up, x + (P1[:, 0] - P0[:, 0]) * (sh - h5), x)
    z = np.where(up, z + (P1[:, 2] - P0[:, 2]) * (sh - h5), z)
    tv = np.where(up, _clip01(tau / 0.7), _clip01((tau - 0.3) / 0.7))  # stairs: climb early, descend late
    y = np.where(np.abs(rise) > step_up, y + rise * (_smooth5(tv) - h5), y)
    om = 1 - tau
    y = y + (lift[ka, 0] * bumps[0] * _ipow(tau, int(powers[0, 0])) * _ipow(om, int(powers[0, 1]))
             + lift[ka, 1] * bumps[1] * _ipow(tau, int(powers[1, 0])) * _ipow(om, int(powers[1, 1])))
    pos[swing] = np.stack((x, y, z), -1)
    sa = soft[ka]
    tp = np.where(sa, _clip01((tau - 0.2) / 0.8), tau)
    scale = np.where(sa, 0.8, 1.0) * T_sw
    pt = _pitch_profile(tp, p0, r0 * scale, p1, r1 * scale, float(lowest_pitch))
    dh = (heading[kb] - heading[ka] + np.pi) % (2 * np.pi) - np.pi
    head[swing] = heading[ka] + dh * (tau * tau * (3 - 2 * tau))
    # the toes straighten in the first 30 % of the swing, never pointing down while heel-up
    c = _clip01(tau / 0.3)
    xx = pt - p0 * (1 - c * c * (3 - 2 * c))
    c = _clip01((tau - 0.3) / 0.3)
    pitch[swing] = pt
    toe[swing] = xx + (1.0 - c * c * (3 - 2 * c)) * (_toe_floor(xx) - xx)
    return pos, pitch, head, toe, phase, swing


# ---------------------------------------------------------------------- pelvis


def pelvis_frames(heading, roll, yaw, obliquity, sacro_offset, hip_offsets):
    """The root's rotation ``R_y(heading) R_z(roll)``, the pelvis's ``R_y(yaw) R_z(obliquity)``
    and the hips' offsets from the root ``root · (sacro_offset + pelvis · hip_offsets[s])``.

    Parameters
    ----------
    heading, roll, yaw, obliquity : ndarray, shape (T,)
    sacro_offset : ndarray, shape (3,)
    hip_offsets : ndarray, shape (S, 3)

    Returns
    -------
    q_root, q_sacro : ndarray, shape (T, 4)
    hips : ndarray, shape (S, T, 3)
    """
    heading, roll, yaw, obl = f64(heading), f64(roll), f64(yaw), f64(obliquity)
    hip_off = f64(np.reshape(hip_offsets, (-1, 3)))
    a = qmul(_quat(np.cos(heading / 2), 0.0, np.sin(heading / 2), 0.0), _quat(np.cos(roll / 2), 0.0, 0.0, np.sin(roll / 2)))
    b = qmul(_quat(np.cos(yaw / 2), 0.0, np.sin(yaw / 2), 0.0), _quat(np.cos(obl / 2), 0.0, 0.0, np.sin(obl / 2)))
    hips = rotate(a[None], f64(sacro_offset) + rotate(b[None], hip_off[:, None, :]))
    return a, b, hips


def reach_envelope(root_xz, hip_offsets, ankles, d_max, margin: float) -> np.ndarray:
    """The highest root height (less ``margin``) at which every hip reaches its ankle within ``d_max``.

    Parameters
    ----------
    root_xz : ndarray, shape (T, 2)
        The root on the ground plane.
    hip_offsets, ankles : ndarray, shape (S, T, 3)
    d_max : ndarray, shape (S,) or (S, T)
    margin : float

    Returns
    -------
    ndarray, shape (T,)
    """
    root_xz, hip, ank, dm = reach_args(root_xz, hip_offsets, ankles, d_max)
    env = np.full(root_xz.shape[0], np.inf)
    for s in range(hip.shape[0]):  # (the legs, in order: a running minimum)
        env = np.minimum(env, reach_height(root_xz, hip[s], ank[s], dm[s]))  # (dm[s] (T,): per frame)
    return env - float(margin)


def gaussian_weights(sigma: float, truncate: float = 4.0) -> np.ndarray:
    """The normalised Gaussian taps ``(2r + 1,)``, ``r = int(truncate σ + 0.5)`` (scipy's);
    plain numpy, the one definition both tiers use."""
    r = int(truncate * float(sigma) + 0.5)
    x = np.arange(-r, r + 1, dtype=np.float64)
    w = np.exp(-0.5 / (float(sigma) * float(sigma)) * x * x)
    return w / w.sum()


def _held(y, before: int, after: int) -> np.ndarray:
    """``y`` with its end samples repeated ``before`` and ``after`` times (ends held)."""
    return np.concatenate((np.full(before, y[0]), y, np.full(after, y[-1])))


def _parabolic(y, c: float, half: int, sign: float) -> np.ndarray:
    """``min_k y[i+k] + c k²`` (``sign`` +1) or ``max_k y[i+k] − c k²`` (−1) over ``|k| <= half``,
    ends held: the windowed erosion or dilation written out, in the kernel's arithmetic."""
    span = float(np.max(y) - np.min(y))
    if c * half * half >= span:
        # beyond |k| > sqrt(span / c) no sample beats the centre one: the window need not be
        # wider (the kernel takes its envelope sweep here, the same values up to rounding)
        half = min(half, int(math.ceil(math.sqrt(span / c))) + 1)
    k = np.arange(-half, half + 1)
    win = sliding_window_view(_held(y, half, half), 2 * half + 1) + sign * (c * k * k)
    return win.min(axis=1) if sign > 0 else win.max(axis=1)


def _opening(y, c: float, c_up: float, half: int) -> np.ndarray:
    return _parabolic(_parabolic(y, c_up, half, 1.0), c, half, -1.0)


def _blur(y, w) -> np.ndarray:
    """Correlation with symmetric weights ``w (2r + 1,)``, ends held (scipy's ``nearest``), in
    the kernel's order: the centre tap, then the pairs outwards."""
    n, r = y.size, w.size // 2
    p = _held(y, r, r)
    acc = w[r] * y
    for k in range(1, r + 1):  # (the taps: a few)
        acc = acc + w[r + k] * (p[r - k:r - k + n] + p[r + k:r + k + n])
    return acc


def pelvis_curve(env, c: float, c_up: float, half: int, sigma: float, size: int, *, gain: float = 1.5,
                 tol: float = 1e-5, rounds: int = 10) -> np.ndarray:
    """A smooth curve under an envelope: its parabolic opening blurred, then pushed down where
    it pokes through (see :func:`generators.walk.kernels.pelvis_curve`).

    Parameters
    ----------
    env : ndarray, shape (n,)
    c, c_up : float
        The opening's parabolas (dilation and erosion), per sample²; ``half`` its half window.
    sigma : float
        The Gaussian blur, samples.
    size : int
        The running maximum's window (scipy's), samples.
    gain, tol : float
    rounds : int
        At most this many pushes, until the excess is under ``tol``.

    Returns
    -------
    ndarray, shape (n,)
    """
    env = f64(env)
    half, size = curve_args(half, size)
    w = gaussian_weights(sigma)
    out = _blur(_opening(env, float(c), float(c_up), half), w)
    lo, hi = size // 2, (size - 1) // 2  # scipy's window for an even size too
    for _ in range(int(rounds)):  # (a few pushes, each over all samples)
        over = np.maximum(out - env, 0.0)
        if np.max(over, initial=0.0) < tol:
            break
        wide = sliding_window_view(_held(over, lo, hi), lo + hi + 1).max(axis=1)
        out = out - gain * _blur(wide, w)
    return np.minimum(out, env)


def parabolic_opening(y, c: float, half: int, c_up: float | None = None) -> np.ndarray:
    """Morphological opening of ``y`` by parabolas, ends held: the erosion ``min_k y[i+k] + c_up k²``,
    then the dilation ``max_k e[i+k] − c k²``, ``|k| <= half`` (see
    :func:`generators.walk.kernels.parabolic_opening`).

    Parameters
    ----------
    y : ndarray, shape (n,)
    c : float
    half : int
    c_up : float, optional
        ``c`` by default.

    Returns
    -------
    ndarray, shape (n,)
    """
    y = f64(y)
    half, _ = curve_args(half)
    if not y.size:
        return np.empty_like(y)
    return _opening(y, float(c), float(c if c_up is None else c_up), half)


# ---------------------------------------------------------------------- upper body


def _power(q: np.ndarray, t: float) -> np.ndarray:
    """``q^t`` of unit quaternions ``(..., 4)`` (the kernels' ``_power``: shortest arc, the
    identity for a rotation of no angle)."""
    q = np.where(q[..., :1] < 0.0, -q, q)
    x, y, z = q[..., 1], q[..., 2], q[..., 3]
    n = np.sqrt(x * x + y * y + z * z)
    tiny = n < 1e-300
    h = t * np.arctan2(n, q[..., 0])
    k = np.sin(h) / np.where(tiny, 1.0, n)
    return np.where(tiny[..., None], np.array([1.0, 0.0, 0.0, 0.0]), _quat(np.cos(h), k * x, k * y, k * z))


def upper_body_pose(rest, q_root, q_sacro, sacro: int, s, thorax, lean, heading, nod, twist, counter: float, leans, shoulders,
                    elbows, fingers, finger_side, arm_swing: float, arm_abduction: float, elbow_flexion: float,
                    elbow_swing: float, finger_curl: float, neck_chain, head: int, follow: float = 0.0) -> np.ndarray:
    """The upper body's local rotations at ``F`` keys (see
    :func:`generators.walk.kernels.upper_body_pose` for the parameters).

    Returns
    -------
    ndarray, shape (F, J, 4)
    """
    rest, q_root, q_sacro, s, thorax, lean, heading, nod = (f64(v) for v in (rest, q_root, q_sacro, s, thorax, lean, heading, nod))
    twist, leans, shoulders, elbows = as_i64(twist), as_i64(leans), as_i64(shoulders), as_i64(elbows)
    fingers, finger_side, neck_chain = as_i64(fingers), as_i64(finger_side), as_i64(neck_chain)
    counter, arm_swing, arm_abduction = float(counter), float(arm_swing), float(arm_abduction)
    elbow_flexion, elbow_swing, finger_curl, follow = float(elbow_flexion), float(elbow_swing), float(finger_curl), float(follow)
    F = s.shape[0]
    out = np.empty((F, rest.shape[0], 4))
    out[:] = rest
    out[:, 0] = q_root
    out[:, int(sacro)] = q_sacro
    h = counter * thorax / max(twist.size, 1) / 2
    out[:, twist] = _quat(np.cos(h), 0.0, np.sin(h), 0.0)[:, None]
    h = lean / max(leans.size, 1) / 2
    bend = _quat(np.cos(h), np.sin(h), 0.0, 0.0)
    for j in leans.tolist():  # (joints, in order: one listed twice leans twice, as in the kernel)
        out[:, j] = qmul(bend, out[:, j])
    for k, sign in enumerate((1.0, -1.0)):  # left, right
        flex = -sign * arm_swing * s
        # (scalars through math, libm's, as numba's np.cos on a scalar)
        bw, bz = math.cos(sign * arm_abduction / 2), math.sin(sign * arm_abduction / 2)
        out[:, shoulders[k]] = qmul(_quat(np.cos(-flex / 2), np.sin(-flex / 2), 0.0, 0.0), _quat(bw, 0.0, 0.0, bz))
        e = -np.maximum(elbow_flexion + elbow_swing * flex / max(arm_swing, 1e-9), 0.0) / 2
        out[:, elbows[k]] = _quat(np.cos(e), np.sin(e), 0.0, 0.0)
        curl = np.array([math.cos(-sign * finger_curl / 2), 0.0, 0.0, math.sin(-sign * finger_curl / 2)])
        out[:, fingers[finger_side == k]] = curl
    neck, neck0 = out[:, 0], rest[0]
    for j in neck_chain.tolist():  # (the few joints from the root to the neck, in order)
        neck, neck0 = qmul(neck, out[:, j]), qmul(neck0, rest[j])
    # the head: the heading, the share ``follow`` of the trunk's own turn in the heading's frame, the nod
    yaw = _quat(np.cos(heading / 2), 0.0, np.sin(heading / 2), 0.0)
    turn = qmul(_conj(yaw), qmul(neck, _conj(neck0)))
    world = qmul(qmul(yaw, _power(turn, follow)), _quat(np.cos(nod / 2), np.sin(nod / 2), 0.0, 0.0))
    out[:, int(head)] = qmul(_conj(neck), world)
    return out


# ---------------------------------------------------------------------- ZMP preview servo


def preview_servo(A, B, C, G_i: float, G_x, p_ref, ff, x0):
    """The ZMP preview servo run over a reference (see :func:`generators.walk.kernels.preview_servo`).

    The recursion is linear: with ``z_k = (e_{k−1}, x_k)`` it is ``z_{k+1} = M z_k + N (p_ref[k], ff[k])``,
    so ``z_k = Σ_{i<=k} M^{k−i} q_i`` (``q_0 = z_0``, ``q_{i+1} = N w_i``), a prefix sum that
    doubling gives in ``log₂ n`` whole-array steps (Hillis and Steele 1986) instead of ``n``
    dependent ones: the same states to float64 rounding (the closed loop is stable, so the
    powers of ``M`` stay small).

    Parameters
    ----------
    A : ndarray, shape (3, 3)
    B, C, G_x : ndarray, shape (3,)
    G_i : float
    p_ref, ff : ndarray, shape (n, D)
    x0 : ndarray, shape (3, D)

    Returns
    -------
    states : ndarray, shape (n, 3, D)
    zmp : ndarray, shape (n, D)
    """
    A, B, C, G_x, p_ref, ff, x0 = (f64(v) for v in (A, B, C, G_x, p_ref, ff, x0))
    G_i = float(G_i)
    n, D = p_ref.shape
    M = np.zeros((4, 4))
    M[0, 0] = 1.0
    M[0, 1:] = C
    M[1:, 0] = -G_i * B
    M[1:, 1:] = A - np.outer(B, G_i * C + G_x)
    N = np.zeros((4, 2))
    N[0, 0] = -1.0
    N[1:, 0] = G_i * B
    N[1:, 1] = -B
    P = np.empty((n, D, 4))
    if n:
        P[0, :, 0] = 0.0
        P[0, :, 1:] = x0.T
        P[1:] = np.stack((p_ref[:-1], ff[:-1]), -1) @ N.T
    step, Md = 1, M
    while step < n:  # (log₂ n steps)
        P[step:] = P[step:] + P[:-step] @ Md.T
        Md = Md @ Md
        step *= 2
    states = np.ascontiguousarray(P[..., 1:].transpose(0, 2, 1))
    x_0, x_1, x_2 = states[:, 0], states[:, 1], states[:, 2]
    return states, C[0] * x_0 + C[1] * x_1 + C[2] * x_2
