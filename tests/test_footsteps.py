"""Footprints, footprint files, validation, the footstep planner and gait parameters.

The expectations are the defining conditions (the heading convention, the arc's geometry,
stance = swing + double support, dynamic similarity, the stated limits), not numbers the
code printed.
"""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from generators import footsteps as fs
from generators.footsteps import (
    Arc,
    Footprint,
    FootprintError,
    FootstepPlan,
    GaitParams,
    HermiteCurve,
    Polyline,
    Straight,
    load_footprints,
    load_gait,
    plan_footprints,
    plan_path,
    save_footprints,
    validate,
)
from humanoid.errors import HumanoidError
from humanoid.geometry import wrap_angle

LEG = 0.491 * 1.75  # thigh + shank of the 1.75 m default rig (REFERENCE §2)
EXAMPLES = Path(__file__).resolve().parents[1] / "generators" / "examples"


def _left_of(heading):
    """The character's left at ``heading``, written out from the convention: +X at heading 0."""
    return np.array([math.cos(heading), -math.sin(heading)])


def _doc(rows, **top):
    return {"footprints": rows, **top}


def _walk_rows():
    """A valid hand-made walk: standing pair, four steps, closing pair (no times)."""
    return [
        {"side": "left", "position": [0.10, 0.0], "heading": 6},
        {"side": "right", "position": [-0.10, 0.0], "heading": -6},
        {"side": "left", "position": [0.04, 0.35], "heading": 6},
        {"side": "right", "position": [-0.04, 1.05], "heading": -6},
        {"side": "left", "position": [0.04, 1.75], "heading": 6},
        {"side": "right", "position": [-0.10, 2.10], "heading": -6},
        {"side": "left", "position": [0.10, 2.10], "heading": 6},
    ]


# ---------------------------------------------------------------------- conventions
def test_heading_convention_forward_and_left():
    # heading 0 faces +Z, +90° faces +X; the left at heading 0 is +X
    assert np.allclose(Footprint("left", (0, 0), 0.0).forward, [0, 1])
    assert np.allclose(Footprint("left", (0, 0), math.pi / 2).forward, [1, 0])
    h = 0.7
    fwd = Footprint("left", (0, 0), h).forward
    # left = forward turned +90° about +Y, i.e. the forward of heading h + 90°
    assert np.allclose(Footprint("left", (0, 0), h + math.pi / 2).forward, _left_of(h))
    # right-handed about +Y: (left, up, forward) = (x, y, z) axes, so left × up = forward
    left3 = np.array([_left_of(h)[0], 0, _left_of(h)[1]])
    assert np.allclose(np.cross(left3, [0, 1, 0]), [fwd[0], 0, fwd[1]])


def test_footprint_world_pos_and_frozen_position():
    fp = Footprint("right", [1.0, 2.0], 0.1, height=0.3, time=1.0, duration=0.5)
    assert np.allclose(fp.world_pos, [1.0, 0.3, 2.0])
    assert fp.toe_off == pytest.approx(1.5)
    with pytest.raises(ValueError):
        fp.position[0] = 5.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(side="middle", position=(0, 0)), "side.*'left' or 'right'"),
        (dict(side="left", position=(0, 0, 0)), "position.*two numbers"),
        (dict(side="left", position=(0, float("nan"))), "position.*finite"),
        (dict(side="left", position=(0, 0), heading="north"), "heading.*number"),
        (dict(side="left", position=(0, 0), height=True), "height.*number"),
        (dict(side="left", position=(0, 0), duration=0.0), "duration.*positive"),
        (dict(side="left", position=(0, 0), time=float("inf")), "time.*finite"),
    ],
)
def test_footprint_rejects_bad_fields(kwargs, match):
    with pytest.raises(FootprintError, match=match):
        Footprint(**kwargs)


def test_footprint_error_is_a_humanoid_error():
    assert issubclass(FootprintError, HumanoidError) and issubclass(FootprintError, ValueError)


# ---------------------------------------------------------------------- gait parameters
def test_default_gait_is_normal_adult_walking():
    p = GaitParams.default_for(LEG)
    stature = 1.75
    assert p.step_length == pytest.approx(0.41 * stature, rel=1e-9)  # REFERENCE §4
    assert p.cadence == pytest.approx(117, abs=0.5)
    assert 1.2 <= p.speed <= 1.4
    assert 0.07 <= p.step_width <= 0.10
    assert math.degrees(p.toe_out) == pytest.approx(6)
    assert p.double_support == pytest.approx(0.2)
    assert p.stance_width == pytest.approx(2 * 0.0555 * stature)  # ankles under the hip joint centres
    # 60 % stance, 40 % swing of a 2-step cycle
    assert p.stance_time / (2 * p.step_time) == pytest.approx(0.6)
    assert p.swing_time / (2 * p.step_time) == pytest.approx(0.4)
    assert p.speed == pytest.approx(p.step_length * p.cadence / 60)


def test_froude_scaling_with_gravity():
    earth = GaitParams.default_for(LEG)
    moon = GaitParams.default_for(LEG, gravity=1.62)
    assert moon.cadence == pytest.approx(earth.cadence * math.sqrt(1.62 / 9.81))
    assert moon.step_length == pytest.approx(earth.step_length)
    assert moon.speed == pytest.approx(earth.speed * math.sqrt(1.62 / 9.81))
    assert moon.froude(LEG) == pytest.approx(earth.froude(LEG))
    assert moon.gravity == 1.62


def test_froude_scaling_with_leg_length():
    a, b = GaitParams.default_for(0.8), GaitParams.default_for(0.4)
    assert b.step_length == pytest.approx(a.step_length / 2)  # lengths ∝ L
    assert b.step_width == pytest.approx(a.step_width / 2)
    assert b.cadence == pytest.approx(a.cadence * math.sqrt(2))  # frequency ∝ √(g/L)
    assert b.speed == pytest.approx(a.speed / math.sqrt(2))  # speed ∝ √(gL)
    assert b.froude(0.4) == pytest.approx(a.froude(0.8))


