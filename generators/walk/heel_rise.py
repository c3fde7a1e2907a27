"""The trailing foot's heel rise, fitted to the body that walks on it; the knee the legs are planned for.

From heel off to toe off the trailing foot rolls about its balls (:mod:`generators.walk.tracks`),
``θ (c τ² + e τ³ + (1 − c − e) τ⁴)`` heel-up over the roll's time ``τ``. How high the heel has to be at each
moment is not the foot's own business: with the pelvis where the body's balance and the other leg
put it, the heel's height sets how far the ankle is from the hip, and so the trailing knee. One
scripted roll for every stance (``θ`` = 62°, ``(c, e)`` = (1.5, −0.5)) left the knee dipping after toe off on
every cycle (42° → 37° → 60°), and the first full step, whose hip runs ahead of the script,
pushed off with a nearly straight knee that then whipped to 48° in six frames (a pop of 2.4 times
the clip's 99th percentile of angular acceleration).

So each stance's roll is solved from the planned body instead (the stance leg's geometry
and the body's progress fix the heel's rise, as in the inverted-pendulum walking models of McGeer
1990 and Kuo 2007), by :func:`fit_rolls`:

* ``θ`` so that the knee is at ``knee_toe_off`` when the toes leave (normal 35–45°), the hip
  where the plan has it then;
* the shape ``(c, e)`` so that it is at ``knee_opposite_strike`` when the other foot strikes
  (normal ≈ 12°), part way through the roll.

For a hip ``H``, the balls ``M`` and the ankle's offset ``v`` from the balls in the foot's frame,
the ankle sits at ``M + R_y(h) R_x(−p) v`` at toe-up pitch ``p``, and a knee flexed by ``κ`` puts it
``d(κ) = √(a² + b² + 2ab cos κ)`` from the hip: with ``D = R_y(h)ᵀ (H − M)`` that is
``A cos p + B sin p = (|D|² + |v|² − d²)/2 − D_x v_x`` (``A = D_y v_y + D_z v_z``,
``B = D_y v_z − D_z v_y``), solved in closed form (:func:`pitch_for_knee`).

The fit is bounded: ``θ`` within the toes' range at toe off (``min_toe_off_pitch`` to
``toe_off_pitch``; normal toe dorsiflexion 40–60°, the rig's joint 70°), scaled down for a short
step as the script was. The shape is ``c τ² + e τ³ + (1 − c − e) τ⁴`` (:func:`roll_through`):
its rate at toe off is held at the script's (:data:`TOE_OFF_RATE`; a faster flick carries the
swinging foot's pitch past the toes' range, and the swing's slowing of it is then a pop), and it
rises monotonically (a heel that never sinks back). The swing leaves from the fitted roll as it
left the script's (the foot track starts it at the roll's pitch and rate), so the ankle's path
stays C¹ into the swing. The pelvis height is planned for the same knee (:class:`KneeTargets`,
:func:`generators.walk.generate._root_height`, some degrees less over the roll), so the two are
fitted in turn, twice, before the dynamics filter, which then moves the pelvis by millimetres.
Where the filter cannot then keep the multi-body ZMP within its tolerance, the walk is made again
with the script and the better balanced kept (:func:`generators.walk.generate.generate_walk`).

On the default 20-step walk against the script: the worst pop 2.42 → 1.28 times the 99th
percentile (the first full stride's push-off left with a knee of 12° that whipped to 48° in six
frames; now 21–33°), the trailing knee when the other foot strikes 39 → 31°, the CMP–ZMP
separation's 90th percentile 16 → 14 cm, the knee at toe off 37°, the swinging toes 68° of the
rig's 70° at most (69°). On the steady strides the fit sits on its bounds (``θ`` = 62°, ``c`` = 0:
the heel rising as late and as fast as the roll may): the knee's targets ask more than a foot
rolling on flat toes can give, and the pelvis is lowered for part of the rest (``_ROLL_SPARE``
short of the targets: lowered further, it bent the other knee's loading response to 25–35° and
lost the balance of the envelope's fastest corners). The knee still dips by 2° after toe off and
the thigh reaches 10° behind vertical (normal ≥ 15°): a foot that also rolls over its toe tips at
the end of the stance would give the rest.

The first stance (standing until its push-off), the last two (the walk slowing to a stop), those
before a step up and those whose outgoing stride is short keep the script: their hips do not run
over a steady foot.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from humanoid import interp

__all__ = ["KneeTargets", "TOE_OFF_RATE", "pitch_for_knee", "fit_rolls", "roll_through", "rolls_with_body"]


def _into_foot(x, heading):
    """World vectors ``x (n, 3)`` in the frames of feet at ``heading (n,)`` (``R_y(h)ᵀ x``)."""
    c, s = np.cos(heading), np.sin(heading)
    return np.stack((c * x[:, 0] - s * x[:, 2], x[:, 1], s * x[:, 0] + c * x[:, 2]), -1)


def _from_foot(x, heading):
    """Vectors ``x (n, 3)`` in the frames of feet at ``heading (n,)``, in the world (``R_y(h) x``)."""
    c, s = np.cos(heading), np.sin(heading)
    return np.stack((c * x[:, 0] + s * x[:, 2], x[:, 1], -s * x[:, 0] + c * x[:, 2]), -1)


def pitch_for_knee(hip, mtp, heading, v, thigh: float, shank: float, knee, guess):
    """Toe-up pitches ``p (n,)`` (radians, negative heel-up) of feet rolling about their balls at
    ``mtp (n, 3)`` (world, headings ``heading (n,)``) that flex the knee of a leg from hips
    ``hip (n, 3)`` by ``knee (n,)``; ``v (3,)`` is the ankle's offset from the balls in the foot's
    frame, ``guess (n,)`` picks the nearer of the two roots. NaN where no pitch gives that knee."""
    D = _into_foot(np.atleast_2d(hip) - np.atleast_2d(mtp), np.broadcast_to(heading, np.shape(knee)))
    v = np.asarray(v, dtype=np.float64)
    d2 = thigh * thigh + shank * shank + 2.0 * thigh * shank * np.cos(knee)
    rhs = 0.5 * (np.sum(D * D, -1) + v @ v - d2) - D[:, 0] * v[0]
    A = D[:, 1] * v[1] + D[:, 2] * v[2]
    B = D[:, 1] * v[2] - D[:, 2] * v[1]
    phi = np.arctan2(B, A)
    with np.errstate(invalid="ignore"):
        half = np.arccos(rhs / np.hypot(A, B))
    guess = np.asarray(guess, dtype=np.float64)
    roots = np.stack((phi + half, phi - half))
    roots = (roots - guess + np.pi) % (2.0 * np.pi) - np.pi + guess  # (the turn nearest the guess)
    pick = np.argmin(np.abs(roots - guess), axis=0)
    return np.take_along_axis(roots, pick[None], 0)[0]


class KneeTargets:
    """The knee flexion the legs are planned for, per side at any times (radians).

    From heel off to toe off of a roll fitted to the body (:func:`rolls_with_body`), the trailing
    knee rising through ``knee_opposite_strike`` when the other foot strikes to ``knee_toe_off``
    (a monotone cubic through them), eased back over the first :data:`RELEASE` of the cycle after
    toe off. Elsewhere ``min_knee_flexion``: the stance leg as straight as the pelvis's smooth path
    leaves it (its loading response comes from that path's rounding of the double support: 16–19°
    at 9–10 % of the cycle on the test walks; a planned 15° loading response in the stance legs'
    reach made the fastest and slowest corners of the envelope lose their balance), the swing leg
    reaching forward, a knee that never locks.
    """

    def __init__(self, tracks, opts, *, fit: bool = True):
        self.opts = opts
        self.rolls = {side: [] for side in tracks}  # (without ``fit``: none, every roll the script's)
        self._table = {}
        for side, tr in tracks.items():
            other = next(o for o in tracks if o != side)
            strikes = np.array([st.t_on for st in tracks[other].stances[1:]])
            rows = []
            for i, st in enumerate(tr.stances):
                if not (fit and rolls_with_body(tr, i)):
                    continue
                inside = strikes[(strikes > st.t_heel_off + 1e-3) & (strikes < st.t_off - 1e-3)]
                tm = float(inside[0]) if inside.size else None
                self.rolls[side].append((i, tm))
                # (without a strike in the roll: the straight line from heel off to toe off, as a
                # monotone cubic through two points is, through its middle)
                lo, hi = opts.min_knee_flexion, opts.knee_toe_off
                x = (st.t_heel_off, 0.5 * (st.t_heel_off + st.t_off) if tm is None else tm, st.t_off)
                y = (lo, 0.5 * (lo + hi) if tm is None else max(opts.knee_opposite_strike, lo), hi)
                rows.append((*x, *y, *_monotone_slopes(x, y), RELEASE * (st.t_off - st.t_on) / 0.6))
            self._table[side] = np.array(rows, dtype=np.float64).reshape(-1, 10)
        self.tracks = tracks

    def at(self, side: str, t, *, spare: float = 0.0) -> np.ndarray:
        """The targets at times ``t``; over the fitted rolls ``spare`` less (down to
        ``min_knee_flexion``: what the pelvis is planned for, :func:`generators.walk.generate._root_height`)."""
        lo = self.opts.min_knee_flexion
        t = np.asarray(t, dtype=np.float64)
        k = np.full(t.shape, lo)
        tb = self._table[side]
        if not tb.size:
            return k
        j = np.clip(np.searchsorted(tb[:, 0], t, side="right") - 1, 0, tb.shape[0] - 1)
        x0, x1, x2, y0, y1, y2, m0, m1, m2, ease = tb[j].T
        first = t <= x1
        xa, xb = np.where(first, x0, x1), np.where(first, x1, x2)
        ya, yb, ma, mb = np.where(first, y0, y1), np.where(first, y1, y2), np.where(first, m0, m1), np.where(first, m1, m2)
        h = xb - xa
        u = np.clip((t - xa) / h, 0.0, 1.0)
        curve = (2 * u**3 - 3 * u**2 + 1) * ya + (u**3 - 2 * u**2 + u) * h * ma + (-2 * u**3 + 3 * u**2) * yb + (u**3 - u**2) * h * mb
        roll = (t > x0) & (t <= x2)
        k = np.where(roll, np.maximum(curve - spare, lo), k)
        # (and, eased out over the swing's first RELEASE of the cycle after it: the pelvis is not
        # let go at toe off all at once)
        w = np.clip((t - x2) / ease, 0.0, 1.0)
        end = np.maximum(y2 - spare, lo)
        after = (t > x2) & (t < x2 + ease)
        return np.where(after, np.maximum(k, end + (lo - end) * w * w * (3 - 2 * w)), k)


def _monotone_slopes(x, y) -> tuple[float, float, float]:
    """The slopes at three points of a monotone C¹ cubic through them (Fritsch and Carlson 1980, as
    scipy's PchipInterpolator: a weighted harmonic mean inside, a one-sided three-point estimate
    at the ends, zero at an extremum)."""
    h0, h1 = x[1] - x[0], x[2] - x[1]
    d0, d1 = (y[1] - y[0]) / h0, (y[2] - y[1]) / h1
    mid = 0.0 if d0 * d1 <= 0 else (3 * h0 + 3 * h1) / ((2 * h1 + h0) / d0 + (h1 + 2 * h0) / d1)

    def edge(h0, h1, d0, d1):
        m = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
        if np.sign(m) != np.sign(d0):
            return 0.0
        if np.sign(d0) != np.sign(d1) and abs(m) > 3 * abs(d0):
            return 3 * d0
        return m

    return edge(h0, h1, d0, d1), mid, edge(h1, h0, d1, d0)


def rolls_with_body(track, i: int) -> bool:
    """Whether stance ``i`` of a track has its heel rise fitted to the body: not the first
    (standing until its push-off), nor the last two (slowing to a stop), nor one before a step up,
    nor one whose outgoing stride is short (the script scales its roll below 3/4)."""
    st = track.stances[i]
    return 0 < i < len(track.stances) - 2 and not st.soft_off and st.t_off > st.t_heel_off and st.roll_out >= 0.75


def _mtp(tr, idx):
    """The balls' world points ``(n, 3)`` of stances ``idx`` of a track, and their headings ``(n,)``."""
    anchor = np.array([tr.stances[i].anchor for i in idx]).reshape(-1, 3)
    heading = np.array([tr.stances[i].heading for i in idx])
    return anchor + _from_foot(np.broadcast_to(np.asarray(tr.model.mtp_off, float), anchor.shape), heading), heading


