"""Gait timeline and foot trajectories: where each foot is, at any time.

For each side the footprints of that side give a sequence of stances; between
two stances the foot swings. Within a stance the foot rolls heel to toe:

* heel strike → foot flat: the foot, pitched toe-up by ``heel_strike_pitch``,
  rotates down about the heel's sole point (which stays fixed on the ground);
* foot flat → heel off: the foot lies flat on its footprint;
* heel off → toe off: the rear foot rotates heel-up about the
  metatarsophalangeal (ball) joint while the toe segment stays flat on the
  ground, so the toe joint bends (dorsiflexion) by the same angle; by
  ``θ (c τ² + e τ³ + (1 − c − e) τ⁴)``, scripted ``(c, e) = (1.5, −0.5)``, or
  fitted to the body (``Stance.roll_shape``, :mod:`generators.walk.heel_rise`).

Phase times follow normal gait (REFERENCE §4): foot flat at 8 % of the cycle
and heel off at 40 %, toe off at 60 %, i.e. at 13 % and 67 % of the stance.
The first stance of each side starts flat (the walk starts standing), the last
ends flat (it ends standing).

The swing carries the ankle from its toe-off pose to the next heel-strike pose
on a quintic Hermite path whose end velocities match the rolling stance motion
(so the ankle path is C¹ across phase changes), shaped by two bumps: an early
one (peak at 30 % of the swing: the heel rises behind the body as the knee
flexes) and a mid-swing one (peak at 5/9: how low the foot passes under the
body). The foot's pitch passes through level at mid-swing; leaving the
roll still turning heel-up, it comes to rest ``_TOE_ROOM`` inside the toes'
range rather than overshoot it (the toes, still flat, bend with it). Over a level swing
the foot then hangs toe-down behind that path, by ``_SWING_PITCH`` at most (a τ³(1 − τ)⁴
bump: zero value, slope and curvature at both ends, its peak at 3/7 of the swing), as a
foot does that follows its shank (the swing ankle near neutral; levelled at mid-swing, the
foot dorsiflexed the ankle by 27°, against its 30° limit, where people hold it within ±10°),
and the toes are held up by ``_SWING_TOES`` (CMU 07_01: 11–16° through the swing). The two heights,
``lift[k] = (early, mid)`` (metres, either sign), are chosen per swing by the
walking generator for the peak knee flexion and the toe clearance.

Everything is a pure function of time, vectorised over the query times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from humanoid import compiled, quat
from humanoid.geometry import support_polygon
from humanoid.skeleton import Skeleton

__all__ = ["FootModel", "Stance", "FootTrack", "foot_model", "FootPose", "lift_bumps", "side_bump", "place_outline", "foot_yaw"]

FOOT_FLAT_AT = 0.08 / 0.60  # of the stance
#: after toe off the foot rolls on heel-up a little while its toes, still flat, leave the ground:
#: it comes to rest this far inside the toes' range (their joint bends with it)
_TOE_ROOM = math.radians(2.0)
_STEP_UP = 0.02  # metres: a height change above this is a stair, not uneven ground
_SWING_PITCH = math.radians(20.0)  # a level swing's foot hangs toe-down by this much more, at most (module docstring) ...
_SWING_PITCH_BUMP = (3, 4)  # ... as τ^3 (1 − τ)^4, its peak at 3/7 of the swing
_SWING_TOES = math.radians(12.0)  # the toes held up through a level swing (from 10 % to 35 % of it, down by 97 %)
HEEL_OFF_AT = 0.40 / 0.60
# Lift bumps τᵃ(1−τ)ᵇ, normalised to peak at 1, with zero height, slope and curvature at both ends:
# the early one peaks at τ = 0.3, the mid-swing one at τ = 5/9 (the foot track's kernel takes these exponents).
_BUMPS = ((3, 7), (5, 4))


def _smooth5(x):
    """``10 x³ − 15 x⁴ + 6 x⁵`` of ``x`` clipped to [0, 1]: 0 to 1 with zero slope and curvature at both ends
    (the kernels' ``_smooth5`` of a clipped ``x``; theirs are the kernel tiers' own)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)


def _bump(tau, a: int, b: int):
    peak = a / (a + b)
    return tau**a * (1 - tau) ** b / (peak**a * (1 - peak) ** b)


_BUMP_SCALE = np.array([1.0 / ((a / (a + b)) ** a * (b / (a + b)) ** b) for a, b in _BUMPS])  # (the kernel's: 1 / the peak)


