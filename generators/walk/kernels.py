"""The walk's compiled loops: legs (IK with the swing ankle's limit, subtree FK, segment
centres), the swing-lift measures, foot tracks (stance roll, quintic swing, stairs), pelvis
frames, the pelvis height (reach envelope, parabolic opening, smoothing), the upper body's
key rotations and the ZMP preview servo's recursion.

Written with the core's compiled primitives (:mod:`humanoid.kernels`); the wrappers check
their arguments with :mod:`generators.walk.kernel_args`, as the numpy twin of this module
(:mod:`generators.walk.kernels_numpy`, what short clips run on: :mod:`humanoid.compiled`)
does. Quaternions (w, x, y, z), active rotations.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from humanoid.kernels import CHUNK, as_f64, chunk, inline, jit, par, touched
from humanoid.kernels.fk import chain_frame
from humanoid.kernels.quat import qmul, rotate

from .kernel_args import KERNELS, as_i64, bound_args, curve_args, interp_args, leg_chain_args, reach_args, roll_shape_args, swing_args, track_args
from .kernels_numpy import gaussian_weights  # (plain numpy already: one definition serves both tiers)

__all__ = list(KERNELS)



# ---------------------------------------------------------------------- leg IK


@jit
def _frame_y_x(px, py, pz, sx, sy, sz):
    """:func:`humanoid.ik.frame_from_axes` with ``primary_axis=1``, ``secondary_axis=0``:
    the rotation whose +Y column is ``p`` and +X column is ``s`` made orthogonal to it
    (Shepperd's method, ``w ≥ 0``)."""
    n = max(np.sqrt(px * px + py * py + pz * pz), 1e-12)
    px, py, pz = px / n, py / n, pz / n
    d = sx * px + sy * py + sz * pz
    sx, sy, sz = sx - d * px, sy - d * py, sz - d * pz
    n = max(np.sqrt(sx * sx + sy * sy + sz * sz), 1e-12)
    sx, sy, sz = sx / n, sy / n, sz / n
    tx, ty, tz = sy * pz - sz * py, sz * px - sx * pz, sx * py - sy * px  # s × p
    # columns: x = s, y = p, z = t
    m00, m01, m02 = sx, px, tx
    m10, m11, m12 = sy, py, ty
    m20, m21, m22 = sz, pz, tz
    tr = m00 + m11 + m22
    k = 0
    best = tr
    if m00 > best:
        k, best = 1, m00
    if m11 > best:
        k, best = 2, m11
    if m22 > best:
        k, best = 3, m22
    if k == 0:
        w, x, y, z = 1 + tr, m21 - m12, m02 - m20, m10 - m01
    elif k == 1:
        w, x, y, z = m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20
    elif k == 2:
        w, x, y, z = m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21
    else:
        w, x, y, z = m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22
    n = np.sqrt(w * w + x * x + y * y + z * z)
    if w < 0:
        n = -n
    return w / n, x / n, y / n, z / n


@jit
def _leg_frames(hx, hy, hz, ax_, ay_, az_, fw, fx, fy, fz, a, b, lo, hi):
    """World rotations of thigh and shank for a hip at ``h`` and an ankle at ``a_`` with the
    foot at ``f`` (``humanoid.ik.two_bone`` with the foot's levelled forward as the knee's
    pole, then frames whose −Y is the bone and +X the knee's hinge)."""
    gx, _, gz = rotate(fw, fx, fy, fz, 0.0, 0.0, 1.0)  # the foot's forward, levelled: the knee's pole
    gy = 0.0
    dx, dy, dz = ax_ - hx, ay_ - hy, az_ - hz
    d_full = np.sqrt(dx * dx + dy * dy + dz * dz)
    n = max(d_full, 1e-12)
    ux, uy, uz = dx / n, dy / n, dz / n
    d = min(max(d_full, lo), hi)
    pu = gx * ux + gy * uy + gz * uz
    px, py, pz = gx - pu * ux, gy - pu * uy, gz - pu * uz
    n = max(np.sqrt(px * px + py * py + pz * pz), 1e-12)
    px, py, pz = px / n, py / n, pz / n
    ca = min(max((a * a + d * d - b * b) / (2 * a * d), -1.0), 1.0)
    sa = np.sqrt(1.0 - ca * ca)
    kx, ky, kz = hx + a * (ca * ux + sa * px), hy + a * (ca * uy + sa * py), hz + a * (ca * uz + sa * pz)
    ix, iy, iz = py * uz - pz * uy, pz * ux - px * uz, px * uy - py * ux  # hinge f × u
    n = max(np.sqrt(ix * ix + iy * iy + iz * iz), 1e-12)
    ix, iy, iz = ix / n, iy / n, iz / n
    # rest frames are the world axes; the bones point along −Y, the hinge is +X
    return _frame_y_x(hx - kx, hy - ky, hz - kz, ix, iy, iz), _frame_y_x(kx - ax_, ky - ay_, kz - az_, ix, iy, iz)


@jit
def _leg_frame(pelvis_rot, pelvis_pos, hip_off, a, b, lo, hi, ankle_pos, foot_rot, weight, lo_x, scale, f):
    """Hip, knee and ankle local rotations at frame ``f`` (see :func:`leg_chain`), the foot
    first pitched as :func:`clamp_feet` pitches it (by ``weight[f]``)."""
    qw, qx, qy, qz = pelvis_rot[f, 0], pelvis_rot[f, 1], pelvis_rot[f, 2], pelvis_rot[f, 3]
    ox, oy, oz = rotate(qw, qx, qy, qz, hip_off[0], hip_off[1], hip_off[2])
    hx, hy, hz = pelvis_pos[f, 0] + ox, pelvis_pos[f, 1] + oy, pelvis_pos[f, 2] + oz
    ax_, ay_, az_ = ankle_pos[f, 0], ankle_pos[f, 1], ankle_pos[f, 2]
    fw, fx, fy, fz = foot_rot[f, 0], foot_rot[f, 1], foot_rot[f, 2], foot_rot[f, 3]
    (tw, tx, ty, tz), (sw, sx, sy, sz) = _leg_frames(hx, hy, hz, ax_, ay_, az_, fw, fx, fy, fz, a, b, lo, hi)
    if weight[f] > 0.0:
        changed, (fw, fx, fy, fz) = _pitch_clamp(sw, sx, sy, sz, fw, fx, fy, fz, weight[f], lo_x[f], scale)
        if changed:  # the leg again for the pitched foot (unchanged feet keep the frames just solved)
            (tw, tx, ty, tz), (sw, sx, sy, sz) = _leg_frames(hx, hy, hz, ax_, ay_, az_, fw, fx, fy, fz, a, b, lo, hi)
    return (
        qmul(qw, -qx, -qy, -qz, tw, tx, ty, tz),
        qmul(tw, -tx, -ty, -tz, sw, sx, sy, sz),
        qmul(sw, -sx, -sy, -sz, fw, fx, fy, fz),
    )


@jit
def _clamp_foot(hx, hy, hz, ax_, ay_, az_, fw, fx, fy, fz, w_f, lo_x, scale, a, b, lo, hi):
    """The foot rotation of :func:`clamp_feet` for one frame."""
    if w_f <= 0.0:
        return fw, fx, fy, fz
    _, (sw, sx, sy, sz) = _leg_frames(hx, hy, hz, ax_, ay_, az_, fw, fx, fy, fz, a, b, lo, hi)
    return _pitch_clamp(sw, sx, sy, sz, fw, fx, fy, fz, w_f, lo_x, scale)[1]


@jit
def _pitch_clamp(sw, sx, sy, sz, fw, fx, fy, fz, w_f, lo_x, scale):
    """Whether, and to what, :func:`clamp_feet` pitches the foot ``f`` under a shank at world
    rotation ``s`` (the leg solved for that foot)."""
    qw, qx, qy, qz = qmul(sw, -sx, -sy, -sz, fw, fx, fy, fz)  # the ankle's local rotation
    if qw < 0.0:
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    vn = np.sqrt(qx * qx + qy * qy + qz * qz)
    if vn < 1e-15:
        return False, (fw, fx, fy, fz)
    ang = 2.0 * np.arctan2(vn, qw)
    rx, ry, rz = ang * qx / vn, ang * qy / vn, ang * qz / vn  # rotation vector
    # a smooth (C¹) lower bound on the x (dorsiflexion) component, blended in by weight:
    # untouched above lo_x + scale, lo_x below lo_x − scale, a parabola between
    if rx >= lo_x + scale:
        return False, (fw, fx, fy, fz)
    soft = lo_x if rx <= lo_x - scale else lo_x + (rx - lo_x + scale) ** 2 / (4.0 * scale)
    rx = rx + w_f * (soft - rx)
    th = np.sqrt(rx * rx + ry * ry + rz * rz)
    h = 0.5 * th
    k = np.sin(h) / th if th > 1e-12 else 0.5
    return True, qmul(sw, sx, sy, sz, np.cos(h), k * rx, k * ry, k * rz)


@par
def _clamp_feet(hip, a, b, max_reach, ankle, foot_rot, weight, lo_x, scale, out):
    lo = abs(a - b) + 1e-6
    hi = (a + b) * max_reach
    for f in nb.prange(hip.shape[0]):
        out[f, 0], out[f, 1], out[f, 2], out[f, 3] = _clamp_foot(
            hip[f, 0], hip[f, 1], hip[f, 2], ankle[f, 0], ankle[f, 1], ankle[f, 2],
            foot_rot[f, 0], foot_rot[f, 1], foot_rot[f, 2], foot_rot[f, 3], weight[f], lo_x[f], scale, a, b, lo, hi)


@par
def _swing_measures(hip, a, b, max_reach, ankle, shift, foot_rot, toe_rot, weight, lo_x, scale, mtp, heel_pts,
                    fore_pts, ground_y, flat, low0, heel0, windows, swing, need, out):
    lo = abs(a - b) + 1e-6
    hi = (a + b) * max_reach
    H, n = shift.shape[0], shift.shape[1]
    for h in nb.prange(H):
        for s in range(out.shape[1]):
            out[h, s, 0] = 0.0 if need[0] else np.nan
            for m in range(1, 4):
                out[h, s, m] = np.inf if need[m] else np.nan
        for f in range(n):
            soles = (need[1] and windows[f, 0]) or (need[2] and windows[f, 1]) or (need[3] and windows[f, 2])
            if not (soles or need[0]):
                continue  # nothing wanted at this frame
            lift = shift[h, f]
            ax_, ay_, az_ = ankle[f, 0], ankle[f, 1] + lift, ankle[f, 2]
            s = swing[f]
            if need[0]:
                dx, dy, dz = ax_ - hip[f, 0], ay_ - hip[f, 1], az_ - hip[f, 2]
                cosk = min(max((a * a + b * b - (dx * dx + dy * dy + dz * dz)) / (2.0 * a * b), -1.0), 1.0)
                out[h, s, 0] = max(out[h, s, 0], np.pi - np.arccos(cosk))
            if not soles:
                continue
            if flat:
                qw, qx, qy, qz = _clamp_foot(hip[f, 0], hip[f, 1], hip[f, 2], ax_, ay_, az_,
                                             foot_rot[f, 0], foot_rot[f, 1], foot_rot[f, 2], foot_rot[f, 3],
                                             weight[f], lo_x[f], scale, a, b, lo, hi)
                heel = np.inf
                for k in range(heel_pts.shape[0]):
                    _, py, _ = rotate(qw, qx, qy, qz, heel_pts[k, 0], heel_pts[k, 1], heel_pts[k, 2])
                    heel = min(heel, ay_ + py)
                heel -= ground_y
                _, my, _ = rotate(qw, qx, qy, qz, mtp[0], mtp[1], mtp[2])
                tw, tx, ty, tz = qmul(qw, qx, qy, qz, toe_rot[f, 0], toe_rot[f, 1], toe_rot[f, 2], toe_rot[f, 3])
                low = np.inf
                for k in range(fore_pts.shape[0]):
                    _, py, _ = rotate(tw, tx, ty, tz, fore_pts[k, 0], fore_pts[k, 1], fore_pts[k, 2])
                    low = min(low, ay_ + my + py)
                low -= ground_y
            else:
                low, heel = low0[f] + lift, heel0[f] + lift
            if need[1] and windows[f, 0]:
                out[h, s, 1] = min(out[h, s, 1], low)
            if need[2] and windows[f, 1]:
                out[h, s, 2] = min(out[h, s, 2], low)
            if need[3] and windows[f, 2]:
                out[h, s, 3] = min(out[h, s, 3], heel)


def swing_measures(hip, thigh: float, shank: float, ankle, shift, foot_rot, toe_rot, weight, lo_x, scale: float,
                   mtp_from_ankle, heel_points, fore_points, ground, swing, n_swings: int, windows, *, max_reach: float = 0.9995,
                   need=(True, True, True, True)):
    """For candidate ankle lifts ``shift (H, n)`` over ``n`` swing frames (of swings
    ``swing (n,)`` in 0..n_swings-1), per candidate and swing ``(H, n_swings, 4)``: the peak
    knee flexion (the leg from hips ``hip (n, 3)`` to the raised ankle ``ankle (n, 3)``), the
    lowest forefoot point above the ground over the frames of ``windows[:, 0]`` and of
    ``windows[:, 1]``, and the lowest heel-line point over ``windows[:, 2]`` (``windows
    (n, 3)`` bool; a swing without such frames gets ``inf``, and 0 for its knee).

    ``ground`` is a height (flat: the foot is pitched as :func:`clamp_feet` pitches it and its
    lowest points found on it) or a pair ``(low0, heel0)`` of
    unlifted clearances ``(n,)`` each (uneven ground: the soles rise with the lift).

    ``need (4,)`` picks the measures to compute (the others come back NaN): frames that
    only the unwanted ones would look at are skipped."""
    flat, low0, heel0, swing, need = swing_args(np.shape(hip)[0], ground, swing, n_swings, need)
    out = np.empty((np.shape(shift)[0], int(n_swings), 4))
    _swing_measures(as_f64(hip), float(thigh), float(shank), float(max_reach), as_f64(ankle), as_f64(shift), as_f64(foot_rot),
                    as_f64(toe_rot), as_f64(weight), bound_args(np.shape(hip)[0], lo_x), float(scale), as_f64(mtp_from_ankle), as_f64(heel_points),
                    as_f64(fore_points), float(ground) if flat else 0.0, flat, low0, heel0,
                    np.ascontiguousarray(windows, dtype=np.bool_), swing, need, out)
    return out


@jit
def _interp_columns(x, xp, fp, out):
    for k in range(xp.shape[1]):
        out[k] = np.interp(x, xp[:, k], fp)


def interp_columns(x: float, xp, fp) -> np.ndarray:
    """``np.interp(x, xp[:, k], fp)`` for every column ``k`` of ``xp (H, n)``, ``fp (H,)``:
    ``(n,)`` (numba's ``np.interp``, numpy's algorithm: equal to the last bit)."""
    xp, fp = interp_args(xp, fp)
    out = np.empty(xp.shape[1])
    _interp_columns(float(x), xp, fp, out)
    return out


def clamp_feet(hip, thigh: float, shank: float, ankle, foot_rot, weight, lo_x, scale: float, *, max_reach: float = 0.9995):
    """Foot rotations ``(T, 4)`` whose ankle (the leg solved as in :func:`leg_chain` from hips
    at ``hip (T, 3)`` to ``ankle (T, 3)``) bends no further than ``lo_x`` (one bound, or one per frame) about its hinge:
    the ankle's rotation vector keeps its other components and its x one is raised to a
    C¹ lower bound (``x`` itself above ``lo_x + scale``, ``lo_x`` below ``lo_x − scale``,
    ``lo_x + (x − lo_x + scale)² / 4 scale`` between), blended in by ``weight (T,)``
    (0: the foot as given, e.g. while it is planted). Feet it leaves alone come back
    bit for bit. The leg solved again with the pitched foot keeps the bound; its knee's
    plane may turn a little (the pole is the foot's levelled forward)."""
    out = np.empty((np.shape(hip)[0], 4))
    _clamp_feet(as_f64(hip), float(thigh), float(shank), float(max_reach), as_f64(ankle), as_f64(foot_rot), as_f64(weight),
                bound_args(np.shape(hip)[0], lo_x), float(scale), out)
    return out


@inline
def _put(out, f, k, q):
    out[f, k, 0], out[f, k, 1], out[f, k, 2], out[f, k, 3] = q[0], q[1], q[2], q[3]


@par
def _leg_chain(pelvis_rot, pelvis_pos, hip_off, a, b, max_reach, ankle_pos, foot_rot, toe_rot, weight, lo_x, scale,
               slots, offsets, rest_rot, com, which, solved, rots, seg, col):
    T, n = rots.shape[0], rots.shape[1]
    lo = abs(a - b) + 1e-6
    hi = (a + b) * max_reach
    joints = np.arange(n)
    for ch in nb.prange((T + CHUNK - 1) // CHUNK):
        first, last = chunk(ch, T)
        wr = np.empty((n, 4))
        wp = np.empty((n, 3))
        for f in range(first, last):
            h, k, an = _leg_frame(pelvis_rot, pelvis_pos, hip_off, a, b, lo, hi, ankle_pos, foot_rot, weight, lo_x, scale, f)
            for j in range(n):
                for c in range(4):
                    rots[f, j, c] = rest_rot[j, c]
            _put(rots, f, solved[0], h)
            _put(rots, f, solved[1], k)
            _put(rots, f, solved[2], an)
            for c in range(4):
                rots[f, solved[3], c] = toe_rot[f, c]
            chain_frame(rots, f, joints, slots, offsets, pelvis_rot, pelvis_pos, wr, wp)
            for i in range(which.size):
                j = which[i]
                cx, cy, cz = rotate(wr[j, 0], wr[j, 1], wr[j, 2], wr[j, 3], com[j, 0], com[j, 1], com[j, 2])
                seg[f, col + i, 0], seg[f, col + i, 1], seg[f, col + i, 2] = wp[j, 0] + cx, wp[j, 1] + cy, wp[j, 2] + cz


def leg_chain(pelvis_rot, pelvis_pos, hip_offset, thigh: float, shank: float, ankle_pos, foot_rot, toe_rot,
              slots, offsets, rest_rot, com, solved, seg, col: int, *, max_reach: float = 0.9995, clamp=None,
              centres=None) -> np.ndarray:
    """One leg of a walk pass: the local rotations of hip, knee and ankle that put the ankle
    joint on ``ankle_pos (T, 3)`` with the foot at world rotation ``foot_rot (T, 4)``,
    ``toe_rot (T, 4)`` for the toes, then the leg's forward kinematics from the pelvis and
    its segments' centres of mass.

    The pelvis (the hip's parent) is at ``pelvis_rot (T, 4)``, ``pelvis_pos (T, 3)``; the hip
    ``hip_offset (3,)`` from it. The knee bends towards the foot's levelled forward
    direction (:func:`humanoid.ik.two_bone` with that pole, never straighter than
    ``max_reach`` of the leg); the rig's leg bones point along −Y at rest with the knee
    hinge on +X, their rest rotations the identity. The leg is ``n`` joints in parent-first order (``slots`` as in :func:`fk_subtree`,
    rest ``offsets (n, 3)``, ``rest_rot (n, 4)`` for the joints not solved, segment centres
    ``com (n, 3)``); ``solved`` gives the slots of hip, knee, ankle and toe joint.

    With ``clamp = (weight (T,), lo_x, scale)`` the foot is first pitched where the ankle
    would bend past ``lo_x``, exactly as :func:`clamp_feet` pitches it for these hips.

    Returns the leg's local rotations ``(T, n, 4)``; the segment centres go into
    ``seg[:, col:col + m]`` (a ``(T, K, 3)`` C-contiguous array): of the joints at the slots
    ``centres (m,)`` in their order (all ``n`` by default; e.g. only those with mass).
    """
    T = np.shape(pelvis_rot)[0]
    slots, which, solved, weight, lo_x, scale = leg_chain_args(T, slots, centres, solved, seg, col, clamp)
    rots = touched((T, slots.size, 4))
    _leg_chain(as_f64(pelvis_rot), as_f64(pelvis_pos), as_f64(hip_offset), float(thigh), float(shank), float(max_reach),
               as_f64(ankle_pos), as_f64(foot_rot), as_f64(toe_rot), weight, lo_x, scale, slots, as_f64(offsets), as_f64(rest_rot), as_f64(com), which,
               solved, rots, seg, int(col))
    return rots


# ---------------------------------------------------------------------- foot tracks
@jit
def _clip01(x):
    return min(max(x, 0.0), 1.0)


@jit
def _smooth5(x):
    return 10.0 * x**3 - 15.0 * x**4 + 6.0 * x**5


@jit
def _pivot(ax, ay, az, heading, px, py, pz, ankle_off, pitch, rate):
    """Ankle position and velocity of a foot pitched toe-up by ``pitch`` (rate ``rate``) about
    the pivot ``p`` (foot frame), on the anchor ``a`` with ``heading``."""
    hw, hy = np.cos(heading / 2), np.sin(heading / 2)
    rw, rx = np.cos(-pitch / 2), np.sin(-pitch / 2)
    r0, r1, r2 = rotate(rw, rx, 0.0, 0.0, ankle_off[0] - px, ankle_off[1] - py, ankle_off[2] - pz)
    qx, qy, qz = rotate(hw, 0.0, hy, 0.0, px + r0, py + r1, pz + r2)
    w = -rate
    vx, vy, vz = rotate(hw, 0.0, hy, 0.0, 0.0, -w * r2, w * r1)
    return ax + qx, ay + qy, az + qz, vx, vy, vz


@jit
def _heel_strike_at(on, flat, roll_in, pitch0, k, t):
    d = max(flat[k] - on[k], 1e-9)
    tau = _clip01((t - on[k]) / d)
    theta = pitch0 * roll_in[k]
    return theta * (1 - tau) ** 2, -2 * theta * (1 - tau) / d


@jit
def _heel_off_at(ho, off, roll_out, soft, shape, pitch0, k, t):
    d = max(off[k] - ho[k], 1e-9)
    tau = _clip01((t - ho[k]) / d)
    theta = pitch0 * roll_out[k]
    c, e = shape[k, 0], shape[k, 1]
    q = 1.0 - c - e
    # the heel rises from rest and the foot leaves the ground still rolling (at 3/4 of a
    # uniform acceleration's rate), so the swing starts up and forward; before a step up
    # ("soft") the roll comes to rest at toe off and the foot lifts straight up
    if soft[k]:
        return -theta * tau * tau * (3 - 2 * tau), -6 * theta * tau * (1 - tau) / d
    # (c τ² + e τ³ + (1 − c − e) τ⁴: (1.5, −0.5) the default roll, from rest and still rolling at toe
    # off; any shape gives the toe-off pitch θ, and its rate θ (4 − 2c − e) / d there)
    return (-theta * (c * tau**2 + e * tau**3 + q * tau**4),
            -theta * (2.0 * c * tau + 3.0 * e * tau**2 + 4.0 * q * tau**3) / d)


@jit
def _pitch_profile(tau, p0, m0, p1, m1, lo):
    mid = p1 - p0
    if tau <= 0.5:
        tb = _overshoot_knot(p0, m0, mid, lo)
        if tb > 0.0:  # (the heel-up roll slowed to rest at lo, then on towards level)
            if tau <= tb:
                u = tau / tb
                return (2 * u**3 - 3 * u**2 + 1) * p0 + (u**3 - 2 * u**2 + u) * tb * m0 + (-2 * u**3 + 3 * u**2) * lo
            u = (tau - tb) / (0.5 - tb)
            return (2 * u**3 - 3 * u**2 + 1) * lo + (u**3 - u**2) * (0.5 - tb) * mid
        a, b, ma, mb, u = p0, 0.0, m0, mid, tau / 0.5
    else:
        a, b, ma, mb, u = 0.0, p1, mid, m1, (tau - 0.5) / 0.5
    return (2 * u**3 - 3 * u**2 + 1) * a + (u**3 - 2 * u**2 + u) * 0.5 * ma + (-2 * u**3 + 3 * u**2) * b + (u**3 - u**2) * 0.5 * mb


@jit
def _overshoot_knot(p0, m0, mid, lo):
    """Where the swing's first half comes to rest at ``lo`` instead of overshooting below it (the
    cubic from ``p0`` with slope ``m0`` to level with slope ``mid`` at τ = 0.5 dips under ``lo``): the
    knot ``3 (lo − p0) / m0`` of a monotone piece to ``lo`` (0 when it does not dip, or cannot)."""
    if not (m0 < 0.0 and lo < p0):
        return 0.0
    A, B = 0.5 * m0, 0.5 * mid
    qa, qb, qc = 6 * p0 + 3 * A + 3 * B, -6 * p0 - 4 * A - 2 * B, A  # f'(u) = qa u² + qb u + qc
    low = min(p0, 0.0)
    disc = qb * qb - 4 * qa * qc
    if disc >= 0.0 and qa != 0.0:
        for r in ((-qb - np.sqrt(disc)) / (2 * qa), (-qb + np.sqrt(disc)) / (2 * qa)):
            if 0.0 < r < 1.0:
                low = min(low, (2 * r**3 - 3 * r**2 + 1) * p0 + (r**3 - 2 * r**2 + r) * A + (r**3 - r**2) * B)
    if low >= lo:
        return 0.0
    tb = 3.0 * (lo - p0) / m0
    return tb if tb < 0.45 else 0.0


@jit
def _toe_floor(x):
    """The toes' world pitch ``x`` kept from pointing down: 0 below 0, ``x − ε/2`` above ``ε``
    (0.03 rad), joined by ``x³/ε² − x⁴/(2ε³)`` (C², value 0 at 0: the toes leave the ground flat)."""
    eps = 0.03
    if x <= 0.0:
        return 0.0
    if x < eps:
        return x * x * x / (eps * eps) - x * x * x * x / (2.0 * eps * eps * eps)
    return x - 0.5 * eps


@jit
def _foot_track(t, anchor, heading, on, off, flat, ho, soft, roll_in, roll_out, shape, lift, bumps, powers, ankle_off, heel_off, mtp_off,
                hs_pitch, to_pitch, step_up, lowest, pos, pitch_out, head_out, toe_out, phase, swing):
    S = on.size
    for f in range(t.size):
        tf = t[f]
        k = min(max(np.searchsorted(on, tf, side="right") - 1, 0), S - 1)
        if not (tf > off[k] and k < S - 1):  # stance k: heel strike, flat, heel off
            swing[f] = False
            phase[f] = np.nan
            if tf < flat[k]:
                p, _ = _heel_strike_at(on, flat, roll_in, hs_pitch, k, tf)
            elif tf > ho[k]:
                p, _ = _heel_off_at(ho, off, roll_out, soft, shape, to_pitch, k, tf)
            else:
                p = 0.0
            piv = mtp_off if tf > ho[k] else heel_off
            x, y, z, _, _, _ = _pivot(anchor[k, 0], anchor[k, 1], anchor[k, 2], heading[k], piv[0], piv[1], piv[2], ankle_off, p, 0.0)
            pos[f, 0], pos[f, 1], pos[f, 2] = x, y, z
            pitch_out[f], head_out[f] = p, heading[k]
            toe_out[f] = 0.0 if tf > ho[k] else p  # the toes turn with the foot at heel strike, stay flat at heel off
            continue
        a, b = k, k + 1  # the swing between stances a and b
        swing[f] = True
        t_off, t_on = off[a], on[b]
        T_sw = t_on - t_off
        tau = (tf - t_off) / T_sw
        phase[f] = tau
        p0, r0 = _heel_off_at(ho, off, roll_out, soft, shape, to_pitch, a, t_off)
        p1, r1 = _heel_strike_at(on, flat, roll_in, hs_pitch, b, t_on)
        P0x, P0y, P0z, V0x, V0y, V0z = _pivot(anchor[a, 0], anchor[a, 1], anchor[a, 2], heading[a], mtp_off[0], mtp_off[1], mtp_off[2], ankle_off, p0, r0)
        P1x, P1y, P1z, V1x, V1y, V1z = _pivot(anchor[b, 0], anchor[b, 1], anchor[b, 2], heading[b], heel_off[0], heel_off[1], heel_off[2], ankle_off, p1, r1)
        # quintic Hermite: end positions and velocities matched, zero end accelerations, so the
        # swing leg's jerk (and the ZMP's) stays bounded at toe off and heel strike
        u3, u4, u5 = tau**3, tau**4, tau**5
        h0 = 1 - 10 * u3 + 15 * u4 - 6 * u5
        h1 = tau - 6 * u3 + 8 * u4 - 3 * u5
        h4 = -4 * u3 + 7 * u4 - 3 * u5
        h5 = 10 * u3 - 15 * u4 + 6 * u5
        x = h0 * P0x + h1 * T_sw * V0x + h4 * T_sw * V1x + h5 * P1x
        y = h0 * P0y + h1 * T_sw * V0y + h4 * T_sw * V1y + h5 * P1y
        z = h0 * P0z + h1 * T_sw * V0z + h4 * T_sw * V1z + h5 * P1z
        rise = P1y - P0y
        up = rise > step_up
        if up:  # a step up: the foot rises first and moves forward after, over the nosing
            sh = _smooth5(_clip01((tau - 0.2) / 0.8))
            x += (P1x - P0x) * (sh - h5)
            z += (P1z - P0z) * (sh - h5)
        if abs(rise) > step_up:  # stairs: up, climb by 70 % of the swing (the toes clear the nosing);
            # down, stay up until the foot is over the edge (30 %); zero end slopes keep the velocities
            tv = _clip01(tau / 0.7) if up else _clip01((tau - 0.3) / 0.7)
            y += rise * (_smooth5(tv) - h5)
        # (an integer power is numba's product by squaring whether the exponent is a literal or not: the same bits)
        y += (lift[a, 0] * bumps[0] * tau ** powers[0, 0] * (1 - tau) ** powers[0, 1]
              + lift[a, 1] * bumps[1] * tau ** powers[1, 0] * (1 - tau) ** powers[1, 1])
        pos[f, 0], pos[f, 1], pos[f, 2] = x, y, z
        # pitch: toe-off pitch and rate → level at mid-swing → heel-strike pitch and rate (before a
        # step up the foot keeps its toe-off pitch until it has risen: the toes miss the riser)
        tp = _clip01((tau - 0.2) / 0.8) if soft[a] else tau
        scale = (0.8 if soft[a] else 1.0) * T_sw
        pt = _pitch_profile(tp, p0, r0 * scale, p1, r1 * scale, lowest)
        dh = (heading[b] - heading[a] + np.pi) % (2 * np.pi) - np.pi
        head_out[f] = heading[a] + dh * (tau * tau * (3 - 2 * tau))
        # the toes, bent at toe off, straighten in the first 30 % of the swing, but never point down
        # while the foot is still heel-up (a smooth max(·, 0), until the foot levels by mid-swing)
        c = _clip01(tau / 0.3)
        bend = p0 * (1 - c * c * (3 - 2 * c))
        xx = pt - bend
        c = _clip01((tau - 0.3) / 0.3)
        pitch_out[f] = pt
        toe_out[f] = xx + (1.0 - c * c * (3 - 2 * c)) * (_toe_floor(xx) - xx)


def foot_track(t, anchor, heading, on, off, flat, heel_off_t, soft, roll_in, roll_out, lift, bumps, powers, ankle_off,
               heel_off, mtp_off, heel_strike_pitch: float, toe_off_pitch: float, step_up: float, roll_shape=None,
               lowest_pitch: float = -np.inf):
    """A foot track (:class:`generators.walk.tracks.FootTrack`; the tests hold its numpy
    definition) at times ``t (T,)``, from its ``S`` stances as arrays (``anchor (S, 3)``,
    ``heading``, ``on``, ``off``, ``flat``, ``heel_off_t``, ``soft``, ``roll_in``,
    ``roll_out``, each ``(S,)``), swing lifts ``(S-1, 2)`` raising the ankle by
    ``lift[k, i] · bumps[i] · τ^a (1 − τ)^b`` with ``(a, b) = powers[i]`` (``powers (2, 2)``
    non-negative integers, ``bumps (2,)`` the normalisers), and the foot model's offsets
    (``ankle_off``, ``heel_off``, ``mtp_off``, ``(3,)`` each).

    ``roll_shape (S, 2)``: each heel rise's ``(c, e)`` of ``θ (c τ² + e τ³ + (1 − c − e) τ⁴)`` from
    heel off to toe off (default ``(1.5, −0.5)`` for every stance). ``lowest_pitch``: the most
    heel-up a swinging foot pitches (a first half that would overshoot it comes to rest there).

    Returns the ankle position ``(T, 3)``, toe-up pitch, heading, the toe segment's own
    pitch, swing phase (NaN in stance) and whether in swing, ``(T,)`` each."""
    t = as_f64(t)
    T = t.size
    pos, pitch, head, toe, phase = np.empty((T, 3)), np.empty(T), np.empty(T), np.empty(T), np.empty(T)
    swing = np.empty(T, dtype=np.bool_)
    powers = track_args(on, powers)
    _foot_track(t, as_f64(anchor), as_f64(heading), as_f64(on), as_f64(off), as_f64(flat), as_f64(heel_off_t), np.ascontiguousarray(soft, dtype=np.bool_),
                as_f64(roll_in), as_f64(roll_out), roll_shape_args(on, roll_shape), as_f64(np.reshape(lift, (-1, 2))), as_f64(bumps), powers, as_f64(ankle_off),
                as_f64(heel_off), as_f64(mtp_off), float(heel_strike_pitch), float(toe_off_pitch), float(step_up),
                float(lowest_pitch), pos, pitch, head,
                toe, phase, swing)
    return pos, pitch, head, toe, phase, swing


# ---------------------------------------------------------------------- pelvis
@jit
def _pelvis_frames(heading, roll, yaw, obl, sacro_off, hip_off, q_root, q_sacro, hips):
    for f in range(heading.size):
        hw, hy = np.cos(heading[f] / 2), np.sin(heading[f] / 2)
        rw, rz = np.cos(roll[f] / 2), np.sin(roll[f] / 2)
        a = qmul(hw, 0.0, hy, 0.0, rw, 0.0, 0.0, rz)
        yw, yy = np.cos(yaw[f] / 2), np.sin(yaw[f] / 2)
        ow, oz = np.cos(obl[f] / 2), np.sin(obl[f] / 2)
        b = qmul(yw, 0.0, yy, 0.0, ow, 0.0, 0.0, oz)
        for c in range(4):
            q_root[f, c], q_sacro[f, c] = a[c], b[c]
        for s in range(hip_off.shape[0]):
            x, y, z = rotate(b[0], b[1], b[2], b[3], hip_off[s, 0], hip_off[s, 1], hip_off[s, 2])
            hips[s, f, 0], hips[s, f, 1], hips[s, f, 2] = rotate(a[0], a[1], a[2], a[3], sacro_off[0] + x, sacro_off[1] + y,
                                                                  sacro_off[2] + z)


def pelvis_frames(heading, roll, yaw, obliquity, sacro_offset, hip_offsets):
    """Per frame, the root's rotation ``R_y(heading) R_z(roll)`` and the pelvis's
    ``R_y(yaw) R_z(obliquity)`` ``(T, 4)`` each (angles ``(T,)``), and the hips' offsets from
    the root ``(S, T, 3)``: ``root · (sacro_offset + pelvis · hip_offsets[s])``."""
    heading = as_f64(heading)
    T = heading.size
    hip_off = as_f64(np.reshape(hip_offsets, (-1, 3)))
    q_root, q_sacro, hips = np.empty((T, 4)), np.empty((T, 4)), np.empty((hip_off.shape[0], T, 3))
    _pelvis_frames(heading, as_f64(roll), as_f64(yaw), as_f64(obliquity), as_f64(sacro_offset), hip_off, q_root, q_sacro, hips)
    return q_root, q_sacro, hips


# ---------------------------------------------------------------------- gait angles


@jit
def _parabolic(y, c, half, sign, out):
    n = y.size
    for i in range(n):
        best = y[i]
        for k in range(1, half + 1):
            q = c * k * k
            a = y[max(i - k, 0)] + sign * q
            b = y[min(i + k, n - 1)] + sign * q
            if sign > 0:
                best = min(best, a, b)
            else:
                best = max(best, a, b)
        out[i] = best


@jit
def _parabolas(y, c, sign, out, v, z):
    """``out[i] = min_j y[j] + c (i − j)²`` (``sign`` +1) or ``max_j y[j] − c (i − j)²`` (−1)
    over all samples: the lower envelope of the parabolas, in one sweep (Felzenszwalb and
    Huttenlocher 2012)."""
    n = y.size
    k = 0
    v[0] = 0
    z[0], z[1] = -np.inf, np.inf
    for q in range(1, n):
        while True:
            p = v[k]
            x = sign * (y[q] - y[p]) / (2.0 * c * (q - p)) + 0.5 * (q + p)  # where q's parabola passes p's
            if x <= z[k]:
                k -= 1
            else:
                break
        k += 1
        v[k] = q
        z[k], z[k + 1] = x, np.inf
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d = q - v[k]
        out[q] = y[v[k]] + sign * c * d * d


@inline
def _opening(y, c, c_up, half, out):
    n = y.size
    e = np.empty(n)
    v = np.empty(n, dtype=np.int64)
    z = np.empty(n + 1)
    span = np.max(y) - np.min(y)
    # beyond |k| > sqrt(span / c) no sample beats the centre one (nor do the held ends):
    # the window then does not bind and the envelope's sweep gives the same values
    if c_up * half * half >= span:
        _parabolas(y, c_up, 1.0, e, v, z)
    else:
        _parabolic(y, c_up, half, 1.0, e)
    if c * half * half >= np.max(e) - np.min(e):
        _parabolas(e, c, -1.0, out, v, z)
    else:
        _parabolic(e, c, half, -1.0, out)


@jit
def _opening_k(y, c, c_up, half, out):
    _opening(y, c, c_up, half, out)


@inline
def _blur(y, w, out):
    """Correlation with symmetric weights ``w (2r + 1,)``, ends held (scipy's ``nearest``)."""
    n, r = y.size, w.size // 2
    for i in range(n):
        acc = w[r] * y[i]
        for k in range(1, r + 1):
            acc += w[r + k] * (y[max(i - k, 0)] + y[min(i + k, n - 1)])
        out[i] = acc


@jit
def _pelvis_curve(env, c, c_up, half, w, size, gain, tol, rounds, out):
    n = env.size
    y = np.empty(n)
    over = np.empty(n)
    wide = np.empty(n)
    push = np.empty(n)
    _opening(env, c, c_up, half, y)
    _blur(y, w, out)
    lo, hi = size // 2, (size - 1) // 2  # scipy's window for an even size too
    for _ in range(rounds):
        top = 0.0
        for i in range(n):
            over[i] = max(out[i] - env[i], 0.0)
            top = max(top, over[i])
        if top < tol:
            break
        for i in range(n):
            m = over[max(i - lo, 0)]
            for j in range(max(i - lo, 0) + 1, min(i + hi, n - 1) + 1):
                m = max(m, over[j])
            wide[i] = m
        _blur(wide, w, push)
        for i in range(n):
            out[i] -= gain * push[i]
    for i in range(n):
        out[i] = min(out[i], env[i])


@jit
def _reach_envelope(root_xz, hip_off, ankle, d_max, margin, out):
    for f in range(root_xz.shape[0]):
        env = np.inf
        for s in range(hip_off.shape[0]):
            dx = root_xz[f, 0] + hip_off[s, f, 0] - ankle[s, f, 0]
            dz = root_xz[f, 1] + hip_off[s, f, 2] - ankle[s, f, 2]
            y = ankle[s, f, 1] - hip_off[s, f, 1] + np.sqrt(max(d_max[s, f] * d_max[s, f] - (dx * dx + dz * dz), 0.0))
            env = min(env, y)
        out[f] = env - margin


def reach_envelope(root_xz, hip_offsets, ankles, d_max, margin: float) -> np.ndarray:
    """The highest root height ``(T,)`` (less ``margin``) at which every hip reaches its ankle
    within ``d_max``: the root at ``root_xz (T, 2)`` on the ground plane, hips ``hip_offsets
    (S, T, 3)`` from the root, ankles ``(S, T, 3)``, ``d_max (S,)`` per leg or ``(S, T)`` per leg
    and frame."""
    root_xz, hip, ank, dm = reach_args(root_xz, hip_offsets, ankles, d_max)
    out = np.empty(root_xz.shape[0])
    _reach_envelope(root_xz, hip, ank, dm, float(margin), out)
    return out


def pelvis_curve(env, c: float, c_up: float, half: int, sigma: float, size: int, *, gain: float = 1.5,
                 tol: float = 1e-5, rounds: int = 10) -> np.ndarray:
    """A smooth curve under an envelope ``env (n,)``: its :func:`parabolic_opening`
    (``c``, ``c_up``, ``half``) blurred by a Gaussian of ``sigma`` samples (ends held), then
    pushed down where it still pokes through, up to ``rounds`` times: by ``gain`` times the
    blurred running maximum (``size`` samples, scipy's window) of the excess, until that is
    under ``tol``; at last the lower of it and ``env``."""
    env = as_f64(env)
    half, size = curve_args(half, size)
    out = np.empty_like(env)
    _pelvis_curve(env, float(c), float(c_up), half, gaussian_weights(sigma), size, float(gain), float(tol), int(rounds), out)
    return out


def parabolic_opening(y, c: float, half: int, c_up: float | None = None) -> np.ndarray:
    """Morphological opening of a sampled signal ``y (n,)`` by parabolas (``k`` in samples,
    ``|k| <= half``; ends held): erosion ``e = min_k y[i+k] + c_up k²``, then dilation
    ``max_k e[i+k] − c k²``. The result lies under ``y``; it is made of downward parabolas of
    second difference ``−2c`` where it leaves ``y`` (rounding narrow peaks). With the same
    ``c`` both ways (the default) smooth valleys of any sharpness come back as they are;
    a gentler ``c_up < c`` also bounds their bend, to ``2c·2c_up / (2c − 2c_up)``."""
    y = as_f64(y)
    half, _ = curve_args(half)
    out = np.empty_like(y)
    if y.size:
        _opening_k(y, float(c), float(c if c_up is None else c_up), half, out)
    return out


# ---------------------------------------------------------------------- upper body
@inline
def _power(w, x, y, z, t):
    """``q^t`` of a unit quaternion (w, x, y, z): the rotation about its axis by ``t`` times its
    angle, shortest arc (``slerp(1, q, t)``); the identity for a rotation of no angle."""
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = np.sqrt(x * x + y * y + z * z)
    if n < 1e-300:
        return 1.0, 0.0, 0.0, 0.0
    h = t * np.arctan2(n, w)
    k = np.sin(h) / n
    return np.cos(h), k * x, k * y, k * z


@jit
def _pose(rest, q_root, q_sacro, sacro, s, thorax, lean, heading, nod, twist, counter, leans, shoulders, elbows, fingers,
          finger_side, arm_swing, arm_abduction, elbow_flexion, elbow_swing, finger_curl, neck_chain, head, follow, out):
    F, J = out.shape[0], out.shape[1]
    sides = (1.0, -1.0)  # left, right
    # the neck's rest rotation in the world (the root at rest, then the chain's rest rotations)
    rw, rx, ry, rz = rest[0, 0], rest[0, 1], rest[0, 2], rest[0, 3]
    for j in neck_chain:
        rw, rx, ry, rz = qmul(rw, rx, ry, rz, rest[j, 0], rest[j, 1], rest[j, 2], rest[j, 3])
    for f in range(F):
        for j in range(J):
            for c in range(4):
                out[f, j, c] = rest[j, c]
        for c in range(4):
            out[f, 0, c] = q_root[f, c]
            out[f, sacro, c] = q_sacro[f, c]
        h = counter * thorax[f] / max(twist.size, 1) / 2
        tw, ty = np.cos(h), np.sin(h)
        for j in twist:
            out[f, j, 0], out[f, j, 1], out[f, j, 2], out[f, j, 3] = tw, 0.0, ty, 0.0
        h = lean[f] / max(leans.size, 1) / 2
        lw, lx = np.cos(h), np.sin(h)
        for j in leans:
            out[f, j, 0], out[f, j, 1], out[f, j, 2], out[f, j, 3] = qmul(lw, lx, 0.0, 0.0, out[f, j, 0], out[f, j, 1],
                                                                         out[f, j, 2], out[f, j, 3])
        for k in range(2):
            sign = sides[k]
            flex = -sign * arm_swing * s[f]
            aw, ax = np.cos(-flex / 2), np.sin(-flex / 2)
            bw, bz = np.cos(sign * arm_abduction / 2), np.sin(sign * arm_abduction / 2)
            j = shoulders[k]
            out[f, j, 0], out[f, j, 1], out[f, j, 2], out[f, j, 3] = qmul(aw, ax, 0.0, 0.0, bw, 0.0, 0.0, bz)
            e = -max(elbow_flexion + elbow_swing * flex / max(arm_swing, 1e-9), 0.0) / 2
            j = elbows[k]
            out[f, j, 0], out[f, j, 1], out[f, j, 2], out[f, j, 3] = np.cos(e), np.sin(e), 0.0, 0.0
            cw, cz = np.cos(-sign * finger_curl / 2), np.sin(-sign * finger_curl / 2)
            for i in range(fingers.size):
                if finger_side[i] == k:
                    j = fingers[i]
                    out[f, j, 0], out[f, j, 1], out[f, j, 2], out[f, j, 3] = cw, 0.0, 0.0, cz
        nw, nx, ny, nz = out[f, 0, 0], out[f, 0, 1], out[f, 0, 2], out[f, 0, 3]
        for j in neck_chain:
            nw, nx, ny, nz = qmul(nw, nx, ny, nz, out[f, j, 0], out[f, j, 1], out[f, j, 2], out[f, j, 3])
        # the head: the heading, then the share ``follow`` of the trunk's own rotation in the
        # heading's frame (the neck's turn from rest: R_y(heading)⁻¹ · neck · rest⁻¹), then the nod
        hw, hy = np.cos(heading[f] / 2), np.sin(heading[f] / 2)
        dw, dx, dy, dz = qmul(nw, nx, ny, nz, rw, -rx, -ry, -rz)
        dw, dx, dy, dz = qmul(hw, 0.0, -hy, 0.0, dw, dx, dy, dz)
        pw, px, py, pz = _power(dw, dx, dy, dz, follow)
        pw, px, py, pz = qmul(hw, 0.0, hy, 0.0, pw, px, py, pz)
        cw, cx = np.cos(nod[f] / 2), np.sin(nod[f] / 2)
        pw, px, py, pz = qmul(pw, px, py, pz, cw, cx, 0.0, 0.0)
        out[f, head, 0], out[f, head, 1], out[f, head, 2], out[f, head, 3] = qmul(nw, -nx, -ny, -nz, pw, px, py, pz)


def upper_body_pose(rest, q_root, q_sacro, sacro: int, s, thorax, lean, heading, nod, twist, counter: float, leans, shoulders,
                    elbows, fingers, finger_side, arm_swing: float, arm_abduction: float, elbow_flexion: float,
                    elbow_swing: float, finger_curl: float, neck_chain, head: int, follow: float = 0.0) -> np.ndarray:
    """The upper body's local rotations at ``F`` keys (:func:`generators.walk.upper_body.upper_body_keys`
    says what each joint does).

    Parameters
    ----------
    rest : ndarray, shape (J, 4)
        The rig's rest rotations (the joints not named keep them).
    q_root, q_sacro : ndarray, shape (F, 4)
        The root's and the pelvis's rotations.
    sacro, head : int
        The pelvis and head joints.
    s, thorax, lean, heading, nod : ndarray, shape (F,)
        The arms' stride signal, the thorax's, the forward lean (radians, shared out among
        ``leans``), the heading, the head's nod (radians, nose down positive).
    twist, leans, neck_chain : ndarray of int, shape (k,)
        The spine's twist joints, its lean joints, and the joints between root and neck
        whose rotation is not the identity (root side first).
    counter : float
        The thorax's rotation per unit of ``thorax`` (shared out among ``twist``).
    shoulders, elbows : ndarray of int, shape (2,)
        Left and right.
    fingers, finger_side : ndarray of int, shape (m,)
        The curling finger joints and their side (0 left, 1 right).
    arm_swing, arm_abduction, elbow_flexion, elbow_swing, finger_curl : float
        Radians.
    follow : float
        The share of the trunk's rotation the head keeps (0: level, facing the heading).

    Returns
    -------
    ndarray, shape (F, J, 4)
    """
    rest = as_f64(rest)
    out = np.empty((np.shape(s)[0], rest.shape[0], 4))
    _pose(rest, as_f64(q_root), as_f64(q_sacro), int(sacro), as_f64(s), as_f64(thorax), as_f64(lean), as_f64(heading),
          as_f64(nod), as_i64(twist), float(counter), as_i64(leans), as_i64(shoulders), as_i64(elbows), as_i64(fingers),
          as_i64(finger_side), float(arm_swing), float(arm_abduction), float(elbow_flexion), float(elbow_swing),
          float(finger_curl), as_i64(neck_chain), int(head), float(follow), out)
    return out


# ---------------------------------------------------------------------- ZMP preview servo
@jit
def _servo(A, B, C, G_i, G_x, p_ref, ff, x0, out, p_out):
    """The servo's recursion, step by step (each step needs the state the last one left)."""
    n, D = p_ref.shape
    for d in range(D):
        x = x0[:, d].copy()
        err = 0.0
        for k in range(n):
            p = C[0] * x[0] + C[1] * x[1] + C[2] * x[2]
            err += p - p_ref[k, d]
            u = -G_i * err - (G_x[0] * x[0] + G_x[1] * x[1] + G_x[2] * x[2]) - ff[k, d]
            out[k, 0, d] = x[0]
            out[k, 1, d] = x[1]
            out[k, 2, d] = x[2]
            p_out[k, d] = p
            x0_, x1_, x2_ = x[0], x[1], x[2]
            x[0] = A[0, 0] * x0_ + A[0, 1] * x1_ + A[0, 2] * x2_ + B[0] * u
            x[1] = A[1, 0] * x0_ + A[1, 1] * x1_ + A[1, 2] * x2_ + B[1] * u
            x[2] = A[2, 0] * x0_ + A[2, 1] * x1_ + A[2, 2] * x2_ + B[2] * u


def preview_servo(A, B, C, G_i: float, G_x, p_ref, ff, x0):
    """The ZMP preview servo run over a reference (:func:`generators.walk.com_plan.preview_control`).

    At each step ``k``: the model's ZMP ``p = C x``, the error summed, ``e += p − p_ref[k]``,
    the jerk ``u = −G_i e − G_x·x − ff[k]``, then ``x ← A x + B u``; each of the ``D`` ground
    axes on its own.

    Parameters
    ----------
    A : ndarray, shape (3, 3)
        The cart-table model's step on the state ``(c, ċ, c̈)``.
    B, C, G_x : ndarray, shape (3,)
        Its jerk input, its ZMP output, the state gain.
    G_i : float
        The integral gain.
    p_ref, ff : ndarray, shape (n, D)
        The reference ZMP and the previewed reference's feed-forward, per step.
    x0 : ndarray, shape (3, D)
        The initial state.

    Returns
    -------
    states : ndarray, shape (n, 3, D)
        The state at each step (before its update).
    zmp : ndarray, shape (n, D)
        The model's ZMP at each step.
    """
    p_ref = as_f64(p_ref)
    out = np.empty((p_ref.shape[0], 3, p_ref.shape[1]))
    p_out = np.empty(p_ref.shape)
    _servo(as_f64(A), as_f64(B), as_f64(C), float(G_i), as_f64(G_x), p_ref, as_f64(ff), as_f64(x0), out, p_out)
    return out, p_out
