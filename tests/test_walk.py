"""The walking generator, judged on the clip it produces.

Every figure here is measured on the generated clip by forward kinematics of its
frames (humanoid.balance, or plain FK in this file), never read from the
generator's own plan or diagnostics.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from generators import footsteps as fs
from generators.walk import WalkOptions, generate_walk, keys_only_errors
from test_footsteps import gaits, paths  # (the planner's strategies, shared)

EXAMPLES = Path(__file__).resolve().parents[1] / "generators" / "examples"


def _leg(skel) -> float:
    return float(skel.bone_lengths[skel.index("l_knee")] + skel.bone_lengths[skel.index("l_talocrural")])


def _plan(skel, path, **gait):
    params = fs.GaitParams.default_for(_leg(skel))
    if gait:
        params = replace(params, **gait)
    return fs.plan_path(path, params, leg_length=_leg(skel))


def _file_plan(skel, name):
    path = EXAMPLES / name
    return fs.plan_footprints(fs.load_footprints(path), fs.load_gait(path, _leg(skel)), leg_length=_leg(skel))


def _ankle_rest_height(skel) -> float:
    _, world_pos = skel.rest_pose()
    soles = skel.site_positions(*skel.rest_pose(), skel.sites_of("sole"))
    return float(world_pos[skel.index("l_talocrural"), 1] - soles[:, 1].min())


def _assert_walk_is_sound(skel, plan, *, level: bool = True):
    result = generate_walk(plan, skel)
    clip = result.clip
    assert np.all(np.isfinite(clip.local_rot)) and np.all(np.isfinite(clip.root_translation))
    report = result.report()
    checks = {c.name: c for c in report.checks}
    # every contact check: planted sole points on the ground (2 mm), no drift (2 mm), nothing under it
    for name, check in checks.items():
        if name.startswith(("contact.", "ground.", "swing.")):
            assert check.passed, f"{name}: {check.value} {check.unit} ({check.detail})"
    # the multi-body ZMP inside the support polygon on >= 98 % of frames, within 1 cm on the rest
    assert checks["zmp.inside_fraction"].value >= 98.0, checks["zmp.inside_fraction"].detail
    assert checks["zmp.max_outside"].value <= 10.0, checks["zmp.max_outside"].detail
    figures = {f.name: f for f in report.figures}
    # toe clearance: at least 1 cm in every swing (the figure is the worst swing)
    assert figures["min_toe_clearance"].value >= 1.0, figures["min_toe_clearance"].detail
    if level:
        # the knee's peak swing flexion in the normal band, as gait labs report it (the mean over
        # the swings), and no single swing beyond the spread of real walking: the CMU capture in
        # shared/mocap has a swing at 72.5° (stairs need more: judged by stair norms)
        peaks = [p for p in figures["knee_peak_swing"].samples if p is not None]
        assert peaks and 55.0 <= float(np.mean(peaks)) <= 70.0, peaks
        assert min(peaks) >= 50.0 and max(peaks) <= 75.0, peaks
    _assert_ankles_on_footprints(skel, plan, clip)
    return result, report


def _assert_ankles_on_footprints(skel, plan, clip):
    """At mid-stance the ankle stands over its footprint's point, at the rig's ankle height (2 mm)."""
    _, world_pos = clip.world()
    h_ankle = _ankle_rest_height(skel)
    for k, f in enumerate(plan.footprints):
        t_mid = 0.5 * (max(f.time, clip.times[0]) + min(f.time + f.duration, clip.times[-1]))
        frame = int(np.argmin(np.abs(clip.times - t_mid)))
        ankle = world_pos[frame, skel.index(("l_" if f.side == "left" else "r_") + "talocrural")]
        off = np.hypot(ankle[0] - f.position[0], ankle[2] - f.position[1])
        assert off <= 0.002, f"footprint {k}: ankle {off * 1000:.2f} mm from its footprint at mid-stance"
        assert abs(ankle[1] - f.height - h_ankle) <= 0.002, f"footprint {k}: ankle height off by {ankle[1] - f.height - h_ankle}"


def test_straight_walk(rig):
    result, report = _assert_walk_is_sound(rig, _plan(rig, fs.Straight(steps=10)))
    assert report.passed, report.failures
    # it starts standing (feet side by side and flat, the body barely beginning its first weight
    # shift) and ends standing still
    clip = result.clip
    _, pos = clip.world()
    soles = rig.site_positions(*clip.world(), rig.sites_of("sole"))
    for f in (0, -1):
        assert np.all(np.abs(soles[f, :, 1]) < 1e-4), soles[f, :, 1]
    com = clip.center_of_mass()
    start_speed = np.linalg.norm(com[1] - com[0]) * clip.fps
    joint_speed_end = np.linalg.norm(pos[-1] - pos[-2], axis=-1).max() * clip.fps
    assert start_speed < 0.1 and joint_speed_end < 0.05, (start_speed, joint_speed_end)


@pytest.mark.parametrize(
    "path",
    [
        fs.Arc(angle=np.pi / 2, radius=2.0),  # a 90° left turn
        fs.Arc(angle=-np.pi / 2, radius=2.0),  # a 90° right turn
        fs.Arc(angle=2 * np.pi, radius=1.5),  # a full circle
        fs.HermiteCurve(waypoints=np.array([[0.0, 0.0], [1.0, 3.0], [-1.0, 6.0], [0.0, 9.0]])),  # an S-curve
        fs.Polyline(points=np.array([[0.0, 0.0], [0.0, 3.0], [2.0, 5.0], [2.0, 8.0]])),
    ],
    ids=["turn-left-90", "turn-right-90", "full-circle", "s-curve", "polyline"],
)
def test_curved_walks(rig, path):
    _assert_walk_is_sound(rig, _plan(rig, path))


def test_turns_face_the_direction_of_travel(rig):
    plan = _plan(rig, fs.Arc(angle=np.pi / 2, radius=2.0))
    clip = generate_walk(plan, rig).clip
    world_rot, _ = clip.world()
    from humanoid import quat

    head_fwd = quat.rotate(world_rot[-1, rig.index("skullbase")], np.array([0.0, 0.0, 1.0]))
    # after a 90° left turn from +Z the walker faces +X
    assert head_fwd[0] > 0.95, head_fwd


def test_stairs(rig):
    _assert_walk_is_sound(rig, _file_plan(rig, "stairs_example.json"), level=False)


def test_hand_written_footprint_file(rig):
    result, report = _assert_walk_is_sound(rig, _file_plan(rig, "footprints_example.json"))
    assert report.passed, report.failures


def test_moon_walk_is_slower(rig):
    earth = generate_walk(_plan(rig, fs.Straight(steps=6)), rig).clip
    moon_params = fs.GaitParams.default_for(_leg(rig), gravity=1.62)
    moon_plan = fs.plan_path(fs.Straight(steps=6), moon_params, leg_length=_leg(rig))
    moon = generate_walk(moon_plan, rig).clip
    assert moon.duration > 2.0 * earth.duration  # cadence ∝ √g: √(9.81 / 1.62) ≈ 2.46


def test_frame_rate_is_honoured(rig):
    plan = _plan(rig, fs.Straight(steps=4))
    clip = generate_walk(plan, rig, WalkOptions(fps=24.0)).clip
    assert clip.fps == 24.0
    np.testing.assert_allclose(np.diff(clip.times), 1 / 24.0, atol=1e-9)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(
    kind=st.sampled_from(["straight", "arc"]),
    steps=st.integers(3, 8),
    angle=st.floats(0.4, 2.5),
    turn_left=st.booleans(),
    radius=st.floats(1.8, 4.0),
    step_scale=st.floats(0.85, 1.05),
    cadence=st.floats(100.0, 120.0),
)
# found by hypothesis: the leading foot came flat 3 ms before the trailing toe off
@example(kind="arc", steps=3, angle=2.0, turn_left=False, radius=2.0, step_scale=1.0, cadence=117.21875)
# found by hypothesis: the pelvis followed a sharp dip of the legs' reach at 12.6 m/s², ZMP 10.8 mm out
@example(kind="arc", steps=3, angle=1.40625, turn_left=False, radius=2.9375, step_scale=1.046875, cadence=108.0)
def test_random_valid_plans(rig, kind, steps, angle, turn_left, radius, step_scale, cadence):
    path = fs.Straight(steps=steps) if kind == "straight" else fs.Arc(angle=angle if turn_left else -angle, radius=radius)
    base = fs.GaitParams.default_for(_leg(rig))
    plan = _plan(rig, path, step_length=base.step_length * step_scale, cadence=cadence)
    _assert_walk_is_sound(rig, plan)


def test_knees_and_hips_stay_within_their_limits(rig):
    """Knees never hyperextend and, with the hips and the toes bent at push-off, stay inside
    the rig's ranges of motion."""
    clip = generate_walk(_plan(rig, fs.Straight(steps=8)), rig).clip
    excess = np.degrees(rig.limit_excess(clip.local_rot))
    for name in ("l_knee", "r_knee", "l_hip", "r_hip", "l_metatarsophalangeal", "r_metatarsophalangeal"):
        assert excess[:, rig.index(name)].max() < 0.01, name
    from humanoid import quat

    knee_flexion = quat.to_rotvec(clip.local_rot[:, [rig.index("l_knee"), rig.index("r_knee")]])[..., 0]
    assert knee_flexion.min() >= 0.0  # flexion is positive about +X: never bent backwards