def lift_bumps(tau) -> np.ndarray:
    """The early and mid-swing lift shapes at swing phases ``tau``, ``(2, ...)``: the ankle
    rises by ``lift[k] @ lift_bumps(tau)`` over swing ``k``."""
    return np.stack([_bump(tau, a, b) for a, b in _BUMPS])


def side_bump(tau) -> np.ndarray:
    """The shape of a swing's sideways bow: ``64 τ³ (1 − τ)³``, 1 at mid-swing, with zero value,
    slope and curvature at both ends (the ankle's path stays C² into the stances)."""
    tau = np.asarray(tau, dtype=np.float64)
    return 64.0 * (tau * (1.0 - tau)) ** 3


def sole_shadow(model: FootModel, pose: "FootPose") -> np.ndarray:
    """The sole outline's sites seen from above for the foot at ``pose``: ``(..., K, 2)``
    ``(x, z)``, in the outline's order (the rear foot turned by ``foot_rot`` about the ankle,
    the toe's sites also by ``toe_rot`` about the ball), as the clip will place them: a foot
    pitched at toe off or heel strike covers less and lies further back than the flat foot
    under its ankle."""
    ankle, rot, toe = pose.ankle_pos, pose.foot_rot, pose.toe_rot
    rel = model.outline_sites - model.ankle_off  # (K, 3) from the ankle, at rest
    ball = model.mtp_off - model.ankle_off
    on_toe = model.outline_on_toe
    rel = np.broadcast_to(rel, (*ankle.shape[:-1], *rel.shape)).copy()
    if on_toe.any():
        rel[..., on_toe, :] = ball + quat.rotate(toe[..., None, :], model.outline_sites[on_toe] - model.mtp_off)
    world = ankle[..., None, :] + quat.rotate(rot[..., None, :], rel)
    return world[..., [0, 2]]


def place_outline(outline, anchor_xz, heading) -> np.ndarray:
    """A sole outline ``(..., K, 2)`` (``FootModel.outline``: ``(x, z)`` about the anchor, heading 0)
    on anchors ``(..., 2)`` at headings ``(...)``: ``(..., K, 2)`` (heading h turns +Z towards +X:
    x' = x cos h + z sin h, z' = z cos h − x sin h)."""
    outline, heading = np.asarray(outline, dtype=np.float64), np.asarray(heading, dtype=np.float64)
    c, s = np.cos(heading)[..., None], np.sin(heading)[..., None]
    x, z = outline[..., 0], outline[..., 1]
    return np.stack((x * c + z * s, z * c - x * s), axis=-1) + np.asarray(anchor_xz, dtype=np.float64)[..., None, :]


def foot_yaw(foot_rot) -> np.ndarray:
    """The heading of feet turned by ``foot_rot (..., 4)``: where their +Z points, about +Y."""
    fwd = quat.rotate(foot_rot, np.array([0.0, 0.0, 1.0]))
    return np.arctan2(fwd[..., 0], fwd[..., 2])


def _ry(h) -> np.ndarray:
    h = np.asarray(h, dtype=np.float64)
    return np.stack((np.cos(h / 2), np.zeros_like(h), np.sin(h / 2), np.zeros_like(h)), axis=-1)


def _rx(a) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    return np.stack((np.cos(a / 2), np.sin(a / 2), np.zeros_like(a), np.zeros_like(a)), axis=-1)


@dataclass(frozen=True, eq=False)
class FootModel:
    """One foot of a rig, measured at rest relative to its footprint anchor.

    The anchor is the ground point under the ankle joint centre when the foot
    is flat; offsets are in the foot's frame (heading 0 = the rig's rest).
    """

    side: str
    hip: int
    knee: int
    ankle: int
    mtp: int
    ankle_off: np.ndarray
    heel_off: np.ndarray
    mtp_off: np.ndarray
    sole_sites: tuple  # Site objects of this foot
    heel_site: str
    heel_line: tuple  # names of the sole sites on the heel's transverse contact line
    thigh: float
    shank: float
    outline: np.ndarray  # (K, 2): the sole's convex outline (x, z) about the anchor, heading 0, in order
    #: the outline's sole sites (names, in its order), about the anchor at rest (K, 3), and which ride the toe
    outline_names: tuple = ()
    outline_sites: np.ndarray | None = None
    outline_on_toe: np.ndarray | None = None
    toe_dorsiflexion: float = np.radians(70.0)  # the rig's toe (MTP) joint: how far it bends up

    @property
    def leg_length(self) -> float:
        return self.thigh + self.shank