#: the roll's rate at toe off, per roll time and toe-off pitch: the script's (1.5τ² − 0.5τ³), so the
#: swing leaves as it did and its pitch overshoots no further (the toes stay inside their range)
TOE_OFF_RATE = 1.5
RELEASE = 0.05  #: of the cycle: over this much of the swing the trailing knee's target at toe off is eased out
_C_GRID = np.linspace(-3.0, 6.0, 1801)
_TAU_GRID = np.linspace(0.0, 1.0, 101)


def roll_through(ratio, tau) -> np.ndarray:
    """Roll shapes ``(n, 2)`` ``(c, e)`` of ``c τ² + e τ³ + (1 − c − e) τ⁴`` (0 at heel off with no
    slope, 1 at toe off with the slope :data:`TOE_OFF_RATE`) through ``ratio (n,)`` at ``tau (n,)``
    (0 < τ < 1), or the nearest that rises monotonically (a heel that never sinks back)."""
    s = TOE_OFF_RATE
    ratio, tau = np.asarray(ratio, dtype=np.float64), np.asarray(tau, dtype=np.float64)
    # with e = 4 − 2c − s and the quartic's 1 − c − e = c + s − 3, the value at τ is
    # c τ²(1 − τ)² + (4 − s) τ³ + (s − 3) τ⁴
    want = (ratio - (4.0 - s) * tau**3 - (s - 3.0) * tau**4) / (tau * tau * (1.0 - tau) ** 2)
    c = np.clip(want, *_monotone_c())
    return np.stack((c, 4.0 - 2.0 * c - s), -1)