def test_the_keys_alone_stay_close_to_the_clip(rig):
    """A keys-only file (squad / Hermite between the keys, no contact pass) puts the planted
    ankles within a few millimetres of the clip's, and the pelvis within one or two."""
    result = generate_walk(_plan(rig, fs.Straight(steps=6)), rig)
    err = keys_only_errors(result)
    assert 0.0 < err["keys_only_ankle_error_max_m"] < 0.005
    assert 0.0 < err["keys_only_root_error_max_m"] < 0.002


def test_the_stance_leg_is_not_crouched_and_pushes_off(rig):
    """The pelvis rides the stance legs' reach: the knee's loading peak and the centre of mass's
    rise and fall near normal walking (REFERENCE §4: 15–20°, ≈4.6 cm; the steady strides': the
    first full stride's, leaving the standing start, and the last, coming to a stop, bend further,
    25–35°); the rear foot rolls over its toes at push-off (toes 55–65°, knee ≈ 40° at toe off)."""
    plan = _plan(rig, fs.Straight(steps=12))
    report = generate_walk(plan, rig).report()
    assert float(np.median(report.figure("knee_peak_loading").samples)) <= 20.0
    assert 3.5 <= report.figure("com_vertical_excursion").value <= 6.0
    assert 50.0 <= report.figure("toe_peak_dorsiflexion").value <= 65.0
    assert 33.0 <= report.figure("knee_at_toe_off").value <= 47.0