def test_with_speed_keeps_steps_and_sets_cadence():
    p = GaitParams.default_for(LEG).with_speed(1.0)
    assert p.speed == pytest.approx(1.0)
    assert p.step_length == pytest.approx(GaitParams.default_for(LEG).step_length)


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(step_length=-0.5), "step_length must be positive"),
        (dict(cadence=float("nan")), "cadence must be finite"),
        (dict(double_support=0.5), r"double_support is 0.5; the walking envelope is 0.05–0.45"),
        (dict(double_support=0.0), r"double_support is 0; the walking envelope is 0.05–0.45"),
        (dict(double_support=0.049), r"double_support is 0.049; the walking envelope is 0.05–0.45"),
        (dict(step_width=-0.01), "step_width must be >= 0"),
        (dict(toe_out=math.radians(30)), "toe_out of 30° is beyond the limit ±20°"),
        (dict(gravity=0.0), "gravity must be positive"),
        (dict(gravity=0.99), "gravity is 0.99 m/s²; the walking envelope is 1–12 m/s²"),
        (dict(gravity=12.5), "gravity is 12.5 m/s²; the walking envelope is 1–12 m/s²"),
        (dict(cadence=True), "cadence must be a number"),
    ],
)
def test_gait_params_validation(change, match):
    with pytest.raises(ValueError, match=match):
        replace(GaitParams.default_for(LEG), **change)


# ---------------------------------------------------------------------- files
def _same(a: Footprint, b: Footprint, tol=1e-6):
    assert a.side == b.side
    assert np.allclose(a.position, b.position, atol=tol)
    assert a.heading == pytest.approx(b.heading, abs=tol)
    assert a.height == pytest.approx(b.height, abs=tol)
    for name in ("time", "duration"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None)
        if x is not None:
            assert x == pytest.approx(y, abs=tol)


def test_json_round_trip_of_a_plan(tmp_path):
    params = replace(GaitParams.default_for(LEG), cadence=100.0)
    plan = plan_path(Arc(1.0, 2.5, heading=0.3, start=(1, -2)), params, leg_length=LEG)
    path = tmp_path / "walk.json"
    save_footprints(path, plan)
    loaded = load_footprints(path)
    assert len(loaded) == len(plan.footprints)
    for a, b in zip(loaded, plan.footprints):
        _same(a, b)
    gait = load_gait(path, LEG)
    for name in ("step_length", "step_width", "stance_width", "toe_out", "cadence", "double_support", "gravity"):
        assert getattr(gait, name) == pytest.approx(getattr(params, name), rel=1e-9)
    replanned = plan_footprints(loaded, gait, leg_length=LEG)
    validate(replanned.footprints, LEG, gait)
    # one footprint per line, headings in degrees
    text = path.read_text()
    rows = [line for line in text.splitlines() if '"side"' in line]
    assert len(rows) == len(plan.footprints)
    assert json.loads(text)["footprints"][0]["heading"] == pytest.approx(math.degrees(plan.footprints[0].heading))


def test_json_round_trip_of_untimed_footprints(tmp_path):
    fps = load_footprints(_doc(_walk_rows()))
    path = tmp_path / "steps.json"
    save_footprints(path, fps)
    back = load_footprints(path)
    for a, b in zip(back, fps):
        _same(a, b)
    assert all(f.time is None and f.duration is None for f in back)
    assert "gait" not in json.loads(path.read_text())


def test_load_reads_degrees_or_radians():
    deg = load_footprints(_doc(_walk_rows()))
    rows = [dict(r, heading=math.radians(r["heading"])) for r in _walk_rows()]
    rad = load_footprints(_doc(rows, units={"angle": "rad"}))
    assert [f.heading for f in deg] == pytest.approx([f.heading for f in rad])
    assert deg[0].heading == pytest.approx(math.radians(6))


@pytest.mark.parametrize("name", ["footprints_example.json", "stairs_example.json"])
def test_example_files_load_plan_and_validate(name):
    path = EXAMPLES / name
    fps = load_footprints(path)
    params = load_gait(path, LEG)
    validate(fps, LEG, params)
    plan = plan_footprints(fps, params, leg_length=LEG)
    validate(plan.footprints, LEG, params)
    assert plan.start_time == 0.0 and plan.end_time > plan.footprints[-1].time


def test_stairs_example_climbs():
    fps = load_footprints(EXAMPLES / "stairs_example.json")
    heights = [f.height for f in fps]
    assert heights[0] == heights[1] == 0 and heights[-1] == heights[-2] > 0.9
    assert all(b >= a for a, b in zip(heights, heights[1:]))


def test_gait_section_speed_and_defaults():
    p = load_gait(_doc(_walk_rows(), gait={"speed": 1.0, "gravity": 1.62}), LEG)
    assert p.speed == pytest.approx(1.0)
    assert p.step_length == pytest.approx(GaitParams.default_for(LEG).step_length)
    assert p.gravity == 1.62
    assert load_gait(_doc(_walk_rows()), LEG) == GaitParams.default_for(LEG)
    assert load_gait(_doc(_walk_rows(), gait={"toe_out": 10}), LEG).toe_out == pytest.approx(math.radians(10))


def _rows_with(k, **fields):
    rows = _walk_rows()
    rows[k] = {**rows[k], **fields}
    return rows