@functools.cache
def _monotone_c() -> tuple[float, float]:
    """The range of ``c`` whose roll (with :data:`TOE_OFF_RATE`) rises monotonically: ``p'/τ =
    2c + 3eτ + 4qτ² ≥ 0`` on [0, 1], found on a grid of ``c`` and ``τ`` (it is [0, 6] for 1.5)."""
    s = TOE_OFF_RATE
    c = _C_GRID[:, None]
    slope = 2.0 * c + 3.0 * (4.0 - 2.0 * c - s) * _TAU_GRID + 4.0 * (c + s - 3.0) * _TAU_GRID**2
    ok = _C_GRID[np.all(slope >= -1e-12, axis=1)]
    return float(ok.min()), float(ok.max())


def _pitch_or_bound(hip, mtp, heading, v, m, knee, guess):
    """:func:`pitch_for_knee` as heel-up pitches ``(n,)``, and where no pitch gives the knee: 0 if
    the hip is too close for it even over a flat foot, ``inf`` if too far even heel-up."""
    p = -pitch_for_knee(hip, mtp, heading, v, m.thigh, m.shank, knee, -np.asarray(guess, dtype=np.float64))
    d_flat = np.linalg.norm(hip - (mtp + _from_foot(np.broadcast_to(v, hip.shape), heading)), axis=-1)
    close = d_flat < np.sqrt(m.thigh**2 + m.shank**2 + 2 * m.thigh * m.shank * np.cos(knee))
    return np.where(np.isfinite(p), p, np.where(close, 0.0, np.inf))


