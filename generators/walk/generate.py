"""The footprint-driven walking generator.

Data flow (see ARCHITECTURE.md)::

    footprints ─► foot tracks (gait.py: stance roll, swing arcs, contact schedule)
               ─► ZMP reference inside the support polygons ─► CoM by preview control (com_plan.py)
               ─► upper body (pelvis turn and tilt, spine, arms, head) from style signals:
                  posed at the keys (every few frames and at every gait event), squad-sampled
               ─► pelvis path (CoM minus the body's CoM offset; height just under the legs' reach with
                  the knees bent as planned: heel_rise.KneeTargets), and the trailing heels' rises
                  fitted to it (heel_rise.fit_rolls: the knee's flexion when the other foot strikes
                  and at toe off), in turn, twice
               ─► legs by analytic IK on every frame (planted feet hold exactly; a steady swing's
                  ankle held near neutral under its hanging foot, the others inside their limit:
                  _ankle_limit), swing lifts tuned for knee flexion and toe clearance (a swing
                  whose hanging foot needs a knee beyond _HANG_KNEE swings as before, and the
                  swings are kept clear of the planted foot again)
               ─► dynamics filter: the multi-body ZMP's error is fed back through preview
                  control into the pelvis path, and the legs are solved again (six passes or
                  more: generators.walk.dynamics_filter).

Only the legs change from pass to pass, so a pass costs one compiled kernel per leg and the
upper body's share of the ZMP comes from moments measured once (:class:`_LegModel`).
The result is a :class:`WalkResult`: the clip, its keys, the planned contact schedule;
:meth:`WalkResult.keys_only_errors` measures how far the keys alone are from the clip.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from humanoid import compiled, hanim, interp, quat
from humanoid.balance import G as _G_EARTH  # (m/s²: the gravity the walk's times and accelerations below are for)
from humanoid.contacts import ContactSchedule
from humanoid.limits import check_clip
from humanoid.motion import Clip, frame_times
from humanoid.result import Keys, Result
from humanoid.skeleton import Skeleton

from .com_plan import preview_control, zmp_reference
from .dynamics_filter import run_filter
from .heel_rise import KneeTargets, fit_rolls
from .swing_paths import clear_swings, turn_bows
from .tracks import FootTrack, foot_model, foot_yaw, place_outline
from .upper_body import upper_body_keys, upper_body_signals

__all__ = ["FPS_RANGE", "STATURE_RANGE", "WalkOptions", "WalkDetail", "generate_walk", "keys_only_errors", "walk_ground", "walk_norms", "debug_geometry"]

_DEG = np.pi / 180.0
_KERNELS = "generators.walk.kernels"  # the walk's own loops: compiled, or their numpy twin (humanoid.compiled.pick)
_PELVIS_ACC = 3.0  # m/s²: the pelvis's largest vertical deceleration over a stance leg
_PELVIS_RISE = 2.5  # m/s²: the gentler erosion that bounds its dips' upward acceleration (to 3·2.5/(3−2.5) = 15 m/s²)
_PELVIS_BLUR = 0.1  # s: the last smoothing of the pelvis height
_ROLL_SPARE = 14.0 * _DEG  # over a fitted roll the pelvis is planned for a knee this much less bent than its target
# (heel_rise.py; at least min_knee_flexion): with less, the other knee's loading response bent 25–35° and the
# envelope's fastest corners lost their balance
_REACH_MARGIN = 0.0005  # m: the pelvis stays this far under the legs' reach (near straight, 1 mm is ~3° of knee)
#: Frames per second the walk is made and checked at: film's 24 to high-speed 240 (below 24
#: a heel strike falls between frames; above 240 nothing is gained).
FPS_RANGE = (24.0, 240.0)
#: Statures (m) of the rigs the walk is for: adults, the shortest to the tallest (the rigs are
#: adult bodies, with adult proportions and de Leva's adult segment masses: a child is not a
#: scaled adult); the gait scales with the leg by dynamic similarity.
STATURE_RANGE = (1.4, 2.2)
_REF_STATURE = 1.75  # m: the body the options' lengths are for


def _check_walk_rate(fps: float, g: float) -> None:
    """The frame rate in the walk's own time within :data:`FPS_RANGE`: a walk under gravity ``g``
    is an Earth walk slowed by ``√(g_Earth / g)`` (:func:`_time_scale`), so ``fps`` frames per
    second sample it as ``fps · √(g_Earth / g)`` would an Earth walk (under the Moon's gravity,
    60 fps are 148 of an Earth walk's; 240 fps, 590, were not measured to keep the balance)."""
    lo, hi = FPS_RANGE
    rate = fps * _time_scale(g)
    if not lo * (1 - 1e-9) <= rate <= hi * (1 + 1e-9):
        a, b = max(lo, lo / _time_scale(g)), min(hi, hi / _time_scale(g))
        raise ValueError(f"fps {fps:g} at gravity {g:g} m/s² samples the walk as {rate:.0f} fps would an Earth walk "
                         f"(it is {_time_scale(g):.3g} × slower); the envelope is {lo:g}–{hi:g} of those: at "
                         f"{g:g} m/s² the frame rate must be {a:.4g}–{b:.4g} fps")


def _time_scale(g: float) -> float:
    """How much slower a walk is under gravity ``g`` than on Earth: by dynamic similarity (equal
    Froude numbers) times scale by ``√(g_Earth / g)`` and accelerations by ``g / g_Earth``, so that
    a Moon walk is an Earth walk in slow motion, balanced the same way (REFERENCE §4). Every time
    constant of the walk (the servo's preview, the ZMP plan's and signals' easing, smoothing) and
    every acceleration bound is scaled by it."""
    return float(np.sqrt(_G_EARTH / g))
_ANKLE_MARGIN = 1.0 * np.pi / 180.0  # the swing ankle stays this far inside its dorsiflexion limit
_ANKLE_SOFT = 2.0 * np.pi / 180.0  # ... reaching it over this much (a C¹ bound)
_SWING_ANKLE = 7.0 * np.pi / 180.0  # the most a steady swing's ankle dorsiflexes (normal: within ±10° of neutral) ...
_SWING_ANKLE_BY = 0.3  # ... tightened from the joint's limit at toe off by this phase of the swing
_HANG_KNEE = 68.0 * np.pi / 180.0  # a swing whose hanging foot would need a knee beyond this swings as before (the hard limit: 70)


@dataclass(frozen=True)
class WalkOptions:
    """Style and numerics of the generated walk (angles in radians)."""

    fps: float = 60.0
    key_interval: int = 4  # a key every this many frames, plus one at every gait event
    knee_peak_swing: float = 58.0 * _DEG
    min_toe_clearance: float = 0.012  # (these two for a 1.75 m body, scaled with the rig's stature)
    target_toe_clearance: float = 0.018  # where the foot passes under the body (normal 1.1–1.9 cm at the shoe)
    min_knee_flexion: float = 5.0 * _DEG  # knees never lock straight
    heel_strike_pitch: float = 18.0 * _DEG
    toe_off_pitch: float = 62.0 * _DEG  # push-off: the most the foot pitches heel-up at toe off (the rig's toes bend 70°)
    min_toe_off_pitch: float = 40.0 * _DEG  # ... and the least (normal toe dorsiflexion at toe off 40–60°)
    knee_opposite_strike: float = 12.0 * _DEG  # the trailing knee when the other foot strikes (normal ≈ 12°) ...
    knee_toe_off: float = 36.0 * _DEG  # ... and at toe off (normal 35–45°): the heel rises to fit (heel_rise.py)
    pelvis_rotation: float = 4.0 * _DEG
    pelvis_obliquity: float = 4.0 * _DEG
    bounce: float = 1.0  # × the pelvis's rise and fall from step to step (style.py: 0.5–1.5; only ever lowered)
    # the upper body (generators/walk/upper_body.py says what each does, and on what sources)
    thorax_rotation: float = 4.25 * _DEG  # the thorax's transverse rotation ±, against the pelvis's ±pelvis_rotation
    thorax_phase: float = 145.0 * _DEG  # ... lagging the pelvis by this at 1.3 m/s (0 in phase, 180° a mirror) ...
    thorax_phase_per_speed: float = 90.0 * _DEG  # ... and by this much more per m/s faster (per m/s)
    trunk_lean: float = 3.0 * _DEG
    trunk_pitch_swing: float = 2.0 * _DEG  # the trunk's pitch ± twice per stride ...
    trunk_pitch_phase: float = 315.0 * _DEG  # ... most forward at this phase of the step (0, 360: heel strike)
    arm_swing: float = 22.0 * _DEG  # shoulder flexion ± at 1.3 m/s (normal 35–50 peak to peak, CMU 07_01 46) ...
    arm_swing_speed_exponent: float = 0.5  # ... times (speed / 1.3 m/s) to this power
    arm_abduction: float = 6.0 * _DEG
    elbow_flexion: float = 20.0 * _DEG
    elbow_swing: float = 12.0 * _DEG  # the elbow bends by this more in the forward swing (less in the back)
    finger_curl: float = 15.0 * _DEG
    head_follow: float = 0.2  # the share of the trunk's own rotation the head keeps (0: level and facing the heading)
    head_nod: float = 1.0 * _DEG  # the head's nod ± twice per stride (nose down positive) ...
    head_nod_phase: float = 185.0 * _DEG  # ... most nose-down at this phase of the step (0, 360: heel strike)
    settle: float = 1.0  # at least this many seconds of standing after the last footfall
    dynamics_passes: int = 6  # the dynamics filter's passes, and more (up to dynamics_max_passes) while
    dynamics_tolerance: float = 0.015  # m: the multi-body ZMP is further than this from the model's
    dynamics_max_passes: int = 20
    preview: float = 1.6
    zmp_heel: float = 0.15  # the reference ZMP enters a foot this fraction of its length from the heel ...
    zmp_forefoot: float = 0.82  # ... and leaves it from here, between the balls and the toe tip

    def __post_init__(self):
        lo, hi = FPS_RANGE
        if not (np.isfinite(self.fps) and lo <= self.fps <= hi):
            raise ValueError(f"fps is {self.fps:g}; a walk is made at {lo:g}–{hi:g} frames per second")
        if int(self.key_interval) < 1:
            raise ValueError(f"key_interval must be >= 1 frame, got {self.key_interval}")


@dataclass(frozen=True, eq=False)
class WalkDetail:
    """What a walk's :class:`~humanoid.result.Result` carries of the walk itself (``result.detail``)."""

    plan: object  # the FootstepPlan walked
    tracks: dict  # side -> FootTrack: where each foot is at any time
    zmp_reference: np.ndarray  # (T, 2) x, z: the planned ZMP on the clip's frames
    ground_heights: dict  # sole site name -> (T,) ground height under its planned contact


def keys_only_errors(result) -> dict:
    """How far the keys alone (squad / Hermite, as a keys-only file holds them, no contact
    pass) are from a walk's clip: the worst ankle of a planted foot and the worst pelvis
    position, metres. Measured on demand (it samples the keys again)."""
    clip, detail = result.clip, result.detail
    t = clip.times
    poses = {s: tr.evaluate(t) for s, tr in detail.tracks.items()}
    return _keys_only_errors(_Body(clip.skeleton), t, result.keys.rotations, result.keys.root, clip.root_translation, poses)


# ---------------------------------------------------------------------- helpers
def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _eased_events(t, events):
    """C¹ signal through ``(time, value)`` events, cosine-eased between them (zero slope at each event)."""
    ev = sorted(events, key=lambda e: e[0])
    et = np.array([e[0] for e in ev])
    ev_v = np.array([e[1] for e in ev])
    keep = np.concatenate(([True], np.diff(et) > 1e-6))
    et, ev_v = et[keep], ev_v[keep]
    i = np.clip(np.searchsorted(et, t, side="right") - 1, 0, et.size - 2)
    u = np.clip((t - et[i]) / (et[i + 1] - et[i]), 0.0, 1.0)
    w = 0.5 - 0.5 * np.cos(np.pi * u)
    return ev_v[i] + (ev_v[i + 1] - ev_v[i]) * w


def _gaussian(y, sigma_frames: float):
    """Gaussian smoothing along the frames, ends held: scipy's ``gaussian_filter1d(y, σ, axis=0,
    mode="nearest")`` (its taps, its symmetric sums), without importing scipy for it."""
    from .kernels_numpy import gaussian_weights

    w = gaussian_weights(sigma_frames)
    r = w.size // 2
    y = np.asarray(y, dtype=np.float64)
    n = y.shape[0]
    p = np.concatenate((np.repeat(y[:1], r, axis=0), y, np.repeat(y[-1:], r, axis=0)))
    out = w[r] * y
    for k in range(1, r + 1):  # (the taps: a few dozen)
        out = out + w[r + k] * (p[r - k:r - k + n] + p[r + k:r + k + n])
    return out


@dataclass(frozen=True)
class _Rows:
    side: tuple
    anchor: np.ndarray  # (N, 3)
    heading: np.ndarray  # (N,)
    t_on: np.ndarray
    t_off: np.ndarray


def _rows(plan) -> _Rows:
    fps_ = list(plan.footprints)
    return _Rows(
        side=tuple(f.side for f in fps_),
        anchor=np.array([[f.position[0], f.height, f.position[1]] for f in fps_], dtype=np.float64),
        heading=np.array([f.heading for f in fps_], dtype=np.float64),
        t_on=np.array([f.time for f in fps_], dtype=np.float64),
        t_off=np.array([f.time + f.duration for f in fps_], dtype=np.float64),
    )


class _Body:
    """Joint indices and rest geometry the generator needs, measured once from the rig."""

    def __init__(self, skel: Skeleton):
        self.skel = skel
        ix = skel.index
        self.root = 0
        self.sacro = ix("sacroiliac")
        self.feet = {s: foot_model(skel, s) for s in ("left", "right")}
        self.spine_twist = [ix(n) for n in hanim.SPINE_TWIST if n in skel]
        self.lean = [ix(n) for n in hanim.SPINE_LEAN if n in skel]
        self.head = ix("skullbase")
        self.shoulder = {s: ix(hanim.prefix(s) + "shoulder") for s in hanim.SIDES}
        self.elbow = {s: ix(hanim.prefix(s) + "elbow") for s in hanim.SIDES}
        self.fingers = {s: hanim.curling_joints(skel.names, s) for s in hanim.SIDES}
        world_rot, world_pos = skel.rest_pose()
        self.rest_world_pos = world_pos
        # each leg as the subtree of its hip, parents first: joints, parent slots (-1: the
        # pelvis), the slots of hip, knee, ankle and toes, and the pelvis joint
        self.leg_tree = {}
        for side, m in self.feet.items():
            joints = skel.subtree(m.hip)
            slot = {int(j): k for k, j in enumerate(joints)}
            base = int(skel.parents[m.hip])
            slots = np.array([-1 if skel.parents[j] == base else slot[int(skel.parents[j])] for j in joints])
            self.leg_tree[side] = (joints, slots, [slot[j] for j in (m.hip, m.knee, m.ankle, m.mtp)], base)
        # the upper body's weighing segments (everything but the legs) and the legs' bases,
        # with the chains that carry them from the root: the joints, parents first (the root's
        # own slot is -1, under an identity base at the origin), their parents' slots, offsets
        in_legs = np.zeros(skel.num_joints, dtype=bool)
        for joints, *_ in self.leg_tree.values():
            in_legs[joints] = True
        self.upper_massive = np.flatnonzero(~in_legs & (np.asarray(skel.mass) > 0))
        need = np.zeros(skel.num_joints, dtype=bool)
        for j in [*self.upper_massive, *(v[3] for v in self.leg_tree.values()), 0]:
            for c in skel.chain(int(j)):
                need[c] = True
        chain = np.flatnonzero(need)
        at = {int(j): k for k, j in enumerate(chain)}
        offsets = np.asarray(skel.rest_translation, dtype=np.float64)[chain].copy()
        offsets[0] = 0.0  # (the root joint sits at the root translation itself)
        self.upper_chain = (chain, np.array([-1 if j == 0 else at[int(skel.parents[j])] for j in chain]), offsets, at)
        self.hip_off = {s: world_pos[m.hip] - world_pos[self.sacro] for s, m in self.feet.items()}
        self.sacro_off = world_pos[self.sacro] - world_pos[0]
        self.rest_com = skel.center_of_mass(world_rot, world_pos)
        soles = skel.site_positions(world_rot, world_pos, self.feet["left"].sole_sites)
        self.foot_length = float(np.ptp(soles[:, 2]))
        self.foot_width = float(np.ptp(soles[:, 0]))
        # per foot, at rest: the ball joint from the ankle, the heel-line points from the ankle
        # and the forefoot points from the ball joint (the swing clearance is measured on them)
        self.mtp_from_ankle, self.heel_points, self.fore_points = {}, {}, {}
        for side, m in self.feet.items():
            pts = skel.site_positions(world_rot, world_pos, m.sole_sites)
            on_heel = np.array([s.name in m.heel_line for s in m.sole_sites])
            self.mtp_from_ankle[side] = world_pos[m.mtp] - world_pos[m.ankle]
            self.heel_points[side] = pts[on_heel] - world_pos[m.ankle]
            self.fore_points[side] = pts[~on_heel] - world_pos[m.mtp]


# ---------------------------------------------------------------------- the generator
def generate_walk(plan, skeleton: Skeleton, options: WalkOptions | None = None) -> Result:
    """Generate a walk over a footstep plan.

    Parameters
    ----------
    plan : FootstepPlan
        Footprints (``side``, ``position`` (x, z), ``heading`` radians, ``height``,
        ``time``, ``duration`` all filled in) and gait parameters (``gravity``,
        ``step_length``).
    skeleton : Skeleton
        An H-Anim rig with sole sites (``rigs.load("default")``).
    options : WalkOptions, optional

    Returns
    -------
    Result
        The clip, its keys (squad rotations and the root's path, every ``key_interval``
        frames and at every gait event), the planned contacts of the sole sites, the ground,
        the gait norms it is judged by, and :class:`WalkDetail` (``result.detail``).
    """
    opts = options or WalkOptions()
    stature, (lo, hi) = skeleton.stature(), STATURE_RANGE
    if not lo <= stature <= hi:
        raise ValueError(f"the rig {skeleton.name!r} stands {stature:.3f} m tall; a walk is made for statures of "
                         f"{lo:g}–{hi:g} m")
    _check_soles(plan, skeleton)
    # (the toes' clearances are for the reference body: they grow with a taller one, but not
    # below it: the floor's unevenness the toes must clear does not shrink with the walker)
    size = max(1.0, stature / _REF_STATURE)
    opts = replace(opts, min_toe_clearance=opts.min_toe_clearance * size, target_toe_clearance=opts.target_toe_clearance * size)
    body = _Body(skeleton)
    rows = _rows(plan)
    g, fps = float(plan.params.gravity), float(opts.fps)
    settle = opts.settle * _time_scale(g)
    start, last_on = float(rows.t_on[0]), float(max(rows.t_on[-1], rows.t_on[-2]))
    end = max(float(getattr(plan, "end_time", last_on + settle)), last_on + settle)
    _check_walk_rate(fps, g)
    check_clip("the walk", end - start, fps, skeleton.num_joints)
    # The trailing heels rise as the planned body needs (heel_rise.py). Where the dynamics filter
    # then cannot bring the multi-body ZMP within its tolerance (at corners of the envelope: the
    # fastest gaits of the tallest and shortest walkers, 24 fps under a weak gravity) the walk is
    # made again with the scripted rise, and the better balanced of the two is kept.
    t = frame_times(start, end, fps)
    result, departure = _walk(plan, skeleton, opts, body, rows, t, (start, end), fit=True)
    if departure > opts.dynamics_tolerance:
        scripted, departure_scripted = _walk(plan, skeleton, opts, body, rows, t, (start, end), fit=False)
        if departure_scripted < departure:
            result = scripted
    return result


def _walk(plan, skeleton: Skeleton, opts: WalkOptions, body: "_Body", rows: "_Rows", t, span, *, fit: bool):
    """:func:`generate_walk` for a checked plan and the scaled options, at the frame times ``t`` over
    ``span = (start, end)``: with ``fit`` the trailing heels' rises fitted to the body (heel_rise.py),
    else scripted. Returns the result and the dynamics filter's best departure (m: how far its
    multi-body ZMP stayed from the model's)."""
    g = float(plan.params.gravity)
    ts = _time_scale(g)
    preview = opts.preview * ts
    fps = float(opts.fps)
    start, end = span
    T = t.size

    tracks = {}
    for side in ("left", "right"):
        idx = [i for i, s in enumerate(rows.side) if s == side]
        tracks[side] = FootTrack.build(
            body.feet[side],
            [(rows.anchor[i], rows.heading[i], rows.t_on[i], rows.t_off[i], _flat_by(rows, i), _heel_from(rows, i))
             for i in idx],
            start,
            end,
            stride=2.0 * float(plan.params.step_length),
            heel_strike_pitch=opts.heel_strike_pitch,
            toe_off_pitch=opts.toe_off_pitch,
        )

    tracks = turn_bows(tracks)  # (swings along the turn; around the planted foot once the legs are solved)
    terrain = walk_ground(plan, skeleton)
    contacts, ground = _contact_schedule(tracks, rows, t)
    support_height = _support_height(contacts, ground)
    z_c = float(body.rest_com[1] - rows.anchor[:2, 1].mean()) - 0.02
    p_ref_frames, supports = _zmp_plan(rows, body, tracks, t, start, end, opts, ts)
    # The servo runs from a standing lead-in before the clip starts, so that it can anticipate
    # the first weight shift (it previews the reference 1.6 s ahead): the first frame is a
    # standing pose already swaying gently towards the first stance foot.
    dt_pc = 0.01
    tp = np.arange(start - preview, end + preview + dt_pc / 2, dt_pc)
    p_ref_pc = zmp_reference(tp, supports)
    c_pc, cd_pc, cdd_pc, _ = preview_control(p_ref_pc, dt_pc, z_c, g, preview=preview, frames=T)
    com_xz, com_acc = _cart_path(tp, c_pc, cd_pc, cdd_pc, t)
    p_model = com_xz - (z_c / g) * com_acc  # (the cart-table ZMP of that path)

    poses = {s: tracks[s].evaluate(t) for s in tracks}
    signals = _signals(rows, tracks, poses, t, plan, com_xz, fps, g, opts)
    knees = KneeTargets(tracks, opts, fit=fit)
    signals["_knees"] = {s: knees.at(s, t, spare=_ROLL_SPARE) for s in tracks}

    com_offset = np.broadcast_to((body.rest_com - body.rest_world_pos[0])[[0, 2]], (T, 2))
    root_xz = com_xz - com_offset
    diagnostics: dict = {}
    # The upper body follows from the style signals alone: posed once, keyed, and sampled from
    # its keys, so every pass below measures the very upper body the clip will have.
    key_idx = _key_frames(t, tracks, opts)
    kt = t[key_idx]
    upper_keys = _upper_body(body, signals, key_idx)
    upper = interp.squad(kt, upper_keys, t, clamp=True)  # (the many joints at rest are held, not interpolated)
    legs = _LegModel(body, upper, t, g, support_height, terrain)

    _, _, hip_off = _hip_offsets(body, signals)

    def height(root_xz, tracks, poses, roll=False):
        """The pelvis's path for the feet, and with ``roll`` the feet with their heels risen as it
        needs (heel_rise.py)."""
        root_y = _root_height(body, poses, signals, root_xz, fps)
        root = np.column_stack((root_xz[:, 0], root_y, root_xz[:, 1]))
        if not roll:
            return root, tracks, poses
        tracks = fit_rolls(tracks, t, {s: root + hip_off[s] for s in tracks}, knees, lowest=opts.min_toe_off_pitch)
        return root, tracks, {s: tracks[s].evaluate(t) for s in tracks}

    def build(root_xz, tracks, poses, tune=False):
        root, tracks, poses = height(root_xz, tracks, poses)
        if tune:
            tracks, poses = _tune_lift(body, tracks, poses, t, signals, root_xz, root[:, 1], opts, terrain)
            root, tracks, poses = height(root_xz, tracks, poses)
        leg_rots, com, zmp = legs.run(root, poses)
        return (root, leg_rots), (com, zmp), tracks, poses

    # 1. the body's CoM onto the planned CoM (the offset between pelvis and CoM depends on the
    #    pose), then the swing lifts tuned on that path (a second correction here changed the
    #    ZMP's worst margins on the test walks by under 2 mm: the dynamics filter takes it up)
    #    Between the two, the swings that pass close to the planted foot are bowed around it as
    #    the solved legs place the swinging foot (generators.walk.swing_paths).
    planned, (com, zmp), tracks, poses = build(root_xz, tracks, poses)
    root_xz = root_xz + (com_xz - com[:, [0, 2]])
    for _ in range(2):  # the heels rise as the planned body needs (heel_rise.py; the pelvis follows them)
        _, tracks, poses = height(root_xz, tracks, poses, roll=True)
    planned, _, tracks, poses = build(root_xz, tracks, poses)
    def clear(tracks, poses, planned):
        """The swings that pass close to the planted foot bowed around it as ``planned``'s legs place
        the swinging foot (generators.walk.swing_paths), their poses, and whether any changed."""
        cleared = clear_swings(tracks, poses, t, _outlines(body, legs, planned, poses))
        changed = any(cleared[s] is not tracks[s] for s in cleared)
        return cleared, {s: poses[s] if cleared[s] is tracks[s] else cleared[s].evaluate(t) for s in cleared}, changed

    tracks, poses, _ = clear(tracks, poses, planned)
    hangs = {s: tracks[s].hangs() for s in tracks}
    planned, (com, zmp), tracks, poses = build(root_xz, tracks, poses, tune=True)
    if any(not np.array_equal(tracks[s].hangs(), hangs[s]) for s in tracks):
        # swings that fell back to swinging as before (_tune_lift: their hanging foot needed too much
        # knee) have another outline under the pelvis: they are kept clear of the planted foot again
        cleared, cleared_poses, changed = clear(tracks, poses, planned)
        if changed:
            planned, (com, zmp), tracks, poses = build(root_xz, cleared, cleared_poses, tune=True)
    # 2. dynamics filter: the multi-body ZMP's departure from the model's is fed back through the
    #    preview servo into the pelvis path (Kajita et al. 2003); the best pass is kept. Its
    #    pose is the clip: the sampled upper body, and the legs solved on every frame (the
    #    contact pass) for the pelvis path.
    #    The passes, and how they step: generators.walk.dynamics_filter.
    lead = int(preview * fps)

    def filter_pass(x):
        built, (_, zmp_x), tracks_x, poses_x = build(x, tracks, poses)
        return zmp_x - p_model, built, tracks_x, poses_x

    def correction(err):
        padded = np.vstack((np.repeat(err[:1], lead, 0), err, np.repeat(err[-1:], lead, 0)))
        return preview_control(padded, 1 / fps, z_c, g, preview=preview, frames=T)[0][lead : lead + T]

    departure, _, (_, (root, leg_rots), tracks, poses) = run_filter(
        filter_pass, correction, root_xz, (zmp - p_model, planned, tracks, poses), passes=opts.dynamics_passes,
        max_passes=opts.dynamics_max_passes, tolerance=opts.dynamics_tolerance, diagnostics=diagnostics)
    local = legs.finish(leg_rots)
    clip = Clip(skeleton, t, root, local, fps)
    diagnostics["keys"] = int(kt.size)
    diagnostics["heel_rise"] = "fitted" if fit else "scripted"
    diagnostics["z_c_m"] = z_c
    names = tuple(contacts)
    return Result(
        "walk", clip, keys=Keys((kt, local[key_idx]), (kt, root[key_idx])),
        contacts=ContactSchedule(names, np.stack([contacts[n] for n in names], -1)),
        ground=terrain, gravity=g, norms=walk_norms(terrain), checks=() if terrain.is_flat else (_stairs_note,),
        debug=debug_geometry,
        detail=WalkDetail(plan, tracks, p_ref_frames, ground), info=diagnostics,
    ), departure


def _cart_path(tp, c, cd, cdd, t):
    """The servo's CoM path between its samples ``tp`` (uniform) at times ``t``: the model's own
    constant jerk over each step makes it the cubic ``c + ċτ + c̈τ²/2 + uτ³/6`` (C², as the
    cart-table model moves), not the samples joined by straight lines, whose kinks read as
    acceleration spikes at frame rates above the samples'. Positions and accelerations ``(T, D)``."""
    dt = tp[1] - tp[0]
    k = np.clip(np.floor((t - tp[0]) / dt).astype(np.int64), 0, tp.size - 2)
    tau = (t - tp[k])[:, None]
    u = (cdd[k + 1] - cdd[k]) / dt
    pos = c[k] + tau * (cd[k] + tau * (0.5 * cdd[k] + tau * u / 6.0))
    return pos, cdd[k] + tau * u


def _flat_by(rows: _Rows, i: int):
    """The latest moment footprint ``i``'s foot may come flat: well before the other foot lifts
    off, so the ZMP has time to move from the heel line into the foot (None: no limit)."""
    if i < 2:
        return None
    ds_end = rows.t_off[i - 1]
    return rows.t_on[i] + 0.7 * (ds_end - rows.t_on[i]) if ds_end > rows.t_on[i] else None


def _heel_from(rows: _Rows, i: int):
    """The earliest moment footprint ``i``'s heel may rise: a quarter into the single support
    on it (the other foot lifts off, then lands), so that a stance lengthened by a pause in
    double support does not roll onto its toes while both feet are still down (None: no limit)."""
    if i < 2 or i + 1 >= len(rows.side):
        return None
    ss_start, ss_end = rows.t_off[i - 1], rows.t_on[i + 1]
    return ss_start + 0.25 * (ss_end - ss_start) if ss_end > ss_start else None


def _support_height(contacts, ground) -> np.ndarray:
    """Per frame, the mean ground height under the sole points planned in contact (the ZMP's plane)."""
    names = list(contacts)
    c = np.stack([contacts[n] for n in names], -1)
    h = np.stack([ground[n] for n in names], -1)
    n = c.sum(-1)
    return np.where(n > 0, (c * h).sum(-1) / np.maximum(n, 1), h.mean(-1))


def walk_ground(plan, skeleton: Skeleton):
    """The ground a plan walks on: flat, or one patch per footprint (stairs, platforms)."""
    from humanoid.ground import Ground, Patch

    heights = {round(float(f.height), 6) for f in plan.footprints}
    if len(heights) == 1:
        return Ground.flat(heights.pop())
    body = _Body(skeleton)
    m = body.feet["left"]
    half = np.array([body.foot_width / 2 + 0.01, body.foot_length / 2 + 0.01])
    centre_z = m.heel_off[2] + body.foot_length / 2
    patches = []
    for f in plan.footprints:
        c = np.asarray(f.position, float) + centre_z * np.array([np.sin(f.heading), np.cos(f.heading)])
        patches.append(Patch(c, half, float(f.height), float(f.heading)))
    return Ground(default=None, patches=patches)


def walk_norms(ground) -> tuple:
    """The bands a walk's gait figures are judged by: normal level walking, and on stairs the
    swing knee by stair norms.

    Stair ascent and descent need about 90–105° of knee flexion in swing (Protopapadaki et al.
    2007; Riener et al. 2002) against 60–70° on the level, so the level band would fail
    every correct stair walk; the figure is kept, as informative, with the stair band.
    """
    from humanoid.gait import NORMAL_GAIT

    if ground.is_flat:
        return NORMAL_GAIT
    return tuple(replace(n, normal="≈90–105 on stairs (level: 60–70)", band=(80.0, 115.0), hard=False,
                         source="Protopapadaki et al. 2007; Riener et al. 2002 (stair ascent and descent)")
                 if n.key == "knee_peak_swing" else n for n in NORMAL_GAIT)


def _stairs_note(result):
    from humanoid.report import Report

    return Report(notes=("stairs: the swing knee is judged by stair norms",))


def debug_geometry(result) -> tuple:
    """A walk's debug geometry: each footprint's sole outline on the ground (closed curves),
    the CoM's path and the multi-body ZMP's on the ground."""
    from humanoid.balance import zmp_multibody
    from humanoid.extras import Curves

    plan, clip = result.detail.plan, result.clip
    zmp = zmp_multibody(result.posed, g=result.gravity)
    return (
        Curves("Debug/Footprints", _footprint_outlines(plan, clip.skeleton), closed=True, color=(0.1, 0.4, 0.9)),
        Curves("Debug/ComPath", [result.posed.com], color=(0.9, 0.2, 0.1)),
        Curves("Debug/ZmpPath", [np.column_stack((zmp[:, 0], np.zeros(len(zmp)), zmp[:, 1]))], color=(0.1, 0.7, 0.2)),
    )


#: m: how far two footprints' soles may overlap (the outlines' own rounding)
SOLE_OVERLAP_TOLERANCE = 0.001


def _check_soles(plan, skel) -> None:
    """Raise FootprintError where two consecutive footprints (both feet down together) have
    soles that overlap: the convex outline of each foot's sole sites, placed on its
    footprint, by more than :data:`SOLE_OVERLAP_TOLERANCE`."""
    from generators.footsteps import FootprintError
    from humanoid.geometry import convex_overlap

    fps = plan.footprints
    local = {side: foot_model(skel, side).outline for side in ("left", "right")}  # (x, z) about the footprint's point
    n = max(len(local["left"]), len(local["right"]))
    pad = {s: np.vstack((v, np.repeat(v[-1:], n - len(v), 0))) for s, v in local.items()}  # (repeats: no edge)
    outline = place_outline(np.stack([pad[f.side] for f in fps]), np.array([f.position for f in fps]),
                            np.array([f.heading for f in fps]))  # (N, n, 2)
    overlap = convex_overlap(outline[:-1], outline[1:])
    bad = np.flatnonzero(overlap > SOLE_OVERLAP_TOLERANCE)
    if bad.size:
        k = int(bad[0]) + 1
        raise FootprintError(
            f"footprint {k}: its sole overlaps footprint {k - 1}'s by {overlap[k - 1] * 1e3:.0f} mm (the feet would "
            f"stand on each other; the limit is {SOLE_OVERLAP_TOLERANCE * 1e3:g} mm): move it "
            f"{overlap[k - 1] * 1e3:.0f} mm or more away"
        )


def _footprint_outlines(plan, skel) -> list:
    """Each footprint's sole outline (heel, sides, balls, toe) on the ground."""
    world_rot, world_pos = skel.rest_pose()
    outlines = []
    for f in plan.footprints:
        m = foot_model(skel, f.side)
        soles = skel.site_positions(world_rot, world_pos, m.sole_sites)
        anchor_rest = world_pos[m.ankle] - m.ankle_off
        local = soles - anchor_rest
        order = np.argsort(np.arctan2(local[:, 0], local[:, 2] - local[:, 2].mean()))
        q = np.array([np.cos(f.heading / 2), 0.0, np.sin(f.heading / 2), 0.0])
        pts = quat.rotate(q, local[order]) + np.array([f.position[0], f.height, f.position[1]])
        outlines.append(np.vstack((pts, pts[:1])))
    return outlines


# ---------------------------------------------------------------------- contacts & ZMP reference
def _contact_schedule(tracks, rows: _Rows, t):
    contacts, ground = {}, {}
    for side, tr in tracks.items():
        for name, c in tr.contact(t).items():
            contacts[name] = c
        # ground height under this foot: the stance footprint it is on (the last landed)
        h = np.zeros(t.size)
        for st in tr.stances:
            h[t >= st.t_on] = st.anchor[1]
        h[t < tr.stances[0].t_on] = tr.stances[0].anchor[1]
        for s in tr.model.sole_sites:
            ground[s.name] = h
    return contacts, ground


def _foot_points(rows: _Rows, body: _Body, frac: float) -> np.ndarray:
    """Ground points ``(n, 2)`` (x, z) on every footprint's centre line, ``frac`` of the foot
    length from the heel."""
    along = np.array([float(body.feet[s].heel_off[2]) for s in rows.side]) + frac * body.foot_length
    h = rows.heading  # the heading turns the foot's +Z to (sin h, cos h) in (x, z)
    return np.column_stack((rows.anchor[:, 0] + along * np.sin(h), rows.anchor[:, 2] + along * np.cos(h)))


def _zmp_plan(rows: _Rows, body: _Body, tracks, t, start: float, end: float, opts: WalkOptions, ts: float = 1.0):
    """Reference ZMP keys, each inside the support polygon of its moment.

    Standing: between the feet. Single support on a foot: from near its heel
    (``zmp_heel``) forward along its centre line, reaching the forefoot
    (``zmp_forefoot``, between the balls and the toe tip) by heel off, when only
    the forefoot is left on the ground. Double support: straight across from
    the trailing forefoot to the leading heel, a segment that lies inside the
    support polygon throughout (both ends are in contact).
    """
    n = len(rows.side)
    memo: dict = {}

    def point(i, frac):
        """Ground point on footprint ``i``'s centre line, ``frac`` of the foot length from the heel."""
        if frac not in memo:
            memo[frac] = _foot_points(rows, body, frac)
        return memo[frac][i]

    stance = {}
    for side, tr in tracks.items():
        idx = [i for i, s in enumerate(rows.side) if s == side]
        for i, st in zip(idx, tr.stances):
            stance[i] = st
    mid_start = 0.5 * (point(0, 0.5) + point(1, 0.5))
    keys = [(start, mid_start)]
    # shift onto the first stance foot (footprint 1) before footprint 0's foot lifts its heel
    ho0 = stance[0].t_heel_off
    keys.append((max(start, ho0 - 0.6 * ts), mid_start))
    keys.append((max(start + 1e-3, ho0 - 0.05 * ts), point(1, opts.zmp_heel + 0.15)))
    for k in range(1, n - 1):
        ss_start = stance[k - 1].t_off  # the other foot lifts: single support on k
        ss_end = stance[k + 1].t_on  # the other foot lands: double support
        if k == n - 2:
            # the last stance of this foot: it stays flat, the closing step lands beside it
            keys.append((ss_start, point(k, opts.zmp_heel)))
            keys.append((ss_end, point(k, 0.5)))
            break
        ho = min(max(stance[k].t_heel_off, ss_start + 0.02), ss_end)
        if k > 1:
            keys.append((ss_start, point(k, opts.zmp_heel)))
        keys.append((ho, point(k, opts.zmp_forefoot)))
        keys.append((ss_end, point(k, opts.zmp_forefoot)))
        # while only the leading heel is down, the ZMP travels along the segment from the
        # trailing forefoot towards that heel, nine tenths of the way by foot flat
        ff = min(stance[k + 1].t_flat, stance[k].t_off - 1e-3)
        if ff > ss_end + 1e-3:
            trail = point(k, opts.zmp_forefoot)
            heel = point(k + 1, 0.0)
            keys.append((ff, trail + 0.9 * (heel - trail)))
    last_on = max(rows.t_on[-1], rows.t_on[-2])
    mid_end = 0.5 * (point(n - 1, 0.5) + point(n - 2, 0.5))
    keys.append((max(last_on + 0.5 * ts, stance[n - 1].t_flat + 0.1 * ts), mid_end))
    keys.append((end, mid_end))
    return zmp_reference(t, keys), keys


# ---------------------------------------------------------------------- style signals
def _signals(rows: _Rows, tracks, poses, t, plan, com_xz, fps, g, opts: WalkOptions) -> dict:
    """Time signals driving the pelvis, trunk and arms (all (T,) or (T, k))."""
    n = len(rows.side)
    ts = _time_scale(g)
    nominal = float(plan.params.step_length)
    events_s = [(t[0], 0.0)]
    d = rows.anchor[2:, [0, 2]] - rows.anchor[:-2, [0, 2]]  # each footprint's stride (from 2 on)
    amp = np.clip(0.5 * np.sqrt(np.sum(d * d, axis=-1)) / max(nominal, 1e-6), 0.0, 1.2)
    amp[max(n - 4, 0):] *= 0.5  # the closing steps are short and slow
    for k, a in zip(range(2, n), amp.tolist()):
        events_s.append((rows.t_on[k], a if rows.side[k] == "left" else -a))
    last_on = max(rows.t_on[-1], rows.t_on[-2])
    events_s.append((last_on + 0.45 * ts, 0.0))
    events_s.append((t[-1], 0.0))
    first_move = rows.t_off[0] - 0.3 * ts
    events_s.insert(1, (max(t[0], first_move), 0.0))
    s = _eased_events(t, events_s)
    events_o = [(t[0], 0.0), (max(t[0], first_move), 0.0)]
    for side, tr in tracks.items():
        for (a, b) in tr.swing_intervals():
            events_o.append((0.5 * (a + b), 1.0 if side == "right" else -1.0))
    events_o += [(last_on + 0.3 * ts, 0.0), (t[-1], 0.0)]
    o = _eased_events(t, events_o)
    # body heading: mean of the feet's headings (their toe-out cancels), smoothed
    yaw_l = foot_yaw(poses["left"].foot_rot)
    yaw_r = foot_yaw(poses["right"].foot_rot)
    heading = np.unwrap(yaw_l + 0.5 * _wrap(yaw_r - yaw_l))
    heading = _gaussian(heading, 0.12 * ts * fps)
    # lean into turns and with acceleration: from the planned CoM's acceleration in the body frame
    vel = np.gradient(com_xz, t, axis=0)
    acc = _gaussian(np.gradient(vel, t, axis=0), 0.1 * ts * fps)
    fwd = np.stack((np.sin(heading), np.cos(heading)), -1)  # (x, z) of +Z rotated by heading
    left = np.stack((np.cos(heading), -np.sin(heading)), -1)
    a_lat = np.sum(acc * left, -1)
    speed = np.sum(vel * fwd, -1)
    roll = -0.5 * np.arctan2(a_lat, g)  # positive a_lat (towards +left) → lean left = negative roll about +Z
    lean = opts.trunk_lean * np.clip(speed / max(float(np.percentile(np.abs(speed), 90)), 1e-6), 0, 1.2)
    # the upper body's own: the thorax's rotation, the trunk's pitch, the head's nod, the arms' gain
    leg = float(np.mean([tr.model.thigh + tr.model.shank for tr in tracks.values()]))
    env = _eased_events(t, [(a, abs(v)) for a, v in events_s])
    upper = upper_body_signals(t, [(rows.t_on[k], rows.side[k]) for k in range(2, n)], env, speed, leg, g, ts, fps, opts, _gaussian)
    return dict(s=s, o=o, heading=heading, roll=roll, lean=lean, opts=opts, ts=ts, upper=upper,
                step_frames=60.0 / float(plan.params.cadence) * fps)


# ---------------------------------------------------------------------- pelvis height
def _hip_offsets(body: _Body, signals):
    """Root and pelvis rotations ``(T, 4)`` from the signals (the root turned to the heading
    and rolled into turns, the pelvis rotated and tilted with the stride), and each hip
    joint's offset from the root ``(T, 3)``; the same on every pass, so measured once per
    signals (one pass: :func:`generators.walk.kernels.pelvis_frames`)."""
    if "_hips" not in signals:
        opts = signals["opts"]
        sides = ("left", "right")
        T = signals["heading"].size
        q_root, q_sacro, hips = compiled.pick(_KERNELS, T).pelvis_frames(
            signals["heading"], signals["roll"], -opts.pelvis_rotation * signals["s"], opts.pelvis_obliquity * signals["o"],
            body.sacro_off, np.stack([body.hip_off[s] for s in sides]),
        )
        signals["_hips"] = (q_root, q_sacro, dict(zip(sides, hips)))
    return signals["_hips"]


def _root_height(body: _Body, poses, signals, root_xz, fps):
    _, _, hip_off = _hip_offsets(body, signals)
    # every foot target must be reachable with the knee bent as planned (heel_rise.KneeTargets):
    # the swing leg's too, a trailing swing leg that straightens would whip the knee (near
    # straight, 1 mm of reach is ~3° of knee)
    sides = tuple(poses)
    kernels = compiled.pick(_KERNELS, root_xz.shape[0])
    d_max = np.stack([np.sqrt(m.thigh * m.thigh + m.shank * m.shank + 2 * m.thigh * m.shank * np.cos(signals["_knees"][s]))
                      for s, m in ((s, body.feet[s]) for s in sides)])
    env = kernels.reach_envelope(root_xz, np.stack([hip_off[s] for s in sides]), np.stack([poses[s].ankle_pos for s in sides]),
                                 d_max, _REACH_MARGIN)
    env = _bounced(env, signals["opts"].bounce, signals["step_frames"])
    # a smooth curve under the envelope: the highest one made of downward parabolas of the
    # pelvis's largest vertical deceleration (a morphological opening: it rides the envelope
    # wherever that bends less, as over each stance leg, and rounds off its narrow peaks),
    # blurred to round the dips of double support, then pushed down wherever it still pokes
    # through (a kink here would be a jolt of the whole upper body). A flat erosion in its
    # place lowered the whole stance: knees at 25–30° (normal 5–20).
    ts = signals["ts"]  # (slower and gentler under a weaker gravity: _time_scale)
    c, c_up = 0.5 * _PELVIS_ACC / (ts * ts * fps * fps), 0.5 * _PELVIS_RISE / (ts * ts * fps * fps)
    half = int(min(np.ceil(np.sqrt(max(float(np.ptp(env)), 1e-6) / min(c, c_up))), 2 * ts * fps))
    w = max(int(_PELVIS_BLUR * ts * fps), 3)
    return kernels.pelvis_curve(env, c, c_up, half, w / 3.0, w, gain=1.5, tol=1e-5, rounds=10)


def _bounced(env, bounce: float, step_frames: float) -> np.ndarray:
    """The reach envelope ``env (T,)`` with its rise and fall from step to step scaled by ``bounce``
    (the style knob, :mod:`generators.walk.style`), only ever lowered, so that every foot stays
    within reach: below 1 each frame is drawn towards the lowest envelope within half a step of it
    (the dips of double support), ``env − (1 − b)(env − low)``; above 1 pushed away from the highest
    (the peaks over the stance leg), ``env − (b − 1)(high − env)``. The smooth curve under it
    (:func:`_root_height`) rounds what this leaves."""
    from generators.footsteps import running_max

    if bounce == 1.0:
        return env
    w = 2 * max(int(round(0.5 * step_frames)), 1) + 1
    if bounce < 1.0:
        return env - (1.0 - bounce) * (env + running_max(-env, w))
    return env - (bounce - 1.0) * (running_max(env, w) - env)


# ---------------------------------------------------------------------- swing tuning
def _tune_lift(body: _Body, tracks, poses, t, signals, root_xz, root_y, opts: WalkOptions, ground):
    """Per swing, the two lift heights (gait.py): the mid-swing one brings the toes to
    ``target_toe_clearance`` under the body, then the early one gives the target peak knee
    flexion while keeping the early toe clearance above ``min_toe_clearance``.

    A lift only raises the ankle (``lift · bump(τ)``, the foot's rotation unchanged), so
    each foot is evaluated once and every candidate height is that pose shifted up: the
    knee follows from the hip–ankle distance, the soles from the shifted foot as the
    passes will pitch it (:func:`_ankle_clamp`).
    A few heights are tried for all swings of a foot at once and interpolated (the
    clearance is piecewise linear and the knee peak monotonic in them).

    A swing whose foot hangs from its shank (``FootTrack.hang``: the ankle held near neutral, the
    toes lower than under a levelled foot) and whose tuned knee then peaks beyond ``_HANG_KNEE``
    is made to swing as before (hang 0: the foot levelled, the ankle bounded by its limit) and
    tuned again: the first swing from a standing start, most swings of a long double support.
    """
    from .tracks import lift_bumps

    _, _, hip_off = _hip_offsets(body, signals)
    kernels = compiled.pick(_KERNELS, t.size)  # (per swing and candidate lift: the clip's tier)

    def tune(side, tr, full):
        """The side's track and pose with its swings' lifts tuned, and each swing's knee peak."""
        m = tr.model
        swings = tr.swing_intervals()
        in_swing = full.in_swing
        ts = t[in_swing]
        hip = (np.column_stack((root_xz[:, 0], root_y, root_xz[:, 1])) + hip_off[side])[in_swing]
        _, pose = tr.relift(full, t, 0.0)  # the swings without lift
        pose = _frames(pose, in_swing)
        bumps = lift_bumps(np.nan_to_num(pose.swing_phase))  # (2, n): early, mid
        if ground.is_flat:  # the raised foot, pitched where its ankle would overbend: the soles move with both
            under = float(ground.default)
        else:  # the foot as it is (no ankle limit there): its soles rise with the lift
            under = (_sole_clearance(body, side, pose, ground, heel=False), _sole_clearance(body, side, pose, ground, heel=True))
        limit_w, limit_lo = _ankle_limit(body, side, pose)
        ph = np.nan_to_num(pose.swing_phase)
        k_of = np.searchsorted(np.array([a for a, _ in swings]), ts, side="right") - 1  # each frame's swing
        windows = np.stack(((ph >= 0.1) & (ph < 0.4), (ph >= 0.4) & (ph <= 0.9), (ph >= 0.25) & (ph <= 0.85)), -1)

        def measure(early, mid, need):
            """(heights, swings, 4) for lifts (heights, swings) each: peak knee flexion, lowest
            toe clearance early and mid swing, lowest heel mid swing (those ``need`` picks)."""
            shift = early[:, k_of] * bumps[0] + mid[:, k_of] * bumps[1]
            return kernels.swing_measures(
                hip, m.thigh, m.shank, pose.ankle_pos, shift, pose.foot_rot, pose.toe_rot, limit_w, limit_lo,
                _ANKLE_SOFT, body.mtp_from_ankle[side], body.heel_points[side], body.fore_points[side], under,
                k_of, len(swings), windows, need=need,
            )

        n = len(swings)
        lifts = np.zeros((n, 2))
        mids = np.linspace(-0.10, 0.30, 9)
        table = measure(np.zeros((mids.size, n)), np.repeat(mids[:, None], n, 1), (False, False, True, True))
        by_toe = kernels.interp_columns(opts.target_toe_clearance, table[:, :, 2], mids)
        by_heel = kernels.interp_columns(opts.min_toe_clearance / 2, table[:, :, 3], mids)  # the heel, too, stays clear
        lifts[:, 1] = np.where(by_heel > by_toe, by_heel, by_toe)  # (Python's max: the first unless the second is larger)
        earlies = np.linspace(-0.08, 0.24, 9)
        res = measure(np.repeat(earlies[:, None], n, 1), np.broadcast_to(lifts[:, 1], (earlies.size, n)), (True, True, False, False))
        peak, clear = res[:, :, 0], res[:, :, 1]  # (heights, swings)
        h_knee = np.where(peak[-1] > peak[0], kernels.interp_columns(opts.knee_peak_swing, peak, earlies), 0.0)
        need = opts.min_toe_clearance
        ok = clear >= need
        h_clear = np.where(ok.any(0) & ~ok[0], kernels.interp_columns(need, clear, earlies), np.where(ok.all(0), earlies[0], earlies[-1]))
        lifts[:, 0] = np.where(h_clear > h_knee, h_clear, h_knee)
        knee = measure(lifts[None, :, 0], lifts[None, :, 1], (True, False, False, False))[0, :, 0]
        return (*tr.relift(full, t, lifts), knee)

    new, new_poses = {}, {}
    for side, tr in tracks.items():
        if not tr.swing_intervals():
            new[side], new_poses[side] = tr, poses[side]
            continue
        new[side], new_poses[side], knee = tune(side, tr, poses[side])
        hang = tr.hangs()
        over = (knee > _HANG_KNEE) & (hang > 0.0)
        if over.any():  # those swings' feet cannot hang from the shank within the knee's range: they swing as before
            tr = tr.with_hang(np.where(over, 0.0, hang))
            new[side], new_poses[side], _ = tune(side, tr, tr.evaluate(t))
    return new, new_poses


def _outlines(body: _Body, legs, planned, poses):
    """``solved(side, frames)`` for :func:`generators.walk.swing_paths.clear_swings`: the swinging
    foot's outline as a pass's body places it, posed once per side over all its swing frames (a
    clip posed per swing cost 2 ms a swing)."""
    done = {}

    def solved(side: str, frames) -> np.ndarray:
        if side not in done:
            every = np.flatnonzero(poses[side].in_swing)
            at = np.full(poses[side].in_swing.size, -1)
            at[every] = np.arange(every.size)
            done[side] = (at, _solved_outline(body, legs, planned, side, every))
        at, outline = done[side]
        return outline[at[frames]]

    return solved


def _solved_outline(body: _Body, legs, planned, side: str, frames) -> np.ndarray:
    """A foot's sole outline ``(F, K, 2)`` (``FootModel.outline_names``, seen from above) at
    some frames of a pass's body ``planned = (root (T, 3), leg rotations)`` on its upper body."""
    from humanoid.posed import PosedClip

    root, leg_rots = planned
    local = legs.upper[frames].copy()
    for s, rots in leg_rots.items():
        local[:, legs.legs[s][0]] = rots[frames]
    clip = Clip(body.skel, legs.t[frames], root[frames], local, 1.0)
    return PosedClip(body.skel, clip).sites(body.feet[side].outline_names)[..., [0, 2]]


def _ankle_clamp(body: _Body, side: str, pose, ground):
    """How the legs' pass pitches the swing foot toe-down where the ankle would bend further
    than its dorsiflexion limit (less ``_ANKLE_MARGIN``) for the pass's hips
    (``kernels.leg_chain(clamp=...)``, as ``kernels.clamp_feet`` does): a foot held level
    under a backward-leaning shank would overbend the ankle. Blended in over the first and
    last 15 % of each swing; planted feet are left as they are. ``(weight, limit, soft)``.

    On level ground only (None elsewhere): over stairs the toes must stay up to clear the
    nosing, and the lift that pitching them down would need bends the knee far past stair
    norms (measured: a 132° swing knee); there the swing ankle still overbends."""
    if not ground.is_flat:
        return None
    weight, lo = _ankle_limit(body, side, pose)
    return weight, lo, _ANKLE_SOFT


def _ankle_limit(body: _Body, side: str, pose):
    """Per frame, how much of the swing ankle's bound applies (0 while planted), and the bound
    ``(T,)``: the joint's limit (less ``_ANKLE_MARGIN``), tightened over the first
    ``_SWING_ANKLE_BY`` of a swing to ``_SWING_ANKLE`` of dorsiflexion by as much as the swing's
    foot follows its shank (``FootPose.hang``: the steady swings; :mod:`generators.walk.tracks`)."""
    tau = np.nan_to_num(pose.swing_phase)
    ramp = np.clip(np.minimum(tau, 1.0 - tau) / 0.15, 0.0, 1.0)
    weight = np.where(pose.in_swing, ramp * ramp * (3 - 2 * ramp), 0.0)
    limit = float(body.skel.limits[body.feet[side].ankle, 0, 0]) + _ANKLE_MARGIN
    hang = np.zeros(tau.size) if pose.hang is None else np.asarray(pose.hang, dtype=np.float64)
    u = np.clip(tau / _SWING_ANKLE_BY, 0.0, 1.0)
    return weight, limit + hang * (max(-_SWING_ANKLE, limit) - limit) * (u * u * (3 - 2 * u))


def _frames(pose, sel):
    """A foot pose at some of its frames."""
    return replace(pose, **{f.name: getattr(pose, f.name)[sel] for f in fields(pose) if getattr(pose, f.name) is not None})


def _sole_clearance(body: _Body, side: str, pose, ground, *, heel: bool) -> np.ndarray:
    """Height above the ground under it of the lowest sole point of a foot's heel line
    (``heel=True``) or forefoot (``heel=False``), ``(T,)``."""
    if heel:
        base, rot, offsets = pose.ankle_pos, pose.foot_rot, body.heel_points[side]
    else:
        base = pose.ankle_pos + quat.rotate(pose.foot_rot, body.mtp_from_ankle[side])
        rot, offsets = quat.mul(pose.foot_rot, pose.toe_rot), body.fore_points[side]
    pts = base[:, None, :] + quat.rotate(rot[:, None, :], offsets)  # (T, N, 3)
    return np.min(pts[..., 1] - ground.height(pts), axis=1)


# ---------------------------------------------------------------------- the full-body pose
def _upper_body(body: _Body, signals, frames) -> np.ndarray:
    """Local rotations ``(F, J, 4)`` at some frames (indices) of everything but the legs (at
    rest): root and pelvis, spine, arms, fingers and head (:mod:`generators.upper_body`).
    They follow from the style signals alone, not from where the pelvis is, so the generator
    poses them once, at the keys, and re-solves only the legs per pass."""
    skel = body.skel
    q_root, q_sacro, _ = _hip_offsets(body, signals)
    opts = signals["opts"]
    posed = {body.sacro, *body.spine_twist, *body.lean}
    ident = np.array([1.0, 0.0, 0.0, 0.0])
    neck_chain = [j for j in skel.chain(int(skel.parents[body.head]))[::-1][1:]  # (the neck's world rotation:
                  if j in posed or np.any(skel.rest_rotation[j] != ident)]       # joints at the identity skipped)
    joints = dict(sacro=body.sacro, head=body.head, twist=body.spine_twist, lean=body.lean, neck_chain=neck_chain,
                  shoulder=(body.shoulder["left"], body.shoulder["right"]), elbow=(body.elbow["left"], body.elbow["right"]),
                  fingers=(body.fingers["left"], body.fingers["right"]))
    style = {k: getattr(opts, k) for k in ("thorax_rotation", "arm_swing", "arm_abduction", "elbow_flexion",
                                           "elbow_swing", "finger_curl", "head_follow")}
    up = signals["upper"]
    return upper_body_keys(skel.rest_rotation, q_root[frames], q_sacro[frames], (signals["s"] * up["arm"])[frames],
                           (signals["lean"] + up["pitch"])[frames], signals["heading"][frames], joints, style,
                           thorax=up["thorax"][frames], nod=up["nod"][frames], frames=signals["s"].size)


class _LegModel:
    """The body as the dynamics passes see it: the upper body fixed (posed and sampled once),
    the legs solved afresh for each pelvis path.

    Each leg is the subtree of its hip; its hip, knee and ankle come from analytic IK (the
    knee bends towards the foot's levelled forward direction: ``ik.two_bone``), the toes
    from the foot track; joints below them keep the upper pose's rotations
    (``kernels.leg_chain``, which also gives the leg's segment centres).

    The upper body only moves with the root ``R(t)``: its masses are at ``R + r_i(t)`` with
    ``r_i`` measured once. Second differences are linear, so its share of the point-mass
    ZMP's sums expands exactly into per-frame moments of the ``r_i`` (``Σ m r``, ``Σ m r̈``,
    ``Σ m r̈_y r_xz``, ``Σ m r_y r̈_xz``: ``humanoid.kernels.zmp.mass_moments``) and the root's path
    (``humanoid.kernels.zmp.zmp_sums(carried=...)``); each pass then costs the legs and a few products.
    """

    def __init__(self, body: _Body, upper: np.ndarray, t, g: float, ground_height, ground):
        from humanoid.balance import end_stencils

        skel = body.skel
        self.body, self.upper, self.t, self.g = body, upper, t, float(g)
        self.ground = ground
        self.gh = np.broadcast_to(np.asarray(ground_height, dtype=np.float64), t.shape)
        self.stencils = end_stencils(t)
        T = upper.shape[0]
        chain, slots_u, offsets_u, at = body.upper_chain  # (only the chains that carry mass or the legs)
        ident = np.broadcast_to(np.array([1.0, 0.0, 0.0, 0.0]), (T, 4))
        self.kfk = compiled.pick("humanoid.kernels.fk", T)  # (compiled for long walks: humanoid.compiled)
        self.kzmp = compiled.pick("humanoid.kernels.zmp", T)
        self.kwalk = compiled.pick(_KERNELS, T)
        wr, wp = self.kfk.fk_subtree(upper, chain, slots_u, offsets_u, ident, np.zeros((T, 3)))
        self.legs = {}
        for side, m in body.feet.items():
            joints, slots, solved, base = body.leg_tree[side]
            massive = np.flatnonzero(skel.mass[joints] > 0)  # (the toes' segments weigh nothing)
            self.legs[side] = (joints, slots, solved, np.ascontiguousarray(wr[:, at[base]]), np.ascontiguousarray(wp[:, at[base]]), massive)
        self.leg_mass = np.concatenate([skel.mass[v[0][v[5]]] for v in self.legs.values()])
        up = body.upper_massive
        r = self.kfk.points(wr, wp, [at[int(j)] for j in up], skel.com[up])  # (T, Ju, 3) from the root
        self.moments = self.kzmp.mass_moments(t, r, skel.mass[up], *self.stencils)
        self.M_u = float(skel.mass[up].sum())
        self._clamps: dict = {}

    def run(self, root, poses):
        """One pass: per side the leg's local rotations ``(T, n, 4)`` for a root path and foot
        poses, and the whole body's centre of mass ``(T, 3)`` and point-mass ZMP ``(T, 2)``."""
        skel = self.body.skel
        seg = np.empty((root.shape[0], self.leg_mass.size, 3))
        rots, col = {}, 0
        for side, pose in poses.items():
            m = self.body.feet[side]
            joints, slots, solved, pelvis_rot, pelvis_rel, massive = self.legs[side]
            if self._clamps.get(side, (None,))[0] is not pose:  # (a pose keeps its clamp weights)
                self._clamps[side] = (pose, _ankle_clamp(self.body, side, pose, self.ground))
            rots[side] = self.kwalk.leg_chain(
                pelvis_rot, pelvis_rel + root, skel.rest_translation[m.hip], m.thigh, m.shank, pose.ankle_pos,
                pose.foot_rot, pose.toe_rot, slots, skel.rest_translation[joints], self.upper[0, joints],
                skel.com[joints], solved, seg, col, clamp=self._clamps[side][1], centres=massive,
            )
            col += massive.size
        sums = self.kzmp.zmp_sums(self.t, seg, self.leg_mass, self.g, self.gh, *self.stencils, carried=(root, self.M_u, self.moments))
        zmp = sums[:, :2] / sums[:, 2:3]
        com = sums[:, 3:] / (self.M_u + self.leg_mass.sum())
        return rots, com, zmp

    def finish(self, leg_rots) -> np.ndarray:
        """The whole body's local rotations ``(T, J, 4)``: the legs written into the upper
        body's own array, which the model hands over (it runs no pass after this)."""
        local, self.upper = self.upper, None
        for side, rots in leg_rots.items():
            self.kfk.put_columns(local, self.legs[side][0], rots)
        return local


# ---------------------------------------------------------------------- keys and sampling
def _key_frames(t, tracks, opts: WalkOptions) -> np.ndarray:
    """Frames that carry keys: every ``key_interval`` frames, the last, and one at every gait
    event (heel strike, foot flat, heel off, toe off)."""
    T = t.size
    te = np.array([(st.t_on, st.t_flat, st.t_heel_off, st.t_off) for tr in tracks.values() for st in tr.stances]).ravel()
    te = te[(t[0] <= te) & (te <= t[-1])]
    events = np.rint((te - t[0]) * float(opts.fps)).astype(np.int64)  # (round half to even, as round())
    return np.unique(np.concatenate((np.arange(0, T, int(opts.key_interval)), [T - 1], events)))


def _keys_only_errors(body: _Body, t, keys, root_keys, root_plan, poses) -> dict:
    """How far the keys alone (squad / Hermite, no contact pass) are from the clip: the
    ankles of planted feet, and the pelvis path (metres)."""
    skel = body.skel
    kt, key_rots = keys
    root = interp.hermite(kt, root_keys[1], t, clamp=True)
    worst = 0.0
    for side, pose in poses.items():
        m = body.feet[side]
        stance = ~pose.in_swing
        if not np.any(stance):
            continue
        chain = np.array(skel.chain(m.ankle)[::-1])  # the root first
        rots = interp.squad(kt, key_rots[:, chain], t[stance], clamp=True)
        slots = np.arange(chain.size) - 1
        _, wp = compiled.pick("humanoid.kernels.fk", t.size).fk_subtree(rots[:, 1:], np.arange(chain.size - 1), slots[:-1], skel.rest_translation[chain[1:]], rots[:, 0], root[stance])
        worst = max(worst, float(np.max(np.linalg.norm(wp[:, -1] - pose.ankle_pos[stance], axis=-1))))
    return {
        "keys_only_ankle_error_max_m": worst,
        "keys_only_root_error_max_m": float(np.max(np.linalg.norm(root - root_plan, axis=-1))),
    }