def foot_model(skeleton: Skeleton, side: str) -> FootModel:
    """Measure a foot of an H-Anim rig (``l_`` / ``r_`` joints and sole sites)."""
    p = {"left": "l_", "right": "r_"}[side]
    hip, knee, ankle = (skeleton.index(p + n) for n in ("hip", "knee", "talocrural"))
    mtp = skeleton.index(p + "metatarsophalangeal")
    _, world_pos = skeleton.rest_pose()
    foot_joints = set(skeleton.subtree(ankle).tolist())
    soles = tuple(s for s in skeleton.sites_of("sole") if s.joint in foot_joints)
    if not soles:
        raise ValueError(f"rig {skeleton.name!r} has no sole sites on the {side} foot")
    world_rot, _ = skeleton.rest_pose()
    sole_world = skeleton.site_positions(world_rot, world_pos, soles)
    anchor = np.array([world_pos[ankle, 0], sole_world[:, 1].min(), world_pos[ankle, 2]])
    heel = [s for s in soles if s.name.endswith("heel")] or [s for s in soles if "heel" in s.name]
    if not heel:
        raise ValueError(f"rig {skeleton.name!r}: no heel sole site on the {side} foot")
    heel_world = skeleton.site_positions(world_rot, world_pos, heel[:1])[0]
    outline = support_polygon((sole_world - anchor)[:, [0, 2]])
    members = [int(np.argmin(np.linalg.norm((sole_world - anchor)[:, [0, 2]] - v, axis=-1))) for v in outline]
    toe_joints = set(skeleton.subtree(mtp).tolist())
    return FootModel(
        side=side,
        hip=hip,
        knee=knee,
        ankle=ankle,
        mtp=mtp,
        ankle_off=world_pos[ankle] - anchor,
        heel_off=heel_world - anchor,
        mtp_off=world_pos[mtp] - anchor,
        sole_sites=soles,
        heel_site=heel[0].name,
        heel_line=tuple(s.name for s, p in zip(soles, sole_world) if abs(p[2] - heel_world[2]) < 1e-3),
        thigh=float(np.linalg.norm(world_pos[knee] - world_pos[hip])),
        shank=float(np.linalg.norm(world_pos[ankle] - world_pos[knee])),
        outline=outline,
        outline_names=tuple(soles[k].name for k in members),
        outline_sites=(sole_world - anchor)[members],
        outline_on_toe=np.array([soles[k].joint in toe_joints for k in members]),
        toe_dorsiflexion=float(-skeleton.limits[mtp, 0, 0]),
    )


@dataclass(frozen=True)
class Stance:
    """A foot planted on one footprint from ``t_on`` (heel strike) to ``t_off`` (toe off)."""

    anchor: np.ndarray  # (3,) ground point under the ankle, world
    heading: float  # radians about +Y
    t_on: float
    t_off: float
    t_flat: float  # foot flat (== t_on for the first stance)
    t_heel_off: float  # (== t_off for the last stance)
    soft_off: bool = False  # the next footprint is a step up: leave it without rolling forward
    roll_in: float = 1.0  # heel-strike pitch scale: the stride that brought the foot here / a full stride
    roll_out: float = 1.0  # toe-off pitch scale: the stride that takes it away / a full stride
    #: the heel rise's shape ``(c, e)``: the pitch ``θ (c τ² + e τ³ + (1 − c − e) τ⁴)`` from heel off
    #: (τ = 0) to toe off (τ = 1), its rate at toe off ``θ (4 − 2c − e)`` per roll time (fitted to
    #: the body by :mod:`generators.walk.heel_rise`)
    roll_shape: tuple = (1.5, -0.5)


