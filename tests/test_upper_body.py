"""The walk's upper body (issue 14): its figures measured by construction on a posed rig
(humanoid/cycle.py, humanoid/cycle_events.py), then on the exported files of the walks it is
required on — straight, a 90° arc, an S-curve, the stairs, rigs of 1.50 m and 1.95 m — against
the bands of the issue and of the gait literature (generators/walk/upper_body.py cites them):

* shoulder flexion 35–50° peak to peak near 1.3 m/s, growing with speed; elbows more flexed in
  the forward swing;
* the thorax counter-rotating the pelvis with its own amplitude and a phase lag: never a mirror
  (the correlation −1.000 issue 14 measured), in phase at slow speeds, towards anti-phase fast;
* the head within ±3° of level and of the travel direction, not frozen: nods of a degree or
  two twice per stride, trailing the trunk's rise and fall;
* the trunk pitching 2–4° peak to peak twice per stride;
* no pop in the upper body, every check passing, the CMP–ZMP separation no worse than the walk
  with the old upper body's (a thorax mirroring the pelvis, no trunk pitch, no nods).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import humanoid
import rigs
from humanoid import cycle, cycle_events, quat
from humanoid.files import read_clip
from humanoid.motion import Clip
from humanoid.posed import PosedClip
from humanoid.report import in_band

X, Y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
STAIRS = "generators/examples/stairs_example.json"


def _repo(rel):
    from pathlib import Path

    return str(Path(__file__).resolve().parents[1] / rel)


# ---------------------------------------------------------------------------- by construction
FPS, STRIDE = 100.0, 100  # frames per second, frames per stride (1 s)
P_AMP, T_AMP, PSI = math.radians(4.0), math.radians(3.0), math.radians(130.0)  # pelvis, thorax ±, thorax lag
N_AMP, RISE, D_RISE, NOD_LAG = math.radians(1.0), 0.02, 0.6, 0.06  # nod ±, rise ± (m), rise phase, nod lag (cycles)
TP_AMP, F_AMP, E0, E1 = math.radians(1.5), math.radians(20.0), math.radians(20.0), math.radians(10.0)


def _constructed(strides=4, psi=PSI, t_amp=T_AMP, nod_lag=NOD_LAG):
    """The default rig walking straight along +Z at 1.3 m/s, rising and falling ``RISE`` twice per
    stride; pelvis yaw ``P cos 2πc``, thorax (vl5) yaw ``T cos(2πc − ψ)`` and pitch
    ``TP cos 4πc``, the head held at a nod ``N cos(4πc − D_RISE − 4π NOD_LAG)`` in the world, the
    shoulders flexed ``±F cos 2πc`` (left +), the elbows ``E0 ± E1 cos 2πc``; ``c`` the stride's
    fraction, left heel strikes at c = 0, right at 0.5."""
    sk = rigs.load("default")
    T = strides * STRIDE + 1
    t = np.arange(T) / FPS
    c = t * FPS / STRIDE
    root = np.stack((np.zeros(T), sk.rest_translation[0, 1] + RISE * np.cos(4 * np.pi * c - D_RISE), 1.3 * t), -1)
    local = np.tile(quat.IDENTITY, (T, sk.num_joints, 1))
    ix = sk.index
    local[:, ix("sacroiliac")] = quat.from_axis_angle(Y, P_AMP * np.cos(2 * np.pi * c))
    trunk = quat.mul(quat.from_axis_angle(X, TP_AMP * np.cos(4 * np.pi * c)),
                     quat.from_axis_angle(Y, t_amp * np.cos(2 * np.pi * c - psi)))
    local[:, ix("vl5")] = trunk
    nod = N_AMP * np.cos(4 * np.pi * c - D_RISE - 4 * np.pi * nod_lag)
    local[:, ix("skullbase")] = quat.mul(quat.conj(trunk), quat.from_axis_angle(X, nod))  # (the chain between: identity)
    for side, sign in (("l", 1.0), ("r", -1.0)):
        local[:, ix(f"{side}_shoulder")] = quat.from_axis_angle(X, -sign * F_AMP * np.cos(2 * np.pi * c))
        local[:, ix(f"{side}_elbow")] = quat.from_axis_angle(X, -(E0 + sign * E1 * np.cos(2 * np.pi * c)))
    posed = PosedClip(sk, Clip(sk, t, root, local, FPS))
    hs = {"l": np.arange(0, T, STRIDE), "r": np.arange(STRIDE // 2, T, STRIDE)}
    ev = cycle.Events(hs, {s: h[:-1] + 60 for s, h in hs.items()}, "contacts", "by construction")
    return posed, cycle.gait_cycle(posed, events=ev)


def test_the_upper_body_figures_of_a_constructed_walk_are_its_construction():
    posed, cyc = _constructed()
    ev = {k: v for k, (v, _) in cycle_events.cycle_events(cyc).items()}
    deg = math.degrees
    # the thorax and the pelvis: amplitudes, the relative Fourier phase, the correlation cos ψ of two
    # sinusoids, the circular shift to the counter-rotation (π − ψ of the cycle, in whole percent)
    assert ev["cycle.pelvis_yaw_ptp"] == pytest.approx(2 * deg(P_AMP), abs=0.02)
    assert ev["cycle.thorax_yaw_ptp"] == pytest.approx(2 * deg(T_AMP), abs=0.02)
    assert ev["cycle.thorax_pelvis_amplitude"] == pytest.approx(T_AMP / P_AMP, abs=0.01)
    assert ev["cycle.thorax_pelvis_phase"] == pytest.approx(deg(PSI), abs=0.3)
    assert ev["cycle.thorax_pelvis_correlation"] == pytest.approx(math.cos(PSI), abs=0.01)
    assert ev["cycle.thorax_pelvis_lag"] == pytest.approx(100 * (math.pi - PSI) / (2 * math.pi), abs=1.0)
    # the head: level but for its nods, facing the travel direction; nods twice per stride, trailing the rise
    assert ev["cycle.head_pitch_max_abs"] == pytest.approx(deg(N_AMP), abs=0.02)
    assert ev["cycle.head_pitch_ptp"] == pytest.approx(2 * deg(N_AMP), abs=0.02)
    assert ev["cycle.head_yaw_max_abs"] < 0.01
    assert ev["cycle.head_pitch_per_stride"] == 2.0
    assert ev["cycle.head_pitch_lag"] == pytest.approx(100 * NOD_LAG, abs=0.2)
    # the trunk: the hips' midpoint to vt1, by the rig's forward kinematics
    _, world = posed.skeleton.fk(posed.clip.local_rot, posed.clip.root_translation)
    ix = posed.skeleton.index
    line = world[:, ix("vt1")] - 0.5 * (world[:, ix("l_hip")] + world[:, ix("r_hip")])
    pitch = np.degrees(np.arctan2(line[:, 2], line[:, 1]))[:4 * STRIDE]
    assert ev["cycle.trunk_pitch_ptp"] == pytest.approx(np.ptp(pitch), abs=0.02)
    assert ev["cycle.trunk_pitch_per_stride"] == 2.0
    # the arms: the elbow 2·E1 more flexed at the front of the swing than at its back
    assert ev["cycle.shoulder_flexion_ptp"] == pytest.approx(2 * deg(F_AMP), abs=1.5)
    assert ev["cycle.elbow_forward_minus_back"] == pytest.approx(2 * deg(E1), abs=0.5)


def test_a_mirrored_thorax_and_a_leading_nod_read_as_such():
    """The same walk with the thorax the pelvis negated (ψ = 180°) and the nods ahead of the rise:
    the figures say a mirror (correlation −1, no lag) and a negative lag; the check fails."""
    posed, cyc = _constructed(psi=math.pi, t_amp=P_AMP, nod_lag=-0.05)
    ev = {k: v for k, (v, _) in cycle_events.cycle_events(cyc).items()}
    assert ev["cycle.thorax_pelvis_correlation"] < -0.999 and ev["cycle.thorax_pelvis_lag"] == 0.0
    assert abs(abs(ev["cycle.thorax_pelvis_phase"]) - 180.0) < 0.3
    assert ev["cycle.head_pitch_lag"] == pytest.approx(-5.0, abs=0.2)
    norm = next(n for n in cycle_events.NATURAL_GAIT if n.key == "cycle.thorax_pelvis_correlation")
    assert norm.hard and not in_band(ev[norm.key], norm.band)  # (a check: the report fails)
    assert in_band(_events(_constructed()[1])[norm.key], norm.band)


def _events(cyc):
    return {k: v for k, (v, _) in cycle_events.cycle_events(cyc).items()}


# ---------------------------------------------------------------------------- the walks, from their files
WALKS = {
    "straight": dict(steps=14),
    "arc": dict(path="arc:90,2"),
    "S-curve": dict(path="hermite:0,0;1,3;-1,6;0,9"),
    "stairs": dict(footprints=_repo(STAIRS)),
    "f150": dict(steps=12, rig="default_female", height=1.50),
    "m195": dict(steps=12, height=1.95),
}


def _upper_joints(sk):
    legs = {int(j) for s in "lr" for j in sk.subtree(sk.index(f"{s}_hip"))}
    return [j for j in range(sk.num_joints) if j not in legs]


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """Per walk: the result, the figures of its exported file's mean cycle and of its clip's, and its speed."""
    out = {}
    tmp = tmp_path_factory.mktemp("upper")
    for name, kw in WALKS.items():
        r = humanoid.walk(**kw)
        clip = read_clip(r.write(tmp / f"{name}.usda"))
        on_file = {k: v for k, (v, _) in cycle_events.cycle_events(cycle.clip_cycle(clip, schedule=r.contacts)).items()}
        on_clip = {k: v for k, (v, _) in cycle_events.cycle_events(cycle.clip_cycle(r.clip, schedule=r.contacts)).items()}
        rep = r.report()
        out[name] = dict(r=r, clip=clip, file=on_file, mem=on_clip, report=rep, speed=rep.figure("speed").value)
    return out


@pytest.mark.parametrize("name", list(WALKS))
def test_the_file_measures_as_the_clip(measured, name):
    m = measured[name]
    for k, v in m["mem"].items():
        if v is not None and not k.endswith("_lag"):
            assert m["file"][k] == pytest.approx(v, abs=0.05), k  # (the file holds float rotations)


@pytest.mark.parametrize("name", list(WALKS))
def test_the_thorax_counter_rotates_with_its_own_phase_and_amplitude(measured, name):
    f, v = measured[name]["file"], measured[name]["speed"]
    assert -0.95 < f["cycle.thorax_pelvis_correlation"] < 0.97  # never a mirror, never locked
    assert 15.0 < f["cycle.thorax_pelvis_phase"] < 160.0  # the thorax trails the pelvis
    # (a mirror's amplitude is the pelvis's own, 1.000; the S-curve's turns bring the measured ratio to 1.02)
    assert f["cycle.thorax_pelvis_amplitude"] != pytest.approx(1.0, abs=0.01) or f["cycle.thorax_yaw_ptp"] > 7.0
    if v > 1.1:  # normal speed: counter-rotating, towards anti-phase; 7–10° (thorax) against 8–10° (pelvis)
        assert f["cycle.thorax_pelvis_correlation"] < -0.3
        assert 100.0 < f["cycle.thorax_pelvis_phase"] < 165.0
        assert 6.0 < f["cycle.thorax_yaw_ptp"] < 11.0 and 0.6 < f["cycle.thorax_pelvis_amplitude"] < 1.25
        assert f["cycle.thorax_pelvis_lag"] >= 3.0


def test_the_thorax_comes_in_phase_at_slow_speeds(measured):
    slow = humanoid.walk(steps=10, cadence=80, step_length=0.45)
    f = {k: v for k, (v, _) in cycle_events.cycle_events(cycle.clip_cycle(slow.clip, schedule=slow.contacts)).items()}
    fast = measured["straight"]["file"]
    assert slow.report().figure("speed").value < 0.8
    assert f["cycle.thorax_pelvis_phase"] < fast["cycle.thorax_pelvis_phase"] - 30.0
    assert f["cycle.thorax_pelvis_correlation"] > fast["cycle.thorax_pelvis_correlation"] + 0.3


@pytest.mark.parametrize("name", list(WALKS))
def test_the_head_is_stabilised_not_frozen(measured, name):
    f = measured[name]["file"]
    assert f["cycle.head_pitch_max_abs"] <= 3.0 and f["cycle.head_yaw_max_abs"] <= 3.0
    assert 0.3 < f["cycle.head_pitch_ptp"] < 6.0 and f["cycle.head_yaw_ptp"] > 0.3
    assert f["cycle.head_pitch_per_stride"] == 2.0  # nods, twice per stride
    if name != "stairs":  # (level ground: the nods trail the trunk's rise and fall)
        assert 0.5 < f["cycle.head_pitch_lag"] < 15.0


@pytest.mark.parametrize("name", list(WALKS))
def test_the_trunk_pitches_twice_per_stride(measured, name):
    f = measured[name]["file"]
    assert 2.0 <= f["cycle.trunk_pitch_ptp"] <= 4.0 and f["cycle.trunk_pitch_per_stride"] == 2.0


@pytest.mark.parametrize("name", list(WALKS))
def test_the_arms_swing_with_speed_and_bend_forward(measured, name):
    f, v = measured[name]["file"], measured[name]["speed"]
    if v > 1.1:
        assert 35.0 <= f["cycle.shoulder_flexion_ptp"] <= 50.0
    assert f["cycle.elbow_forward_minus_back"] > 0.2 * f["cycle.shoulder_flexion_ptp"]  # more flexed forward


def test_the_arm_swing_grows_with_speed():
    f = {}
    for name, kw in (("slow", dict(cadence=90, step_length=0.55)), ("normal", dict()), ("fast", dict(cadence=116, step_length=0.8))):
        r = humanoid.walk(steps=12, **kw)
        ev = cycle_events.cycle_events(cycle.clip_cycle(r.clip, schedule=r.contacts))
        f[name] = (r.report().figure("speed").value, ev["cycle.shoulder_flexion_ptp"][0])
    (v0, s0), (v1, s1), (v2, s2) = f["slow"], f["normal"], f["fast"]
    assert v0 < v1 < v2 and s0 < s1 - 5.0 and s1 < s2


@pytest.mark.parametrize("name", list(WALKS))
def test_no_pop_in_the_upper_body_and_every_check_passes(measured, name):
    m = measured[name]
    ratio, where = cycle_events.pop_ratio(PosedClip(m["clip"].skeleton, m["clip"]), _upper_joints(m["clip"].skeleton))
    assert ratio <= 1.5, where
    assert m["report"].passed, m["report"].failures


def test_the_cmp_zmp_separation_is_no_worse_than_the_old_upper_body_s(measured):
    """The old upper body: the thorax the pelvis's mirror (ψ at its 155° bound, no change with
    speed, ±3°), no trunk pitch, the head level and facing the heading, the arms not growing with speed."""
    from generators.walk.generate import WalkOptions

    D = math.pi / 180
    old = replace(WalkOptions(), thorax_rotation=3 * D, thorax_phase=155 * D, thorax_phase_per_speed=0.0, trunk_pitch_swing=0.0,
                  head_follow=0.0, head_nod=0.0, arm_swing_speed_exponent=0.0)
    for name in ("straight", "m195"):
        r = measured[name]["r"]
        r_old = humanoid.walk(**WALKS[name], options=old)
        new = cycle_events.cmp_zmp_p90(PosedClip(r.clip.skeleton, r.clip), r.contacts)[0]
        was = cycle_events.cmp_zmp_p90(PosedClip(r_old.clip.skeleton, r_old.clip), r_old.contacts)[0]
        assert new <= was, name