def test_swing_ankles_stay_within_their_limit_on_level_ground(rig):
    """A foot held level under a backward-leaning shank would bend the ankle past its 30°
    of dorsiflexion in mid swing: the generator pitches it down instead, and the toes still
    clear the ground."""
    plan = _plan(rig, fs.Arc(angle=1.5, radius=2.5))
    result = generate_walk(plan, rig)
    excess = np.degrees(rig.limit_excess(result.clip.local_rot))
    for side, name in (("left", "l_talocrural"), ("right", "r_talocrural")):
        swing = result.detail.tracks[side].evaluate(result.clip.times).in_swing
        assert excess[swing, rig.index(name)].max() < 0.01, name
    assert result.report().figure("min_toe_clearance").value >= 1.0


@pytest.mark.parametrize("case", ["straight", "arc", "stairs"])
def test_foot_tracks_evaluate_as_their_numpy_definition(rig, case):
    # the compiled evaluation against the numpy one over every phase: heel strike, flat,
    # heel off, swings (tuned lifts, turns, steps up and down, soft take-offs), and the
    # held ends before the first and after the last stance
    plan = {
        "straight": lambda: _plan(rig, fs.Straight(steps=6)),
        "arc": lambda: _plan(rig, fs.Arc(angle=np.pi, radius=1.5)),
        "stairs": lambda: _file_plan(rig, "stairs_example.json"),
    }[case]()
    result = generate_walk(plan, rig)
    for side, track in result.detail.tracks.items():
        assert np.any(track.lift != 0.0)
        assert (np.abs(track.lateral).max() > 0.01) == (case == "arc")  # (the turn's swings bowed, and only they)
        t = np.linspace(track.stances[0].t_on - 0.5, track.stances[-1].t_off + 0.5, 4001)
        got, want = track.evaluate(t), _foot_pose_by_definition(track, t)
        assert np.array_equal(got.in_swing, want.in_swing) and np.any(got.in_swing) and not np.all(got.in_swing)
        assert np.array_equal(np.isnan(got.swing_phase), np.isnan(want.swing_phase))
        np.testing.assert_allclose(got.swing_phase[got.in_swing], want.swing_phase[got.in_swing], rtol=0, atol=1e-13)
        for name in ("ankle_pos", "foot_rot", "toe_rot", "pitch", "hang"):
            np.testing.assert_allclose(getattr(got, name), getattr(want, name), rtol=0, atol=1e-13, err_msg=f"{side} {name}")
        # planned contacts: the heel line from heel strike to heel off, the rest from foot flat
        # to toe off, the first stance from the start and the last to the end
        sts, heel, fore = track.stances, np.zeros(t.size, bool), np.zeros(t.size, bool)
        for k, s in enumerate(sts):
            lo, hi = (-np.inf if k == 0 else s.t_on), (np.inf if k == len(sts) - 1 else s.t_off)
            heel |= (t >= lo) & (t <= (s.t_heel_off if k < len(sts) - 1 else hi))
            fore |= (t >= (s.t_flat if k else lo)) & (t <= hi)
        for name, c in track.contact(t).items():
            np.testing.assert_array_equal(c, heel if name in track.model.heel_line else fore, err_msg=name)