def fit_rolls(tracks, t, hips, knees: KneeTargets, *, lowest: float) -> dict:
    """Each track with every roll of ``knees`` (:func:`rolls_with_body`) fitted to the hips ``hips[side] (T, 3)``
    at the clip's times ``t`` (module docstring): the script's ``θ`` (``roll_out``) so that the
    knee is at ``knee_toe_off`` at toe off, and its shape ``(c, e)`` (``roll_shape``: :func:`roll_through`,
    a heel that never sinks back) so that it is at ``knee_opposite_strike`` when the other foot strikes.
    ``θ`` stays between ``lowest`` (less for a short step, as the script scales it) and
    ``toe_off_pitch``; where no pitch reaches a knee, the bound nearer to it. The hips between the
    frames: cubic Hermite, Catmull-Rom tangents (:func:`humanoid.interp.hermite`)."""
    o = knees.opts
    out = {}
    for side, tr in tracks.items():
        if not knees.rolls[side]:
            out[side] = tr
            continue
        idx = [i for i, _ in knees.rolls[side]]
        tm = np.array([np.nan if x is None else x for _, x in knees.rolls[side]])  # (the other foot's strikes)
        m = tr.model
        v = np.asarray(m.ankle_off, float) - np.asarray(m.mtp_off, float)
        mtp, heading = _mtp(tr, idx)
        sts = [tr.stances[i] for i in idx]
        ho, to = np.array([st.t_heel_off for st in sts]), np.array([st.t_off for st in sts])
        scale = np.minimum([st.roll_out for st in sts], 1.0)  # (the script's, for the stride)
        p_to = _pitch_or_bound(interp.hermite(t, hips[side], to, clamp=True), mtp, heading, v, m,
                               np.full(to.shape, o.knee_toe_off), tr.toe_off_pitch * scale)
        theta = np.clip(p_to, lowest * scale, tr.toe_off_pitch)
        tau = (tm - ho) / (to - ho)
        shape = np.array([st.roll_shape for st in sts], dtype=np.float64).reshape(-1, 2)
        ok = np.isfinite(tm) & (tau > 1e-6) & (tau < 1.0 - 1e-6)
        if ok.any():
            km = np.full(int(ok.sum()), max(o.knee_opposite_strike, o.min_knee_flexion))
            tk = tau[ok]
            p_m = _pitch_or_bound(interp.hermite(t, hips[side], tm[ok], clamp=True), mtp[ok], heading[ok], v, m, km,
                                  theta[ok] * (1.5 * tk**2 - 0.5 * tk**3))
            shape[ok] = roll_through(np.minimum(p_m / theta[ok], 1.0), tk)
        stances = list(tr.stances)
        for j, i in enumerate(idx):
            stances[i] = replace(sts[j], roll_out=float(theta[j] / tr.toe_off_pitch), roll_shape=(float(shape[j, 0]), float(shape[j, 1])))
        out[side] = replace(tr, stances=tuple(stances))
    return out