@dataclass(frozen=True)
class FootPose:
    """Evaluated foot motion: ankle position ``(T, 3)``, foot rotation ``(T, 4)``, toe joint rotation ``(T, 4)``."""

    ankle_pos: np.ndarray
    foot_rot: np.ndarray
    toe_rot: np.ndarray
    pitch: np.ndarray  # (T,) toe-up pitch of the rear foot, radians
    in_swing: np.ndarray  # (T,) bool
    swing_phase: np.ndarray  # (T,) 0..1 within the swing, NaN outside
    #: (T,) how much the swinging foot follows its shank (``FootTrack.hang``; 0 in stance), or None
    hang: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class FootTrack:
    """The whole motion of one foot: its stances and the swings between them."""

    model: FootModel
    stances: tuple[Stance, ...]
    lift: np.ndarray  # (n_stances - 1, 2): early and mid-swing lift of each swing, metres
    heel_strike_pitch: float = np.radians(18.0)
    toe_off_pitch: float = np.radians(55.0)
    #: (n_stances - 1, 2) or None: each swing's sideways bow (x, z), metres, at mid-swing; the
    #: ankle is moved by ``lateral[k] · side_bump(τ)`` (:mod:`generators.walk.swing_paths`)
    lateral: np.ndarray | None = None
    #: (n_stances - 1,) or None: how much each swing's foot hangs toe-down and follows its shank
    #: (0–1, only over level ground; the generator bounds that swing's ankle near neutral by as
    #: much): 1 for every swing by default (:meth:`hangs`), 0 where the generator finds the knee
    #: such a swing needs beyond its range
    hang: np.ndarray | None = None

    @classmethod
    def build(cls, model: FootModel, footprints, start: float, end: float, *, lift=(0.0, 0.0), stride=None, **kw) -> "FootTrack":
        """``footprints``: this side's ``(anchor (3,), heading, t_on, t_off[, flat_by[, heel_from]])`` in order.

        ``stride``: the plan's full stride (twice its step length); shorter strides, such as
        the first and last half steps, land and push off with proportionally less foot roll.
        """
        fps = list(footprints)
        stances = []
        for k, row in enumerate(fps):
            anchor, heading, t_on, t_off = row[:4]
            # optional 5th item: the latest foot flat may come (before the other foot lifts off);
            # 6th: the earliest the heel may rise (in the single support on this foot)
            flat_by = row[4] if len(row) > 4 and row[4] is not None else np.inf
            heel_from = row[5] if len(row) > 5 and row[5] is not None else -np.inf
            first, last = k == 0, k == len(fps) - 1
            t_on = start if first else t_on
            t_off = end if last else t_off
            dur = t_off - t_on
            if first and not last:
                # standing until the first push-off: heel off as late in the stance as a normal stance's last third
                typical = fps[1][3] - fps[1][2] if len(fps) > 1 else dur
                t_flat, t_ho = t_on, max(t_on, t_off - (1 - HEEL_OFF_AT) * min(typical, dur))
            else:
                t_flat = t_on + FOOT_FLAT_AT * dur if not first else t_on
                t_ho = t_off if last else min(max(t_on + HEEL_OFF_AT * dur, heel_from), t_off)
            if last and not first:
                typical = fps[-2][3] - fps[-2][2]
                t_flat = t_on + FOOT_FLAT_AT * typical
            if not first:
                t_flat = min(t_flat, max(flat_by, t_on + 1e-3))
            soft = (not last) and float(fps[k + 1][0][1]) - float(anchor[1]) > _STEP_UP

            def roll(other):
                if stride is None:
                    return 1.0
                d = math.hypot(float(other[0]) - float(anchor[0]), float(other[2]) - float(anchor[2]))
                return min(max(d / stride, 0.4), 1.0)

            roll_in = roll(fps[k - 1][0]) if k > 0 else 1.0
            roll_out = roll(fps[k + 1][0]) if not last else 1.0
            stances.append(
                Stance(np.asarray(anchor, float), float(heading), float(t_on), float(t_off), float(t_flat), float(t_ho), soft, roll_in, roll_out)
            )
        lifts = np.broadcast_to(np.asarray(lift, float), (max(len(stances) - 1, 0), 2)).copy()
        return cls(model, tuple(stances), lifts, **kw)

    def hangs(self) -> np.ndarray:
        """Each swing's :attr:`hang`, 1 by default (the walking generator sets 0 for the swings whose
        hanging foot would need a knee beyond ``generate._HANG_KNEE``: e.g. the first, which leaves
        a standing foot nearly flat: held to a neutral ankle, its knee rose to 117°)."""
        n = max(len(self.stances) - 1, 0)
        if self.hang is not None:
            return np.asarray(self.hang, dtype=np.float64)
        return np.ones(n)

    def with_hang(self, hang) -> "FootTrack":
        return replace(self, hang=np.broadcast_to(np.asarray(hang, float), (max(len(self.stances) - 1, 0),)).copy())

    def with_lift(self, lift) -> "FootTrack":
        return replace(self, lift=np.broadcast_to(np.asarray(lift, float), self.lift.shape).copy())

    def relift(self, pose: "FootPose", t, lift) -> tuple["FootTrack", "FootPose"]:
        """This track with other swing lifts, and its pose at times ``t`` from ``pose`` (this
        track's, at the same times) without evaluating it again: a lift only raises the
        ankle by ``lift[k] @ lift_bumps(τ)`` over swing ``k``, the foot's rotation unchanged."""
        new = self.with_lift(lift)
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        sw = pose.in_swing
        k = np.searchsorted(np.array([s.t_on for s in self.stances]), t[sw], side="right") - 1
        d = np.sum((new.lift - self.lift)[k].T * lift_bumps(pose.swing_phase[sw]), axis=0)
        ankle = pose.ankle_pos.copy()
        ankle[sw, 1] += d
        return new, replace(pose, ankle_pos=ankle)

    # ------------------------------------------------------------------ stance geometry
    def _table(self) -> dict:
        """The stances as arrays (one entry per stance), for evaluation without a loop over steps."""
        st = self.stances
        return {
            "anchor": np.array([s.anchor for s in st]),
            "heading": np.array([s.heading for s in st]),
            "on": np.array([s.t_on for s in st]),
            "off": np.array([s.t_off for s in st]),
            "flat": np.array([s.t_flat for s in st]),
            "ho": np.array([s.t_heel_off for s in st]),
            "soft": np.array([s.soft_off for s in st]),
            "roll_in": np.array([s.roll_in for s in st]),
            "roll_out": np.array([s.roll_out for s in st]),
            "roll_shape": np.array([s.roll_shape for s in st], dtype=np.float64).reshape(-1, 2),
        }

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, t) -> FootPose:
        """The foot at times ``t``: one pass over the frames (:func:`generators.walk.kernels.foot_track`,
        or its numpy twin for short clips: :func:`humanoid.compiled.pick`; the tests hold its
        numpy definition)."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        tb, m = self._table(), self.model
        pos, pitch, heading, toe_pitch, phase, in_swing = compiled.pick("generators.walk.kernels", t.size).foot_track(
            t, tb["anchor"], tb["heading"], tb["on"], tb["off"], tb["flat"], tb["ho"], tb["soft"], tb["roll_in"],
            tb["roll_out"], self.lift, _BUMP_SCALE, _BUMPS, m.ankle_off, m.heel_off, m.mtp_off, self.heel_strike_pitch,
            self.toe_off_pitch, _STEP_UP, roll_shape=tb["roll_shape"], lowest_pitch=_TOE_ROOM - m.toe_dorsiflexion,
        )
        hang = np.zeros(t.size)
        sw = np.flatnonzero(in_swing)
        k = np.searchsorted(tb["on"], t[sw], side="right") - 1  # each swing frame's swing
        level = np.abs(tb["anchor"][k + 1, 1] - tb["anchor"][k, 1]) <= _STEP_UP
        if level.any():  # a level swing's foot hanging toe-down, its toes held up (module docstring)
            fl, tau = sw[level], phase[sw[level]]
            hang[fl] = self.hangs()[k[level]]
            down = hang[fl] * _SWING_PITCH * _bump(tau, *_SWING_PITCH_BUMP)
            pitch[fl] -= down
            toe_pitch[fl] += _SWING_TOES * _smooth5((tau - 0.1) / 0.25) * (1.0 - _smooth5((tau - 0.75) / 0.22)) - down
        if self.lateral is not None:  # the swings' sideways bows (zero value, slope and curvature at both ends)
            pos[np.ix_(sw, [0, 2])] += self.lateral[k] * side_bump(phase[sw])[:, None]
        foot_rot = quat.mul(_ry(heading), _rx(-pitch))
        toe_rot = _rx(pitch - toe_pitch)  # local rotation of the toe joint relative to the rear foot
        return FootPose(pos, foot_rot, toe_rot, pitch, in_swing, phase, hang)

    # ------------------------------------------------------------------ contacts
    def contact(self, t) -> dict[str, np.ndarray]:
        """Planned contact of each sole site at times ``t``: ``{site name: bool (T,)}``."""
        t = np.asarray(t, dtype=np.float64)
        sts = self.stances
        lo = np.array([-np.inf] + [st.t_on for st in sts[1:]])
        hi = np.array([st.t_off for st in sts[:-1]] + [np.inf])
        flat_on = np.array([lo[0]] + [st.t_flat for st in sts[1:]])
        heel_off = np.array([st.t_heel_off for st in sts[:-1]] + [hi[-1]])
        heel = _within(t, lo, heel_off)  # the heel line (back and sides): heel strike → heel off
        fore = _within(t, flat_on, hi)  # balls and toes: foot flat → toe off
        return {s.name: (heel if s.name in self.model.heel_line else fore) for s in self.model.sole_sites}

    def swing_intervals(self) -> list[tuple[float, float]]:
        return [(a.t_off, b.t_on) for a, b in zip(self.stances[:-1], self.stances[1:])]


def _within(t, lo, hi) -> np.ndarray:
    """Whether each ``t`` lies in one of the closed intervals ``[lo_k, hi_k]`` (in order,
    disjoint: a foot's stances follow each other)."""
    k = np.searchsorted(lo, t, side="right") - 1
    return (k >= 0) & (t <= hi[np.maximum(k, 0)])