def test_upper_body_keys_are_the_style_rotations(rig):
    # the compiled posing against the rotations written out with humanoid.quat: root and
    # pelvis as given, the spine's twist (by the thorax's own signal) and lean, arms opposite
    # the legs, fingers curled, the head facing the heading, keeping its share of the trunk's
    # own turn (scipy's slerp from the identity, an independent oracle) and nodding
    from scipy.spatial.transform import Rotation, Slerp

    from generators.walk import upper_body
    from generators.walk.generate import _Body, WalkOptions as Opts
    from humanoid import quat

    rng = np.random.default_rng(61)
    body, opts = _Body(rig), Opts()
    F = 40
    q_root = quat.normalize(rng.normal(size=(F, 4)) * [5, 0.2, 1, 0.2])
    q_sacro = quat.normalize(rng.normal(size=(F, 4)) * [5, 0.2, 1, 0.2])
    s, lean, heading = rng.uniform(-1.2, 1.2, F), rng.uniform(0, 0.1, F), rng.uniform(-3, 3, F)
    thorax, nod = rng.uniform(-1.2, 1.2, F), rng.uniform(-0.05, 0.05, F)
    joints = dict(sacro=body.sacro, head=body.head, twist=body.spine_twist, lean=body.lean,
                  neck_chain=[j for j in rig.chain(int(rig.parents[body.head]))[::-1][1:]],
                  shoulder=(body.shoulder["left"], body.shoulder["right"]), elbow=(body.elbow["left"], body.elbow["right"]),
                  fingers=(body.fingers["left"], body.fingers["right"]))
    style = {k: getattr(opts, k) for k in ("thorax_rotation", "arm_swing", "arm_abduction", "elbow_flexion",
                                           "elbow_swing", "finger_curl", "head_follow")}
    assert 0 < style["head_follow"] < 1
    got = upper_body.upper_body_keys(rig.rest_rotation, q_root, q_sacro, s, lean, heading, joints, style, thorax=thorax, nod=nod)
    x, y, z = np.eye(3)
    want = np.broadcast_to(rig.rest_rotation, got.shape).copy()
    want[:, 0], want[:, body.sacro] = q_root, q_sacro
    for j in body.spine_twist:
        want[:, j] = quat.from_axis_angle(y, opts.thorax_rotation * thorax / len(body.spine_twist))
    for j in body.lean:
        want[:, j] = quat.mul(quat.from_axis_angle(x, lean / len(body.lean)), want[:, j])
    for side, sign in (("left", 1.0), ("right", -1.0)):
        flex = -sign * opts.arm_swing * s
        want[:, body.shoulder[side]] = quat.mul(quat.from_axis_angle(x, -flex), quat.from_axis_angle(z, sign * opts.arm_abduction))
        elbow = np.maximum(opts.elbow_flexion + opts.elbow_swing * flex / opts.arm_swing, 0.0)
        want[:, body.elbow[side]] = quat.from_axis_angle(x, -elbow)
        want[:, body.fingers[side]] = quat.from_axis_angle(z, -sign * opts.finger_curl)
    np.testing.assert_allclose(np.delete(got, body.head, axis=1), np.delete(want, body.head, axis=1), atol=1e-15)
    world, _ = rig.fk(got, np.zeros((F, 3)))
    rest_world, _ = rig.rest_pose()
    neck = int(rig.parents[body.head])
    yaw = quat.from_axis_angle(y, heading)
    turn = quat.mul(quat.conj(yaw), quat.mul(world[:, neck], quat.conj(rest_world[neck])))  # the trunk's own turn
    share = np.array([Slerp([0.0, 1.0], Rotation.from_quat([[1.0, 0, 0, 0], q], scalar_first=True))(style["head_follow"])
                      .as_quat(scalar_first=True) for q in turn])
    head = quat.mul(quat.mul(yaw, share), quat.from_axis_angle(x, nod))
    assert np.max(quat.angle_between(world[:, body.head], head)) < 1e-12
    # without a share and a nod: level and facing the heading
    style0 = dict(style, head_follow=0.0)
    world0, _ = rig.fk(upper_body.upper_body_keys(rig.rest_rotation, q_root, q_sacro, s, lean, heading, joints, style0), np.zeros((F, 3)))
    assert np.max(quat.angle_between(world0[:, body.head], yaw)) < 1e-12


# ---------------------------------------------------------------------------
# the foot tracks' motion written out in numpy over all frames: the definition the compiled
# evaluation (kernels.foot_track) is held to
# ---------------------------------------------------------------------------