@pytest.mark.parametrize(
    "rows, match",
    [
        (_rows_with(2, position=[float("nan"), 0.3]), r"^footprint 2: field 'position' must be finite"),
        (_rows_with(3, heading=float("inf")), r"^footprint 3: field 'heading' must be finite"),
        (_rows_with(1, heading="north"), r"^footprint 1: field 'heading' must be a number, got str"),
        (_rows_with(1, side=1), r"^footprint 1: field 'side' must be 'left' or 'right', got 1"),
        (_rows_with(4, position="0.04, 1.75"), r"^footprint 4: field 'position' must be \[x, z\]"),
        (_rows_with(2, time="soon"), r"^footprint 2: field 'time' must be a number"),
        (_rows_with(2, duration=0.0), r"^footprint 2: field 'duration' must be positive"),
        (_rows_with(2, duration=-1.0), r"^footprint 2: field 'duration' must be positive"),
        (_rows_with(5, side="left"), r"^footprint 5: the left foot twice in a row \(footprint 4 is left too\)"),
        ([_walk_rows()[0]], r"need at least two footprints.*got 1"),
        ([], r"need at least two footprints.*got 0"),
    ],
)
def test_load_rejects_bad_footprints(rows, match):
    with pytest.raises(FootprintError, match=match):
        load_footprints(_doc(rows))


def test_unknown_field_names_it_and_lists_the_allowed():
    with pytest.raises(FootprintError, match=r"^footprint 3: unknown field 'headng'; allowed: side, position, heading, height, time, duration$"):
        load_footprints(_doc(_rows_with(3, headng=5)))


@pytest.mark.parametrize("field", ["side", "position"])
def test_missing_required_field(field):
    rows = _walk_rows()
    del rows[2][field]
    with pytest.raises(FootprintError, match=rf"^footprint 2: missing required field '{field}'"):
        load_footprints(_doc(rows))


@pytest.mark.parametrize(
    "doc, match",
    [
        (_doc(_walk_rows(), colour="red"), r"unknown top-level field 'colour'; allowed: format, version"),
        (_doc(_walk_rows(), units={"angle": "grad"}), r"units: angle must be one of deg, rad, got 'grad'"),
        (_doc(_walk_rows(), units={"length": "ft"}), r"units: length must be one of m"),
        (_doc(_walk_rows(), format="bvh"), r"'format' must be 'humanoid-footprints'"),
        ({"steps": []}, r"unknown top-level field 'steps'"),
        ({}, r"'footprints' must be a list"),
        (_doc([1, 2]), r"^footprint 0: must be an object"),
    ],
)
def test_load_rejects_bad_documents(doc, match):
    with pytest.raises(FootprintError, match=match):
        load_footprints(doc)


@pytest.mark.parametrize(
    "gait, match",
    [
        ({"cadance": 100}, r"^gait: unknown field 'cadance'; allowed: step_length, step_width"),
        ({"cadence": 100, "speed": 1.0}, r"^gait: give cadence or speed, not both"),
        ({"cadence": -5}, r"^gait: cadence must be positive"),
        ({"step_width": "wide"}, r"^gait: field 'step_width' must be a number"),
        ({"double_support": 0.7}, r"^gait: double_support is 0.7; the walking envelope is 0.05–0.45"),
    ],
)
def test_load_gait_rejects_bad_gait(gait, match):
    with pytest.raises(FootprintError, match=match):
        load_gait(_doc(_walk_rows(), gait=gait), LEG)


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_doc(_rows_with(2, heading=None))))
    with pytest.raises(FootprintError, match=r"bad\.json: footprint 2: field 'heading' must be a number"):
        load_footprints(path)
    path.write_text("{not json")
    with pytest.raises(FootprintError, match=r"bad\.json: not valid JSON"):
        load_footprints(path)


# ---------------------------------------------------------------------- timing errors
def _timed_rows(times, durations=None):
    rows = _walk_rows()
    for k, t in enumerate(times):
        rows[k]["time"] = t
    for k, d in (durations or {}).items():
        rows[k]["duration"] = d
    return rows


def test_times_must_increase():
    ok = [0.0, 0.0, 0.9, 1.4, 1.9, 2.4, 3.0]
    load_footprints(_doc(_timed_rows(ok)))  # 0 and 1 may share a time
    with pytest.raises(FootprintError, match=r"^footprint 3: field 'time': 0.900 s is not later than footprint 2's 0.900 s"):
        load_footprints(_doc(_timed_rows([0.0, 0.0, 0.9, 0.9, 1.9, 2.4, 3.0])))
    with pytest.raises(FootprintError, match=r"^footprint 4: field 'time'.*strictly increase"):
        load_footprints(_doc(_timed_rows([0.0, 0.0, 0.9, 1.4, 1.2, 2.4, 3.0])))
    with pytest.raises(FootprintError, match=r"^footprint 1: field 'time': 0.000 s is earlier than footprint 0's 0.500 s"):
        load_footprints(_doc(_timed_rows([0.5, 0.0])))


def test_durations_must_leave_support_and_room_to_swing():
    times = [0.0, 0.0, 0.9, 1.4, 1.9, 2.4, 3.0]
    with pytest.raises(FootprintError, match=r"^footprint 2: field 'duration': 0.300 s ends the stance at 1.200 s, not after footprint 3 lands at 1.400 s: no foot would be on the ground"):
        load_footprints(_doc(_timed_rows(times, {2: 0.3})))  # lifts at 1.2 s, footprint 3 lands at 1.4 s
    with pytest.raises(FootprintError, match=r"^footprint 2: field 'duration'.*lands on footprint 4 at 1.900 s: it cannot swing"):
        load_footprints(_doc(_timed_rows(times, {2: 1.2})))
    with pytest.raises(FootprintError, match=r"^footprints 5 and 6 end the walk standing: their stances must end together"):
        load_footprints(_doc(_timed_rows(times, {5: 1.0, 6: 1.0})))


