"""The walk's style knobs (generators/walk/style.py): at each end of each documented range every
check holds, on the walk's own report and, on level ground, on the exported file read back as
a file from elsewhere is (humanoid.survey, under the gravity the file says);
each knob moves what it says it moves, measured on the exported file; the footprint file's gait
block, the command line and the Python API give the same walk; and out of range is refused."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import humanoid
from generators import footsteps as fs
from generators.walk.generate import WalkOptions
from generators.walk.style import ANGLES, FIELDS, RANGES, GaitStyle
from humanoid import cycle
from humanoid.files import read_clip
from humanoid.posed import PosedClip
from humanoid.survey import survey

WALKS = {
    "straight": dict(steps=10),
    "arc": dict(path="arc:90,2"),
    "moon": dict(steps=8, gravity=1.62),
    "stairs": dict(footprints="generators/examples/stairs_example.json"),
    "f150": dict(steps=10, rig="default_female", height=1.50),
    "m195": dict(steps=10, height=1.95),
}
ENDS = [(k, i) for k in FIELDS for i in (0, 1)]


def read_clip_gravity(path):
    return read_clip(path).skeleton.meta["gravity"]  # (the file says what gravity it was made under)


def _exported(r, tmp_path, name):
    return read_clip(r.write(tmp_path / f"{name}.usda", skin=False))


@pytest.mark.parametrize("walk", list(WALKS))
@pytest.mark.parametrize("knob,end", ENDS, ids=[f"{k}-{'lo' if i == 0 else 'hi'}" for k, i in ENDS])
def test_every_check_holds_at_each_end_of_each_range(walk, knob, end, tmp_path):
    kw = WALKS[walk]
    r = humanoid.walk(**kw, **{knob: RANGES[knob][end]})
    rep = r.report()
    assert rep.passed, rep.failures
    if walk == "stairs":  # (the survey of a file from elsewhere assumes a flat floor)
        return
    sv = survey(_exported(r, tmp_path, walk), g=read_clip_gravity(tmp_path / f"{walk}.usda"))
    assert sv.report.passed, sv.report.failures


def test_a_short_footprint_walk_leaning_forward_passes(tmp_path):
    # (six footprints at trunk_lean 8°: the lean's rise and fall at the start and the stop read
    # 4.3° of trunk pitch peak to peak over its two cycles, which failed the walk while that row
    # was a check)
    doc = tmp_path / "lean.json"
    doc.write_text(json.dumps(_footprint_doc(bounce=0.7, trunk_lean=8.0)))
    for bounce in (None, 1.2):
        r = humanoid.walk(footprints=str(doc), bounce=bounce)
        assert r.report().passed, r.report().failures


@pytest.mark.parametrize("end", [0, 1], ids=["all-lo", "all-hi"])
def test_every_check_holds_with_every_knob_at_one_end(end, tmp_path):
    for walk in ("straight", "arc", "moon"):
        r = humanoid.walk(**WALKS[walk], style=GaitStyle(**{k: RANGES[k][end] for k in FIELDS}))
        assert r.report().passed, (walk, r.report().failures)


# ---------------------------------------------------------------------- what each knob moves
def _cycle(r, tmp_path, name):
    clip = _exported(r, tmp_path, name)
    return clip, cycle.clip_cycle(clip)


def _ptp(c, name):
    return math.degrees(float(np.ptp(c.mean(name))))


@pytest.fixture(scope="module")
def normal(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("style")
    r = humanoid.walk(steps=12)
    return (r,) + _cycle(r, tmp, "normal")


def test_arm_swing_scales_the_shoulders_swing(normal, tmp_path):
    _, _, c0 = normal
    base = _ptp(c0, "shoulder")
    _, still = _cycle(humanoid.walk(steps=12, arm_swing=0.0), tmp_path, "still")
    _, march = _cycle(humanoid.walk(steps=12, arm_swing=1.6), tmp_path, "march")
    assert _ptp(still, "shoulder") < 0.2 * base  # (what is left: the trunk's own pitch and turn)
    assert 1.45 * base <= _ptp(march, "shoulder") <= 1.75 * base
    elbow = lambda c: _ptp(c, "elbow")  # noqa: E731 (the elbow bends more in the forward swing)
    assert elbow(still) < 0.3 * elbow(c0) < elbow(march)


def test_trunk_lean_leans_the_trunk_forward(tmp_path):
    _, up = _cycle(humanoid.walk(steps=12, trunk_lean=0.0), tmp_path, "up")
    _, bent = _cycle(humanoid.walk(steps=12, trunk_lean=math.radians(10)), tmp_path, "bent")
    mean = lambda c: math.degrees(float(np.mean(c.mean("trunk_pitch"))))  # noqa: E731
    # (the knob bends the lumbar spine by 10°; the trunk line, hips to the neck's base, pivots on it
    # above the hips, so it leans by less: 6° on the default rig)
    assert 5.0 <= mean(bent) - mean(up) <= 10.0


def _com_excursion(clip):
    """The centre of mass's rise and fall over the steady strides (the middle half of the
    clip), metres: the mean of its per-step peak-to-peak."""
    P = PosedClip(clip.skeleton, clip)
    y = P.com[:, 1]
    n = y.size
    mid = y[n // 4 : 3 * n // 4]
    return float(np.ptp(mid))


def test_bounce_scales_the_rise_and_fall(normal, tmp_path):
    _, clip0, _ = normal
    base = _com_excursion(clip0)
    flat = _com_excursion(_exported(humanoid.walk(steps=12, bounce=0.5), tmp_path, "flat"))
    bouncy = _com_excursion(_exported(humanoid.walk(steps=12, bounce=1.5), tmp_path, "bouncy"))
    assert flat < 0.7 * base and bouncy > 1.2 * base, (flat, base, bouncy)


def test_knee_bend_softens_the_stance_knee(normal, tmp_path):
    _, _, c0 = normal
    _, soft = _cycle(humanoid.walk(steps=12, knee_bend=math.radians(20)), tmp_path, "soft")
    least = lambda c: math.degrees(float(c.mean("knee")[15:46].min()))  # noqa: E731 (mid-stance: 15–45 %)
    assert least(soft) >= 17.0 and least(soft) >= least(c0) + 8.0
    assert math.degrees(float(soft.mean("knee")[0])) >= math.degrees(float(c0.mean("knee")[0])) + 5.0


def _hip_list(clip):
    """Peak to peak of the hip line's tilt from the horizontal (the pelvis's list), degrees."""
    P = PosedClip(clip.skeleton, clip)
    sk = clip.skeleton
    d = P.world_pos[:, sk.index("l_hip")] - P.world_pos[:, sk.index("r_hip")]
    tilt = np.degrees(np.arctan2(d[:, 1], np.hypot(d[:, 0], d[:, 2])))
    n = tilt.size
    return float(np.ptp(tilt[n // 4 : 3 * n // 4]))


def test_hip_sway_scales_the_pelvis_list_and_rotation(normal, tmp_path):
    _, clip0, c0 = normal
    still_clip, still = _cycle(humanoid.walk(steps=12, hip_sway=0.0), tmp_path, "level")
    sway_clip, sway = _cycle(humanoid.walk(steps=12, hip_sway=2.0), tmp_path, "sway")
    assert _hip_list(still_clip) < 0.25 * _hip_list(clip0)
    assert 1.7 * _hip_list(clip0) <= _hip_list(sway_clip) <= 2.3 * _hip_list(clip0)
    assert _ptp(still, "pelvis_yaw") < 0.35 * _ptp(c0, "pelvis_yaw") < _ptp(sway, "pelvis_yaw") / 1.5


def test_the_defaults_written_out_are_the_default_walk(normal):
    r0 = normal[0]
    r = humanoid.walk(steps=12, arm_swing=1.0, trunk_lean=WalkOptions().trunk_lean, bounce=1.0,
                      knee_bend=WalkOptions().min_knee_flexion, hip_sway=1.0)
    assert np.array_equal(r.clip.local_rot, r0.clip.local_rot)
    assert np.array_equal(r.clip.root_translation, r0.clip.root_translation)


# ---------------------------------------------------------------------- one walk, three ways in
_STYLE = {"arm_swing": 1.3, "trunk_lean": 6.0, "bounce": 0.8, "knee_bend": 10.0, "hip_sway": 1.5}


def _footprint_doc(**gait):
    return {"units": {"angle": "deg"}, "gait": dict(cadence=110, **gait), "footprints": [
        {"side": "left", "position": [0.10, 0.0], "heading": 6, "time": 0.0},
        {"side": "right", "position": [-0.10, 0.0], "heading": -6, "time": 0.0},
        {"side": "left", "position": [0.06, 0.6], "heading": 6},
        {"side": "right", "position": [-0.06, 1.2], "heading": -6},
        {"side": "left", "position": [0.1, 1.5], "heading": 6},
        {"side": "right", "position": [-0.1, 1.5], "heading": -6}]}


def test_the_file_the_command_and_the_api_give_the_same_walk(tmp_path):
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps(_footprint_doc()))
    styled = tmp_path / "styled.json"
    styled.write_text(json.dumps(_footprint_doc(**_STYLE)))
    radians = {k: math.radians(v) if k in ANGLES else v for k, v in _STYLE.items()}
    by_file = humanoid.walk(footprints=str(styled))
    by_api = humanoid.walk(footprints=str(plain), **radians)
    by_object = humanoid.walk(footprints=str(plain), style=GaitStyle(**radians))
    for r in (by_api, by_object):
        assert np.array_equal(r.clip.local_rot, by_file.clip.local_rot)
        assert np.array_equal(r.clip.root_translation, by_file.clip.root_translation)
    assert not np.array_equal(humanoid.walk(footprints=str(plain)).clip.local_rot, by_file.clip.local_rot)
    out = tmp_path / "cli.usda"
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in _STYLE.items()]
    done = subprocess.run([sys.executable, "-m", "generators", "walk", "--footprints", str(plain), *flags, "-o", str(out), "-q", "--no-skin"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    clip = read_clip(out)
    ref = read_clip(by_file.write(tmp_path / "file.usda", skin=False))
    assert np.allclose(clip.local_rot, ref.local_rot, atol=1e-6) and np.allclose(clip.root_translation, ref.root_translation, atol=1e-6)


def test_the_command_line_overrides_the_file(tmp_path):
    doc = tmp_path / "s.json"
    doc.write_text(json.dumps(_footprint_doc(bounce=0.6, arm_swing=0.2)))
    over = humanoid.walk(footprints=str(doc), bounce=1.0)
    ref = humanoid.walk(footprints=str(doc.with_name("s.json")), bounce=1.0, arm_swing=0.2)
    assert np.array_equal(over.clip.local_rot, ref.clip.local_rot)
    assert over.info["style"] == {"arm_swing": 0.2, "bounce": 1.0}


# ---------------------------------------------------------------------- refused
def test_the_file_format_and_the_style_name_the_same_knobs():
    assert FIELDS == fs.STYLE_FIELDS and set(ANGLES) <= set(FIELDS) and set(RANGES) == set(FIELDS)


@pytest.mark.parametrize("knob", FIELDS)
def test_a_knob_outside_its_range_is_refused_naming_it_and_the_range(knob):
    lo, hi = RANGES[knob]
    for bad in (lo - 0.1, hi + 0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=knob) as e:
            GaitStyle(**{knob: bad})
        if math.isfinite(bad):
            assert "within" in str(e.value)
            unit = "°" if knob in ANGLES else ""
            assert f"{math.degrees(hi) if unit else hi:g}{unit}" in str(e.value)
    with pytest.raises(ValueError, match=knob):
        GaitStyle(**{knob: True})


def test_the_command_refuses_a_knob_out_of_range_with_status_2_and_no_file(tmp_path):
    out = tmp_path / "w.usda"
    for flags, says in ((["--bounce", "3"], "bounce is 3; it must be within 0.5–1.5"),
                        (["--trunk-lean", "15"], "trunk_lean is 15°; it must be within 0°–10°"),
                        (["--knee-bend", "nan"], "knee_bend must be a finite number")):
        done = subprocess.run([sys.executable, "-m", "generators", "walk", *flags, "-o", str(out)], capture_output=True, text=True)
        assert done.returncode == 2 and says in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert not out.exists() and not list(tmp_path.iterdir())


def test_a_footprint_file_with_a_knob_out_of_range_is_refused_naming_the_file(tmp_path):
    doc = tmp_path / "bad.json"
    doc.write_text(json.dumps(_footprint_doc(hip_sway=2.5)))
    with pytest.raises(fs.FootprintError, match=r"bad\.json: gait: hip_sway is 2\.5; it must be within 0–2"):
        humanoid.walk(footprints=str(doc))
    doc.write_text(json.dumps(_footprint_doc(arm_swing="lots")))
    with pytest.raises(fs.FootprintError, match="arm_swing"):
        humanoid.walk(footprints=str(doc))
    rad = {**_footprint_doc(knee_bend=0.3), "units": {"angle": "rad"}}
    for fp in rad["footprints"]:
        fp["heading"] = math.radians(fp["heading"])
    doc.write_text(json.dumps(rad))
    assert humanoid.walk(footprints=str(doc)).info["style"] == {"knee_bend": 0.3}