def _foot_pose_by_definition(track, t):
    from generators.walk.tracks import _STEP_UP, FootPose, _rx, _ry, lift_bumps
    from humanoid import quat

    m, tb = track.model, track._table()

    def smoothstep(x):
        return x * x * (3 - 2 * x)

    def pivot_pose(anchor, heading, pivot_off, pitch, pitch_rate):
        # ankle position and velocity of the rear foot pitched toe-up by `pitch`, pivoting about `pivot_off`
        ry = _ry(heading)
        r = quat.rotate(_rx(-pitch), m.ankle_off - pivot_off)
        w = -np.asarray(pitch_rate, dtype=np.float64)  # ω × r with ω = (−rate, 0, 0)
        return anchor + quat.rotate(ry, pivot_off + r), quat.rotate(ry, np.stack((np.zeros_like(w), -w * r[..., 2], w * r[..., 1]), -1))

    def heel_strike(k, t):  # toe-up pitch and rate while the foot rolls down about its heel line
        d = np.maximum(tb["flat"][k] - tb["on"][k], 1e-9)
        tau = np.clip((t - tb["on"][k]) / d, 0.0, 1.0)
        theta = track.heel_strike_pitch * tb["roll_in"][k]
        return theta * (1 - tau) ** 2, -2 * theta * (1 - tau) / d

    def heel_off(k, t):  # heel-up pitch and rate about the ball joint; at rest at toe off before a step up
        d = np.maximum(tb["off"][k] - tb["ho"][k], 1e-9)
        tau = np.clip((t - tb["ho"][k]) / d, 0.0, 1.0)
        theta = track.toe_off_pitch * tb["roll_out"][k]
        soft = tb["soft"][k]
        c, e = tb["roll_shape"][k, 0], tb["roll_shape"][k, 1]  # θ (c τ² + e τ³ + (1 − c − e) τ⁴), fitted to the body
        q = 1.0 - c - e
        pitch = np.where(soft, -theta * tau * tau * (3 - 2 * tau), -theta * (c * tau**2 + e * tau**3 + q * tau**4))
        return pitch, np.where(soft, -6 * theta * tau * (1 - tau), -theta * (2 * c * tau + 3 * e * tau**2 + 4 * q * tau**3)) / d

    def hermite(u, y0, m0, y1, m1):  # (the slopes per unit u)
        return (2 * u**3 - 3 * u**2 + 1) * y0 + (u**3 - 2 * u**2 + u) * m0 + (-2 * u**3 + 3 * u**2) * y1 + (u**3 - u**2) * m1

    lowest = np.radians(2.0) - m.toe_dorsiflexion  # (the most heel-up a swinging foot pitches: 2° inside the toes' range)

    def pitch_profile(tau, p0, m0, p1, m1):  # cubic Hermite pieces through (0, p0, m0), (0.5, 0, p1 − p0), (1, p1, m1) ...
        first = tau <= 0.5
        a, b = np.where(first, p0, 0.0), np.where(first, 0.0, p1)
        ma, mb = np.where(first, m0, p1 - p0), np.where(first, p1 - p0, m1)
        u = np.where(first, tau, tau - 0.5) / 0.5
        out = hermite(u, a, 0.5 * ma, b, 0.5 * mb)
        # ... but a first half dipping below `lowest` (found here by sampling it) comes to rest there
        # instead: a monotone piece to (τb, lowest, 0), τb = 3 (lowest − p0) / m0, then on to level
        lo_first = np.min(hermite(np.linspace(0, 1, 4001)[:, None], p0, 0.5 * m0, 0.0, 0.5 * (p1 - p0)), axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            tb_ = 3.0 * (lowest - p0) / m0
        rest = first & (m0 < 0) & (lowest < p0) & (lo_first < lowest) & (tb_ < 0.45)
        with np.errstate(divide="ignore", invalid="ignore"):
            one = hermite(tau / tb_, p0, m0 * tb_, lowest, 0.0)
            two = hermite((tau - tb_) / (0.5 - tb_), lowest, 0.0, 0.0, (p1 - p0) * (0.5 - tb_))
        return np.where(rest, np.where(tau <= tb_, one, two), out)

    def swing(k, t):
        a, b = k, k + 1
        t_off, t_on = tb["off"][a], tb["on"][b]
        T_sw = (t_on - t_off)[:, None]
        tau = (t - t_off) / T_sw[:, 0]
        p0, r0 = heel_off(a, t_off)
        p1, r1 = heel_strike(b, t_on)
        P0, V0 = pivot_pose(tb["anchor"][a], tb["heading"][a], m.mtp_off, p0, r0)
        P1, V1 = pivot_pose(tb["anchor"][b], tb["heading"][b], m.heel_off, p1, r1)
        u = tau[:, None]  # quintic Hermite: end positions and velocities, zero end accelerations
        h0, h1 = 1 - 10 * u**3 + 15 * u**4 - 6 * u**5, u - 6 * u**3 + 8 * u**4 - 3 * u**5
        h4, h5 = -4 * u**3 + 7 * u**4 - 3 * u**5, 10 * u**3 - 15 * u**4 + 6 * u**5
        pos = h0 * P0 + h1 * T_sw * V0 + h4 * T_sw * V1 + h5 * P1
        rise = P1[:, 1] - P0[:, 1]
        up = rise > _STEP_UP
        th = np.clip((tau - 0.2) / 0.8, 0, 1)  # a step up: rise first, forward after
        pos[:, [0, 2]] += np.where(up[:, None], (P1 - P0)[:, [0, 2]] * ((10 * th**3 - 15 * th**4 + 6 * th**5)[:, None] - h5), 0.0)
        tv = np.where(up, np.clip(tau / 0.7, 0, 1), np.clip((tau - 0.3) / 0.7, 0, 1))  # stairs: climb early, descend late
        pos[:, 1] += np.where(np.abs(rise) > _STEP_UP, rise * (10 * tv**3 - 15 * tv**4 + 6 * tv**5 - h5[:, 0]), 0.0)
        pos[:, 1] += np.sum(track.lift[a].T * lift_bumps(tau), axis=0)
        if track.lateral is not None:  # the sideways bow: 64 τ³ (1 − τ)³ of the swing's (x, z)
            pos[:, [0, 2]] += track.lateral[a] * (64.0 * tau**3 * (1.0 - tau) ** 3)[:, None]
        soft = tb["soft"][a]
        tp = np.where(soft, np.clip((tau - 0.2) / 0.8, 0, 1), tau)
        scale = np.where(soft, 0.8, 1.0) * T_sw[:, 0]
        pitch = pitch_profile(tp, p0, r0 * scale, p1, r1 * scale)
        dh = (tb["heading"][b] - tb["heading"][a] + np.pi) % (2 * np.pi) - np.pi
        heading = tb["heading"][a] + dh * smoothstep(tau)
        x = pitch - p0 * (1 - smoothstep(np.clip(tau / 0.3, 0, 1)))  # the toes straighten early in the swing ...
        # ... never pointing down while heel-up: max(x, 0) rounded over ε = 0.03 rad by the C² quartic
        e = 0.03
        floor = np.piecewise(x, [x <= 0, (x > 0) & (x < e), x >= e], [0.0, lambda v: v**3 / e**2 - v**4 / (2 * e**3), lambda v: v - e / 2])
        return pos, pitch, heading, x + (1.0 - smoothstep(np.clip((tau - 0.3) / 0.3, 0, 1))) * (floor - x), tau

    T, S = t.size, len(track.stances)
    pos, pitch, heading, toe_pitch, phase = np.empty((T, 3)), np.zeros(T), np.zeros(T), np.zeros(T), np.full(T, np.nan)
    k = np.clip(np.searchsorted(tb["on"], t, side="right") - 1, 0, S - 1)  # stance k, or the swing after it
    in_swing = (t > tb["off"][k]) & (k < S - 1)
    st = ~in_swing
    ks, ts = k[st], t[st]
    hs, ho = ts < tb["flat"][ks], ts > tb["ho"][ks]
    p = np.where(hs, heel_strike(ks, ts)[0], np.where(ho, heel_off(ks, ts)[0], 0.0))
    pos[st] = pivot_pose(tb["anchor"][ks], tb["heading"][ks], np.where(ho[:, None], m.mtp_off, m.heel_off), p, np.zeros_like(p))[0]
    pitch[st], heading[st], toe_pitch[st] = p, tb["heading"][ks], np.where(ho, 0.0, p)  # toes flat during heel off
    pos[in_swing], pitch[in_swing], heading[in_swing], toe_pitch[in_swing], phase[in_swing] = swing(k[in_swing], t[in_swing])
    # over a level swing the foot hangs toe-down by the swing's hang × 20° × τ³(1 − τ)⁴ / its peak (at 3/7),
    # and the toes are held up by 12° from 10 % to 35 % of it until 75 %, down by 97 % (smootherstep ramps)
    ks = k[in_swing]
    lv = np.zeros(T, bool)  # (the frames of level swings)
    lv[in_swing] = np.abs(tb["anchor"][ks + 1, 1] - tb["anchor"][ks, 1]) <= _STEP_UP
    hang = np.zeros(T)
    hang[lv] = track.hangs()[k[lv]]
    tau = np.nan_to_num(phase)
    peak = (3 / 7) ** 3 * (4 / 7) ** 4
    down = hang * np.radians(20.0) * tau**3 * (1 - tau) ** 4 / peak

    def ramp(x):
        x = np.clip(x, 0, 1)
        return 10 * x**3 - 15 * x**4 + 6 * x**5

    pitch = pitch - down
    toe_pitch = toe_pitch - down + np.where(lv, np.radians(12.0) * ramp((tau - 0.1) / 0.25) * (1 - ramp((tau - 0.75) / 0.22)), 0.0)
    return FootPose(pos, quat.mul(_ry(heading), _rx(-pitch)), _rx(pitch - toe_pitch), pitch, in_swing, phase, hang)


@pytest.mark.parametrize("dt, z_c, g", [(0.01, 0.9, 9.81), (0.01, 0.9, 1.62), (1 / 240, 0.8, 25.0), (1 / 24, 1.0, 1.0)])
def test_the_preview_servo_s_riccati_solution_is_scipy_s(dt, z_c, g):
    from scipy.linalg import solve_discrete_are

    from generators.walk.com_plan import solve_dare

    A = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([[dt**3 / 6], [dt * dt / 2], [dt]])
    C = np.array([[1.0, 0.0, -z_c / g]])
    At = np.block([[np.eye(1), C @ A], [np.zeros((3, 1)), A]])
    Bt = np.vstack((C @ B, B))
    Q = np.diag([1.0, 0.0, 0.0, 0.0])
    R = np.array([[1e-8]])
    P = solve_dare(At, Bt, Q, R)
    np.testing.assert_allclose(P, solve_discrete_are(At, Bt, Q, R), rtol=1e-9, atol=1e-9 * np.abs(P).max())
    residual = At.T @ P @ At - At.T @ P @ Bt @ np.linalg.solve(R + Bt.T @ P @ Bt, Bt.T @ P @ At) + Q - P
    assert np.abs(residual).max() <= 1e-13 * np.abs(P).max()
    assert np.all(np.abs(np.linalg.eigvals(At - Bt @ np.linalg.solve(R + Bt.T @ P @ Bt, Bt.T @ P @ At))) < 1.0)  # stabilising


def test_the_walk_s_smoothing_is_scipy_s_gaussian_filter():
    from scipy.ndimage import gaussian_filter1d

    from generators.walk.generate import _gaussian

    rng = np.random.default_rng(2)
    for shape, sigma in (((400,), 7.2), ((400, 2), 6.0), ((30, 3), 0.8), ((5,), 3.0)):
        y = rng.normal(size=shape)
        np.testing.assert_allclose(_gaussian(y, sigma), gaussian_filter1d(y, sigma, axis=0, mode="nearest"), rtol=0, atol=1e-14)


# ---------------------------------------------------------------------- what a walk refuses
def _touching(rig):
    """The ankle separation at which two feet side by side (heading 0) just touch: twice the
    sole's medial reach from the ankle, read from the rig's own sole sites."""
    rot, pos = rig.rest_pose()
    sole = [st for st in rig.sites if st.kind == "sole" and st.name.startswith("l_")]
    x = rig.site_positions(rot, pos, sole)[:, 0] - pos[rig.index("l_talocrural"), 0]
    return 2.0 * float(-x.min())


@pytest.mark.parametrize("gap", [0.0, 0.01, 0.02])
def test_footprints_whose_soles_overlap_are_refused(rig, gap):
    """Feet side by side with their ankles ``gap`` apart (the issue's 0–2 cm) stand in each
    other: refused, naming both footprints and the overlap."""
    import humanoid

    s = rig.leg_length() * 0.111 / 0.491
    prints = [fs.Footprint("left", (s, 0.0)), fs.Footprint("right", (-s, 0.0)), fs.Footprint("left", (gap / 2, 0.4)),
              fs.Footprint("right", (-gap / 2, 0.4)), fs.Footprint("left", (s, 0.4))]
    overlap = (_touching(rig) - gap) * 1e3
    with pytest.raises(fs.FootprintError, match=rf"^footprint 3: its sole overlaps footprint 2's by {overlap:.0f} mm"):
        humanoid.walk(footprints=prints, rig=rig)


def test_the_same_footprint_twice_is_refused(rig):
    import humanoid

    s = rig.leg_length() * 0.111 / 0.491
    prints = [fs.Footprint("left", (s, 0.0)), fs.Footprint("right", (-s, 0.0)), fs.Footprint("left", (0.0, 0.4)),
              fs.Footprint("right", (0.0, 0.4)), fs.Footprint("left", (s, 0.4))]
    with pytest.raises(fs.FootprintError, match=r"^footprint 3: its sole overlaps footprint 2's"):
        humanoid.walk(footprints=prints, rig=rig)


def test_soles_just_apart_are_accepted(rig):
    """Standing side by side with the soles 3 mm apart is not an overlap."""
    from generators.walk.generate import _check_soles

    x = (_touching(rig) + 0.003) / 2
    prints = [fs.Footprint("left", (x, 0.0)), fs.Footprint("right", (-x, 0.0)), fs.Footprint("left", (x, 0.45)),
              fs.Footprint("right", (-x, 0.9)), fs.Footprint("left", (x, 0.9))]
    _check_soles(fs.plan_footprints(prints, fs.GaitParams.default_for(rig.leg_length())), rig)
    x = (_touching(rig) - 0.003) / 2
    prints[:2] = [fs.Footprint("left", (x, 0.0)), fs.Footprint("right", (-x, 0.0))]
    with pytest.raises(fs.FootprintError, match=r"^footprint 1: its sole overlaps footprint 0's by 3 mm"):
        _check_soles(fs.plan_footprints(prints, fs.GaitParams.default_for(rig.leg_length())), rig)


@pytest.mark.parametrize("fps, ok", [(23.9, False), (24.0, True), (240.0, True), (240.1, False), (float("nan"), False)])
def test_the_frame_rate_envelope(fps, ok):
    if ok:
        WalkOptions(fps=fps)
    else:
        with pytest.raises(ValueError, match=r"^fps is .*; a walk is made at 24–240 frames per second"):
            WalkOptions(fps=fps)


@pytest.mark.parametrize("height, ok", [(1.39, False), (1.4, True), (2.2, True), (2.21, False)])
def test_the_stature_envelope(height, ok):
    import humanoid
    import rigs

    skel = rigs.load("default", height=height)
    assert skel.stature() == pytest.approx(height)
    if ok:
        plan = fs.plan_path(fs.Straight(steps=3), leg_length=skel.leg_length())
        generate_walk(plan, skel)
    else:
        with pytest.raises(ValueError, match=r"stands .* tall; a walk is made for statures of 1.4–2.2 m"):
            humanoid.walk(steps=3, rig=skel)


def test_a_walk_too_long_to_hold_is_refused_before_it_is_made():
    """Landing times of 1e6 s (a 744-byte file once took 24 GB): refused by its duration, and
    a walk of under three hours but too many frames × joints by its size, both before any
    frame is allocated (tracemalloc: well under a megabyte of new memory)."""
    import tracemalloc

    import humanoid
    from humanoid.limits import LimitError

    far = [fs.Footprint("left", (0.1, 0.0), time=0.0), fs.Footprint("right", (-0.1, 0.0), time=0.0),
           fs.Footprint("left", (0.1, 0.5), time=1e6), fs.Footprint("right", (-0.1, 1.0), time=2e6),
           fs.Footprint("left", (0.1, 1.0), time=4e6)]
    humanoid.walk(steps=3)  # (the modules and the rig loaded first: their memory is not the walk's)
    tracemalloc.start()
    try:
        with pytest.raises(LimitError, match=r"^the walk lasts 4e\+06 s; the limit is 10800 s"):
            humanoid.walk(footprints=far)
        long = [fs.Footprint("left", (0.1, 0.0), time=0.0), fs.Footprint("right", (-0.1, 0.0), time=0.0),
                fs.Footprint("left", (0.1, 0.5), time=9000.0), fs.Footprint("right", (-0.1, 1.0), time=9000.6),
                fs.Footprint("left", (0.1, 1.0), time=9001.2)]
        with pytest.raises(LimitError, match=r"^the walk is 2\d{6} frames at 240 fps × 71 joints = 1.5\d+e\+08; the limit is 24000000"):
            humanoid.walk(footprints=long, fps=240)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_the_planner_keeps_consecutive_soles_apart(data):
    """Whatever path and gait inside the envelope (test_footsteps' strategies), the planner's
    footprints pass the walk's sole-overlap check: it widens the stance of short steps."""
    import rigs

    from generators.walk.generate import _check_soles

    skel = rigs.load("default", height=data.draw(st.floats(1.0, 2.2)))
    leg = skel.leg_length()
    params = data.draw(gaits(leg))
    params = replace(params, step_length=params.step_length * data.draw(st.sampled_from([1.0, 0.3, 0.1])))
    plan = fs.plan_path(data.draw(paths(leg)), params, leg_length=leg)
    _check_soles(plan, skel)


def test_the_toes_never_dip_under_the_ground_after_toe_off():
    # right after toe off the foot still pitches down about the ball: the toes' soft floor used
    # to let them point 1.2° down, the tip 0.8 mm into the floor (swing.ground_clearance failed
    # at 24 fps); sampled densely, every sole point of a swinging foot stays above the ground
    import humanoid

    result = humanoid.walk(steps=6, fps=240, double_support=0.2, cadence=125.6)
    clip = result.clip
    skel = clip.skeleton
    world_rot, world_pos = skel.fk(clip.local_rot, clip.root_translation)
    t = clip.times
    for side, track in result.detail.tracks.items():
        p = "l_" if side == "left" else "r_"
        tips = skel.site_positions(world_rot, world_pos, [s.name for s in skel.sites_of("sole") if s.name.startswith(p)])
        low = tips[..., 1].min(axis=-1)
        for a, b in track.swing_intervals():
            swing = (t > a) & (t < b)
            assert swing.sum() > 20 and low[swing].min() > -1e-9, (side, a, low[swing].min())


def test_a_fast_short_swing_at_240_fps_is_balanced():
    # short fast swings sampled at 240 fps: the full step of the dynamics filter overshot (the
    # legs answer a pelvis shift with a swing of their own) and the passes diverged, the ZMP
    # 657 mm outside its support; a pass worse than the best now halves the step
    import humanoid

    import generators.footsteps as footsteps

    # (a corner of the envelope before it was narrowed to a 1.35 √(gL) swing: the generator still walks it)
    monkey = pytest.MonkeyPatch()
    monkey.setattr(footsteps, "MAX_SWING_SPEED", 1.5)
    try:
        result = humanoid.walk(steps=8, fps=240, double_support=0.45, cadence=99.65)
    finally:
        monkey.undo()
    report = result.report()
    assert report.passed, report.to_table()
    errors = [v for k, v in result.info.items() if k.startswith("zmp_error_pass_")]
    assert min(errors) <= 0.015 and result.info["dynamics_step"] < 1.0  # (it had to shorten its step)


def test_a_small_walker_clears_the_floor_by_a_centimetre():
    # the toes' clearance targets grow with a taller body but do not shrink below the 1.75 m
    # body's: a 1.0 m walker's 6.9 mm target failed the 1 cm norm at a fast cadence (and a
    # 1.4 m one's 9.6 mm would graze it)
    import humanoid

    report = humanoid.walk(steps=8, height=1.4, double_support=0.12, cadence=135.0).report()
    assert report.figure("min_toe_clearance").value >= 1.0 and report.passed, report.to_table()


@pytest.mark.parametrize("pause", [0.0, 3.0])
def test_a_stance_foot_keeps_its_heel_down_until_the_other_foot_has_lifted(pause):
    """A landed foot rolls onto its toes only in the single support on it: measured from the
    clip, its heel sites stay on the ground from foot flat until the other foot's toe off,
    also when a pause in double support lengthens the stance (it rose onto its toes two thirds
    into the stance, both feet still down, and the ZMP planned on its heel was 53 mm outside)."""
    import humanoid

    step, prints = 0.43, []
    for k in range(10):
        side = "left" if k % 2 == 0 else "right"
        z = 0.0 if k < 2 else step * (k - 1)
        prints.append({"side": side, "position": [0.1 if side == "left" else -0.1, z]})
    prints[3]["time"] = 2.2 + pause  # (footprint 3 lands late: footprint 2's stance waits with both feet down)
    r = humanoid.walk(footprints={"footprints": prints})
    rep = r.report()
    assert rep.passed, rep.failures
    fps_, t = r.detail.plan.footprints, r.clip.times
    for i in range(2, len(fps_) - 2):
        heels = [s.name for s in r.detail.tracks[fps_[i].side].model.sole_sites if "heel" in s.name]
        h = r.posed.sites(heels)[..., 1].max(-1)
        lift = fps_[i - 1].toe_off  # the other foot leaves the ground
        down = (t >= fps_[i].time + 0.5 * (lift - fps_[i].time)) & (t <= lift)
        assert down.any() and h[down].max() < 1e-3, (i, h[down].max())