def test_swing_too_fast_for_the_limb():
    # 0.2 s between footfalls: the right foot, down until 0.36 s (a 60 ms hand-over), swings in
    # 0.14 s, under 0.7 √(L/g) ≈ 0.21 s
    times = [0.0, 0.0, 0.3, 0.5, 0.7, 0.9, 1.1]
    fps = load_footprints(_doc(_timed_rows(times, {1: 0.36})))
    limit = 0.7 * math.sqrt(LEG / 9.81)
    with pytest.raises(FootprintError, match=rf"^footprint 3: the swing from footprint 1 takes 0.140 s .*minimum is {limit:.3f} s"):
        plan_footprints(fps, GaitParams.default_for(LEG), leg_length=LEG)
    plan_footprints(fps, GaitParams.default_for(LEG))  # without the leg, only the order is checked


# ---------------------------------------------------------------------- reach and geometry errors
def _geometry_error(rows, match):
    fps = load_footprints(_doc(rows))
    with pytest.raises(FootprintError, match=match):
        validate(fps, LEG)


def test_hand_walk_is_valid():
    validate(load_footprints(_doc(_walk_rows())), LEG)


def test_step_beyond_reach():
    limit = 1.2 * LEG
    _geometry_error(
        _rows_with(3, position=[-0.04, 1.60]),
        rf"^footprint 3: step of 1.253 m from footprint 2 exceeds the reach limit {limit:.3f} m \(1.2 × leg length\) for a leg of {LEG:.3f} m$",
    )


def test_stride_beyond_reach():
    # consecutive steps of 1.0 m (inside 1.2 L) make a 2.0 m stride, beyond 2.2 L = 1.89 m
    rows = [
        {"side": "left", "position": [0.05, 0.0]},
        {"side": "right", "position": [-0.05, 0.0]},
        {"side": "left", "position": [0.05, 0.5]},
        {"side": "right", "position": [-0.05, 1.5]},
        {"side": "left", "position": [0.05, 2.5]},
        {"side": "right", "position": [-0.05, 2.5]},
    ]
    _geometry_error(rows, rf"^footprint 4: stride of 2.000 m from footprint 2 \(the same foot\) exceeds the reach limit {2.2 * LEG:.3f} m")


def test_sideways_step_beyond_reach():
    rows = _rows_with(2, heading=0)
    rows[3] = {**rows[3], "position": [-0.63, 0.35]}
    _geometry_error(
        rows,
        rf"^footprint 3: sideways step of 0.670 m from footprint 2 exceeds the limit {0.7 * LEG:.3f} m \(0.7 × leg length\)",
    )


def test_feet_crossing():
    # the right foot lands 10 cm to the left of the left foot's line (left foot heading 0)
    rows = _rows_with(2, heading=0)
    rows[3] = {**rows[3], "position": [0.14, 1.05]}
    _geometry_error(rows, r"^footprint 3: the right foot crosses over the left foot of footprint 2: it lands 0.100 m to that foot's left.*tolerance 0.021 m")
    # and the left foot to the right of the right foot
    rows = _rows_with(3, heading=0)
    rows[4] = {**rows[4], "position": [-0.09, 1.75]}
    _geometry_error(rows, r"^footprint 4: the left foot crosses over the right foot of footprint 3: it lands 0.050 m to that foot's right")
    # inside the tolerance (1 cm) is accepted
    rows = _rows_with(2, heading=0)
    rows[3] = {**rows[3], "position": [0.05, 1.05]}
    validate(load_footprints(_doc(rows)), LEG)


def test_crossing_is_measured_in_the_previous_footprints_frame():
    # turned 90° (facing +X, left = -Z): the right foot 10 cm on the -Z side of the left foot is crossed
    rows = [
        {"side": "left", "position": [0.0, -0.1], "heading": 90},
        {"side": "right", "position": [0.0, 0.1], "heading": 90},
        {"side": "left", "position": [0.4, -0.04], "heading": 90},
        {"side": "right", "position": [1.1, -0.14], "heading": 90},
        {"side": "left", "position": [1.1, -0.24], "heading": 90},
    ]
    _geometry_error(rows, r"^footprint 3: the right foot crosses over the left foot of footprint 2: it lands 0.100 m")
    rows[3]["position"] = [1.1, 0.04]
    rows[4]["position"] = [1.1, -0.10]
    validate(load_footprints(_doc(rows)), LEG)


def test_turn_beyond_limit():
    _geometry_error(_rows_with(3, heading=-60), r"^footprint 3: turn of -66.0° from footprint 2 exceeds the limit 45° per step$")
    # wrapped: 10° → 350° is a 20° turn to the right, fine
    rows = _rows_with(2, heading=10)
    rows[3] = {**rows[3], "heading": 350}
    validate(load_footprints(_doc(rows)), LEG)


def test_height_change_beyond_limit():
    _geometry_error(
        _rows_with(3, height=0.4),
        rf"^footprint 3: height change of \+0.400 m from footprint 2 exceeds the limit {0.29 * LEG:.3f} m per step",
    )


def test_validate_arguments():
    fps = load_footprints(_doc(_walk_rows()))
    with pytest.raises(ValueError, match="leg_length must be positive"):
        validate(fps, 0.0)
    with pytest.raises(TypeError, match="footprint 1 must be a Footprint"):
        validate([fps[0], {"side": "right"}], LEG)


# ---------------------------------------------------------------------- planned straight walk
@pytest.fixture(scope="module")
def params():
    return GaitParams.default_for(LEG)


def _steps_along(plan, axis=1):
    z = np.array([f.position[axis] for f in plan.footprints])
    return np.diff(z)


def test_straight_steps_semantics(params):
    n = 10
    plan = plan_path(Straight(steps=n), params, leg_length=LEG)
    fps = plan.footprints
    assert len(fps) == n + 2  # the standing pair + N footfalls
    assert [f.side for f in fps] == ["left", "right"] * 6
    steps = _steps_along(plan)
    ell = params.step_length
    assert steps[0] == pytest.approx(0.0, abs=1e-9)  # standing side by side
    assert steps[1] == pytest.approx(ell / 2)  # the first step is half a step
    assert np.allclose(steps[2:-2], ell)  # equal in the middle
    assert steps[-2] == pytest.approx(ell / 2)  # slowing down
    assert steps[-1] == pytest.approx(0.0, abs=1e-9)  # the closing step: side by side
    assert fps[-1].position[1] == pytest.approx((n - 2) * ell)


def test_straight_widths_and_headings(params):
    fps = plan_path(Straight(steps=8), params, leg_length=LEG).footprints
    x = np.array([f.position[0] for f in fps])
    sign = np.array([1 if f.side == "left" else -1 for f in fps])
    assert np.all(sign * x > 0)  # left feet on +X: the left at heading 0
    assert x[0] - x[1] == pytest.approx(params.stance_width)
    assert x[-1] - x[-2] == pytest.approx(-params.stance_width)
    assert np.allclose(np.abs(x[2:-2]), params.step_width / 2)
    assert np.allclose([f.heading for f in fps], sign * params.toe_out)  # toe-out: outward on each side


def test_straight_heading_and_start(params):
    plan = plan_path(Straight(steps=5, heading=math.pi / 2, start=(1.0, 2.0)), params, leg_length=LEG)
    end = 0.5 * (plan.footprints[-1].position + plan.footprints[-2].position)
    assert np.allclose(end, [1.0 + 3 * params.step_length, 2.0])  # heading 90° walks toward +X
    start = 0.5 * (plan.footprints[0].position + plan.footprints[1].position)
    assert np.allclose(start, [1.0, 2.0])
    assert plan.footprints[0].position[1] < 2.0  # facing +X the left is -Z


def test_straight_distance_divides_evenly(params):
    for distance in (0.3, 1.0, 2.5, 7.3):
        plan = plan_path(Straight(distance=distance), params, leg_length=LEG)
        steps = _steps_along(plan)
        assert plan.footprints[-1].position[1] == pytest.approx(distance)
        middle = steps[2:-2]
        if len(middle):
            assert np.allclose(middle, middle[0])
            assert params.step_length / 1.5 < middle[0] <= 1.15 * params.step_length
        assert steps[1] == pytest.approx(steps[-2])


def test_standing_pairs_match_the_default_rigs_rest_pose():
    import rigs

    skel = rigs.load("default", height=1.75, mass=70)
    leg = sum(float(np.linalg.norm(skel.rest_translation[skel.index(j)])) for j in ("l_knee", "l_talocrural"))
    assert leg == pytest.approx(LEG)
    _, world_pos = skel.rest_pose()
    plan = plan_path(Straight(steps=4), leg_length=leg)
    for fp in plan.footprints[:2]:  # ankles under the hip joint centres, as the rig stands at rest
        ankle = world_pos[skel.index(fp.side[0] + "_talocrural")]
        assert np.allclose(fp.position, ankle[[0, 2]], atol=1e-9)


def test_start_side_right(params):
    fps = plan_path(Straight(steps=4), params, leg_length=LEG, start_side="right").footprints
    assert [f.side for f in fps] == ["right", "left"] * 3


def test_two_steps_is_a_half_step_and_the_closing_one(params):
    fps = plan_path(Straight(steps=2), params, leg_length=LEG).footprints
    assert len(fps) == 4
    assert fps[2].position[1] == fps[3].position[1] == pytest.approx(params.step_length / 2)


def test_straight_timing(params):
    plan = plan_path(Straight(steps=12), params, leg_length=LEG, start_time=2.0)
    fps = plan.footprints
    T, d = params.step_time, params.double_support
    t = np.array([f.time for f in fps])
    assert t[0] == t[1] == 2.0 == plan.start_time
    assert np.all(np.diff(t[1:]) > 0)
    assert np.allclose(np.diff(t[2:-1]), T)  # the cadence in the middle
    assert t[2] - t[1] > T and t[-1] - t[-2] > T  # slower first and last steps
    assert plan.end_time - t[-1] == pytest.approx(fs.SETTLE * T)
    assert fps[-1].toe_off == pytest.approx(fps[-2].toe_off)  # both stand until the end
    for k in range(len(fps) - 2):
        swing = fps[k + 2].time - fps[k].toe_off  # next landing of that foot − its toe off
        assert swing > 0
        assert fps[k].toe_off > fps[k + 1].time  # the other foot is down before this one lifts
    # a steady step: stance (1 + d) T, swing (1 - d) T, stance + swing = the cycle 2 T
    for k in range(3, len(fps) - 4):
        stance = fps[k].duration
        swing = fps[k + 2].time - fps[k].toe_off
        assert stance == pytest.approx((1 + d) * T)
        assert swing == pytest.approx((1 - d) * T)
        assert stance + swing == pytest.approx(fps[k + 2].time - fps[k].time)
    # double support measured over the middle cycles: both feet down d of the time
    t0, t1 = fps[4].time, fps[8].time  # two full cycles
    grid = np.linspace(t0, t1, 40001)[:-1]
    both = np.mean([len(plan.support_at(x)) == 2 for x in grid[::10]])
    assert both == pytest.approx(d, abs=2e-3)


def test_support_and_intervals(params):
    plan = plan_path(Straight(steps=6), params, leg_length=LEG)
    for x in np.linspace(plan.start_time, plan.end_time, 500):
        assert 1 <= len(plan.support_at(x)) <= 2  # a walk: never airborne, never more than two
    assert plan.support_at(plan.start_time) == (0, 1)
    assert plan.support_at(plan.end_time) == (6, 7)
    with pytest.raises(ValueError, match="outside the plan"):
        plan.support_at(plan.end_time + 0.1)
    fps = plan.footprints
    assert [k for k, f in enumerate(fps) if f.side == "left"] == [0, 2, 4, 6]
    assert [k for k, f in enumerate(fps) if f.side == "right"] == [1, 3, 5, 7]
    for a, b in zip(fps, fps[2:]):  # each foot: stance, swing (footprint k to k + 2), stance ...
        assert a.side == b.side and a.toe_off < b.time


def test_footstep_plan_requires_complete_timing(params):
    fps = load_footprints(_doc(_walk_rows()))
    with pytest.raises(FootprintError, match="footprint 0: field 'time' is missing"):
        FootstepPlan(tuple(fps), params)
    plan = plan_footprints(fps, params, leg_length=LEG)
    assert isinstance(plan.footprints, tuple)


def test_plan_footprints_keeps_given_times_and_fills_the_rest(params):
    rows = _walk_rows()
    rows[3]["time"] = 2.0
    rows[3]["duration"] = 0.6
    plan = plan_footprints(load_footprints(_doc(rows)), params, leg_length=LEG)
    assert plan.footprints[3].time == 2.0 and plan.footprints[3].duration == 0.6
    assert plan.footprints[4].time == pytest.approx(2.0 + params.step_time)


def test_planner_rejects_params_outside_the_walking_envelope():
    too_long = replace(GaitParams.default_for(LEG), step_length=1.2 * LEG)
    with pytest.raises(ValueError, match=r"^step_length is 1.031 m; the walking envelope ends at 0.859 m"):
        plan_path(Straight(steps=6), too_long, leg_length=LEG)


@pytest.mark.parametrize("g", [1.0, 1.62, 9.81, 12.0])
@pytest.mark.parametrize("leg", [0.69, 0.86, 1.08])  # statures of 1.4, 1.75 and 2.2 m
def test_the_walking_envelope_scales_by_dynamic_similarity(g, leg):
    """Each limit of GaitParams.check sits where its defining condition says, at every leg and
    gravity: the cadence range scales with √(g/L), the steady swing's mean foot speed is
    MAX_SWING_SPEED √(gL), the double support lasts MIN_DOUBLE_SUPPORT √(L/g); together they keep the speed under
    Froude 0.5 (the walk–run transition)."""
    base = GaitParams.default_for(leg, gravity=g)
    base.check(leg)
    f = math.sqrt(g / leg)
    lo, hi = 60.0 * f / math.sqrt(9.81 / 0.86), 150.0 * f / math.sqrt(9.81 / 0.86)
    for cadence, ok in ((lo * 0.998, False), (lo * 1.001, True), (hi * 0.999, True), (hi * 1.002, False)):
        p = replace(base, step_length=0.3 * leg, cadence=cadence)
        if ok:
            p.check(leg)
        else:
            with pytest.raises(ValueError, match=r"^cadence is .* steps/min; the walking envelope is"):
                p.check(leg)
    # the steady swing: stride 2ℓ in (1 - d) T at most MAX_SWING_SPEED √(gL)
    for d in (0.2, 0.45):
        c_max = fs.MAX_SWING_SPEED * math.sqrt(g * leg) * (1 - d) * 60.0 / (2 * base.step_length)
        replace(base, double_support=d, cadence=c_max * 0.999).check(leg)
        with pytest.raises(ValueError, match=r"leaves the swing .* beyond the .* a walking foot reaches"):
            replace(base, double_support=d, cadence=c_max * 1.001).check(leg)
    # the double support: d T at least MIN_DOUBLE_SUPPORT √(L/g)
    c_max = 60.0 * 0.05 / (fs.MIN_DOUBLE_SUPPORT * math.sqrt(leg / g))
    p = replace(base, step_length=0.3 * leg, double_support=0.05)
    replace(p, cadence=min(c_max, hi) * 0.999).check(leg)
    if c_max < hi:
        with pytest.raises(ValueError, match=r"ms with both feet down; the weight's hand-over takes at least"):
            replace(p, cadence=c_max * 1.001).check(leg)
    # the fastest walk the envelope allows, at full steps
    best = 0.0
    for d in np.linspace(0.05, 0.45, 81):
        for cadence in np.linspace(lo, hi, 91):
            p = replace(base, step_length=leg, double_support=float(d), cadence=float(cadence))
            try:
                p.check(leg)
            except ValueError:
                continue
            best = max(best, p.speed)
    assert best**2 / (g * leg) <= 0.5


def test_footprints_too_fast_for_a_walking_foot_are_refused():
    params = GaitParams.default_for(LEG)
    fps = [Footprint("left", (0.1, 0.0)), Footprint("right", (-0.1, 0.0), time=0.0, duration=1.3),
           Footprint("left", (0.1, 0.8), time=1.0), Footprint("right", (-0.1, 1.6), time=1.6),
           Footprint("left", (0.1, 1.6), time=2.2)]
    # the right foot covers 1.6 m in the 0.3 s between its toe off and its landing
    with pytest.raises(FootprintError, match=r"^footprint 3: the swing from footprint 1 covers 1.600 m in 0.300 s "
                                             r"\(5.33 m/s\), faster than a walking foot: the limit is 3.92 m/s"):
        plan_footprints(fps, params, leg_length=LEG)
    # both feet down for 10 ms: the left foot lands at 1.0 s, the right lifts at 1.01 s
    fps = [Footprint("left", (0.1, 0.0), time=0.0, duration=0.6), Footprint("right", (-0.1, 0.0), time=0.0, duration=1.01),
           Footprint("left", (0.1, 0.5), time=1.0), Footprint("right", (-0.1, 1.0), time=1.6),
           Footprint("left", (0.1, 1.0), time=2.2)]
    with pytest.raises(FootprintError, match=r"^footprint 2: both feet are down for 10.0 ms .* takes at least 48.8 ms"):
        plan_footprints(fps, params, leg_length=LEG)


# ---------------------------------------------------------------------- arcs
def _middle(fps):
    return fps[2:-2]


@pytest.mark.parametrize("angle", [math.pi / 2, -math.pi / 2, 2 * math.pi])
@pytest.mark.parametrize("radius", [0.6, 3.0])
def test_arc_geometry(params, angle, radius):
    arc = Arc(angle, radius, heading=0.4, start=(0.5, -1.0))
    fps = plan_path(arc, params, leg_length=LEG).footprints
    # the centre: on the left of the start for a left turn (angle > 0)
    centre = np.array([0.5, -1.0]) + math.copysign(radius, angle) * _left_of(0.4)
    assert np.allclose(arc.center, centre)
    inner = "left" if angle > 0 else "right"
    w = params.step_width
    along = np.abs(np.diff(np.unwrap([math.atan2(*(f.position - centre)) for f in fps]))) * radius
    for k, f in enumerate(fps[2:-2], start=2):
        r = np.linalg.norm(f.position - centre)
        half = (radius - r) if f.side == inner else (r - radius)
        if min(along[k - 1], along[k]) >= 0.36 * LEG:  # steps longer than a sole: the gait's own width
            assert half == pytest.approx(w / 2, abs=1e-5)
        else:  # soles that would stand side by side: wider, to a sole's width and its margin at most
            assert w / 2 - 1e-5 <= half <= (0.112 + 0.02) * LEG / 2 + 1e-5
        # the path's heading there: its left points at the centre for a left turn, away for a right
        toward = (centre - f.position) / r * (1 if angle > 0 else -1)
        tangent = math.atan2(-toward[1], toward[0])  # left(h) = (cos h, -sin h)
        sign = 1 if f.side == "left" else -1
        assert wrap_angle(f.heading - sign * params.toe_out - tangent) == pytest.approx(0, abs=1e-6)
    for f in fps[:2] + fps[-2:]:
        assert np.linalg.norm(f.position - centre) == pytest.approx(radius + (0.5 if f.side != inner else -0.5) * params.stance_width, abs=1e-5)
    # it ends where the arc does, facing heading + angle
    end = 0.5 * (fps[-1].position + fps[-2].position)
    end_heading = 0.4 + angle
    expected_end = centre - math.copysign(radius, angle) * _left_of(end_heading)
    assert np.allclose(end, expected_end, atol=1e-5)
    assert wrap_angle(0.5 * (fps[-1].heading + fps[-2].heading) - end_heading) == pytest.approx(0, abs=1e-6)


def test_left_turn_bends_toward_plus_x(params):
    left = plan_path(Arc(math.pi / 2, 2.0), params, leg_length=LEG).footprints
    right = plan_path(Arc(-math.pi / 2, 2.0), params, leg_length=LEG).footprints
    end_l = 0.5 * (left[-1].position + left[-2].position)
    end_r = 0.5 * (right[-1].position + right[-2].position)
    assert np.allclose(end_l, [2.0, 2.0], atol=1e-5)  # facing +Z, a left turn goes toward +X (the left)
    assert np.allclose(end_r, [-2.0, 2.0], atol=1e-5)
    assert np.allclose(left[-1].forward + right[-1].forward, [0, 0], atol=0.25)  # end facing ±X (± toe-out)
    assert left[-1].forward[0] > 0.9 and right[-1].forward[0] < -0.9
    # the walk heading increases through a left turn
    headings = np.array([f.heading for f in left if f.side == "left"])
    assert np.all(np.diff(headings) > 0)


def test_inner_foot_steps_shorter_and_tight_curves_shorten(params):
    def strides(fps, side):
        pts = np.array([f.position for f in _middle(fps) if f.side == side])
        return np.linalg.norm(np.diff(pts, axis=0), axis=1)

    fps = plan_path(Arc(2 * math.pi, 1.0), params, leg_length=LEG).footprints
    assert strides(fps, "left").mean() < strides(fps, "right").mean()  # left turn: left foot inside
    ratio = strides(fps, "left").mean() / strides(fps, "right").mean()
    w = 2 * np.mean([abs(np.linalg.norm(f.position - [1.0, 0.0]) - 1.0) for f in _middle(fps)])  # (short steps widen)
    assert w >= params.step_width - 1e-9
    assert ratio == pytest.approx((1.0 - w / 2) / (1.0 + w / 2), rel=2e-3)

    def path_step(radius):  # mean step along the path (the circle), middle steps
        fps = plan_path(Arc(2 * math.pi, radius), params, leg_length=LEG).footprints
        centre = np.array([radius, 0.0])  # left turn from the origin at heading 0
        polar = np.unwrap([math.atan2(*(f.position - centre)) for f in _middle(fps)])
        return radius * np.mean(np.abs(np.diff(polar)))

    assert path_step(8.0) == pytest.approx(params.step_length, rel=0.15)
    assert path_step(0.5) < 0.5 * params.step_length


def test_arc_tighter_than_minimum_radius(params):
    with pytest.raises(ValueError, match=r"^the path bends with a radius of 0.100 m .*tighter than the planner's minimum 0.215 m"):
        plan_path(Arc(1.0, 0.1), params, leg_length=LEG)
    plan_path(Arc(1.0, fs.MIN_TURN_RADIUS * LEG), params, leg_length=LEG)  # the minimum itself is fine


# ---------------------------------------------------------------------- polylines and Hermite curves
def test_polyline_start_end_and_corner(params):
    pts = [(0, 0), (0, 3), (2, 5), (2, 8)]
    fps = plan_path(Polyline(pts), params, leg_length=LEG).footprints
    validate(fps, LEG, params)
    assert np.allclose(0.5 * (fps[0].position + fps[1].position), [0, 0], atol=1e-6)
    assert np.allclose(0.5 * (fps[-1].position + fps[-2].position), [2, 8], atol=1e-6)
    assert 0.5 * (fps[-1].heading + fps[-2].heading) == pytest.approx(0.0, abs=1e-6)
    # the second segment heads 45° toward +X; some footprints walk it
    assert any(abs(0.5 * (a.heading + b.heading) - math.pi / 4) < 1e-3 for a, b in zip(fps, fps[1:]))


def test_two_point_polyline_is_a_straight(params):
    a = plan_path(Polyline([(0, 0), (3, 0)]), params, leg_length=LEG).footprints
    b = plan_path(Straight(distance=3.0, heading=math.pi / 2), params, leg_length=LEG).footprints
    assert len(a) == len(b)
    for fa, fb in zip(a, b):
        _same(fa, fb, tol=1e-6)


def test_polyline_corner_too_tight(params):
    with pytest.raises(ValueError, match=r"corner at point 1 turns \+170.5°.*under the planner's minimum"):
        plan_path(Polyline([(0, 0), (0, 0.3), (0.05, 0)]), params, leg_length=LEG)
    with pytest.raises(ValueError, match="points 1 and 2 coincide"):
        Polyline([(0, 0), (0, 1), (0, 1)])


def test_hermite_curve_plan(params):
    way = [(0, 0), (0.5, 2), (2, 3.5), (4, 4)]
    curve = HermiteCurve(way)
    fps = plan_path(curve, params, leg_length=LEG).footprints
    validate(fps, LEG, params)
    assert np.allclose(0.5 * (fps[0].position + fps[1].position), way[0], atol=1e-6)
    assert np.allclose(0.5 * (fps[-1].position + fps[-2].position), way[-1], atol=1e-6)
    # every walking footprint is step_width / 2 from the curve
    hp = curve.hermite_path()
    assert np.allclose(hp(hp.times), way)  # through the waypoints
    dense = hp(np.linspace(0, hp.times[-1], 20001))
    for f in _middle(fps):
        assert np.min(np.linalg.norm(dense - f.position, axis=1)) == pytest.approx(params.step_width / 2, abs=2e-3)
    with pytest.raises(ValueError, match="cusp"):
        plan_path(HermiteCurve([(0, 0), (0, 1)], tangents=[(0, 1), (0, -1)]), params, leg_length=LEG)


# ---------------------------------------------------------------------- property: planned paths are valid
legs = st.floats(0.5, 1.1)
gravities = st.sampled_from([1.62, 3.71, 9.81, 12.0])


@st.composite
def gaits(draw, leg):
    g = draw(gravities)
    base = GaitParams.default_for(leg, gravity=g)
    params = replace(
        base,
        step_length=base.step_length * draw(st.floats(0.5, 1.1)),
        step_width=base.step_width * draw(st.floats(0.0, 1.5)),
        toe_out=math.radians(draw(st.floats(0.0, 15.0))),
        double_support=draw(st.floats(0.1, 0.4)),
    )
    try:
        params.check(leg)  # (the walking envelope: what the planner is asked to plan)
    except ValueError:
        assume(False)
    return params


@st.composite
def gentle_points(draw, leg):
    n = draw(st.integers(2, 6))
    heading = draw(st.floats(-math.pi, math.pi))
    pts = [np.array(draw(st.tuples(st.floats(-5, 5), st.floats(-5, 5))))]
    for _ in range(n - 1):
        length = draw(st.floats(1.2, 4.0)) * leg
        pts.append(pts[-1] + length * np.array([math.sin(heading), math.cos(heading)]))
        heading += math.radians(draw(st.floats(-60, 60)))
    return np.array(pts)


@st.composite
def paths(draw, leg):
    kind = draw(st.sampled_from(["straight_steps", "straight_distance", "arc", "polyline", "hermite"]))
    heading = draw(st.floats(-math.pi, math.pi))
    start = draw(st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
    if kind == "straight_steps":
        return Straight(steps=draw(st.integers(2, 25)), heading=heading, start=start)
    if kind == "straight_distance":
        return Straight(distance=draw(st.floats(0.05, 15.0)), heading=heading, start=start)
    if kind == "arc":
        angle = draw(st.floats(0.05, 2 * math.pi)) * draw(st.sampled_from([-1, 1]))
        radius = draw(st.floats(fs.MIN_TURN_RADIUS, 10.0)) * leg
        return Arc(angle, radius, heading=heading, start=start)
    pts = draw(gentle_points(leg))
    return Polyline(pts) if kind == "polyline" else HermiteCurve(pts)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_planned_paths_are_always_valid(data):
    leg = data.draw(legs)
    params = data.draw(gaits(leg))
    path = data.draw(paths(leg))
    side = data.draw(st.sampled_from(["left", "right"]))
    plan = plan_path(path, params, leg_length=leg, start_side=side)
    validate(plan.footprints, leg, params)
    fps = plan.footprints
    assert fps[0].side == side and all(a.side != b.side for a, b in zip(fps, fps[1:]))
    # starts and ends standing: the pairs straddle the path's ends, stance_width apart
    assert np.linalg.norm(fps[0].position - fps[1].position) == pytest.approx(params.stance_width, rel=1e-6)
    assert np.linalg.norm(fps[-1].position - fps[-2].position) == pytest.approx(params.stance_width, rel=1e-6)
    assert fps[0].time == fps[1].time and all(b.time > a.time for a, b in zip(fps[1:], fps[2:]))
    assert fps[-1].toe_off == pytest.approx(fps[-2].toe_off)


def test_running_max_is_scipy_s_maximum_filter():
    from scipy.ndimage import maximum_filter1d

    from generators.footsteps import running_max

    rng = np.random.default_rng(3)
    for n, size in ((1, 1), (1, 5), (10, 3), (100, 7), (5000, 901), (7, 21), (50, 49)):
        x = rng.normal(size=n)
        np.testing.assert_array_equal(running_max(x, size), maximum_filter1d(x, size=size, mode="nearest"))
