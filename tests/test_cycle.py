"""The mean gait cycle (humanoid/cycle.py), its events and report figures (humanoid/cycle_events.py),
the CMP–ZMP separation (humanoid/cmp.py) and ``plot --against``: synthetic clips whose angles are known
by construction (scipy Rotation as the oracle of the sagittal geometry), the CMU capture against the
figures SOURCES.md measured with an independent script, and our walks' file-only events against
the contacts the generator wrote."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from synthetic import CMU, CYCLE, biped, rx, synthetic_walk

import humanoid
from humanoid import cmp, cycle, cycle_events, quat
from humanoid.contacts import gait_events
from humanoid.motion import Clip
from humanoid.posed import PosedClip
from humanoid.survey import read_name_map

NAMES = "generators/examples/cmu_names.json"
Y = np.array([0.0, 1.0, 0.0])


@pytest.fixture(scope="module")
def cmu():
    if not CMU.exists():
        pytest.skip(f"{CMU} is not available")
    names, units = read_name_map(_repo(NAMES))
    return cycle.read_cycle(CMU, names, units=units, frames=slice(1, None))  # frame 0: the added T-pose


def _repo(rel):
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / rel


@pytest.fixture(scope="module")
def walk_file(tmp_path_factory):
    r = humanoid.walk(steps=10)
    return r, r.write(tmp_path_factory.mktemp("cycle") / "walk.usda")


# ---------------------------------------------------------------------------- angles, by construction
def test_knee_and_thigh_of_the_synthetic_walk_are_its_construction():
    skel, clip, schedule, truth = synthetic_walk()
    cyc = cycle.gait_cycle(PosedClip(skel, clip), schedule=schedule)
    assert cyc.events.method == "contacts"
    np.testing.assert_array_equal(cyc.events.heel_strikes["l"], [100, 200, 300])  # (frame 0 is no strike)
    np.testing.assert_array_equal(cyc.events.heel_strikes["r"], [50, 150, 250])
    assert cyc.count("knee") == 4  # left 100-200-300, right 50-150-250
    # cycles are exactly 100 frames: the 101 samples are frames, the curve is the construction's
    want = np.concatenate([[truth["knee"][s][a:a + CYCLE + 1]] for s, a in (("l", 100), ("l", 200), ("r", 50), ("r", 150))])
    np.testing.assert_allclose(cyc.curves["knee"], want, atol=1e-9)
    # the thigh: R_z(roll) R_x(-phi) applied to the rest thigh (straight down), by scipy; the walk goes along +Z
    for s, a in (("l", 100), ("r", 50)):
        k = np.arange(a, a + CYCLE + 1)
        rot = Rotation.from_rotvec(np.c_[np.zeros(k.size), np.zeros(k.size), truth["roll"][s][k]]) * \
            Rotation.from_rotvec(np.c_[-truth["phi"][s][k], np.zeros(k.size), np.zeros(k.size)])
        v = rot.apply([0.0, -1.0, 0.0])
        np.testing.assert_allclose(cyc.curves["thigh"][cyc.sides["thigh"] == s][0], np.arctan2(v[:, 2], -v[:, 1]), atol=1e-9)
    assert cyc.toe_off_pct() == pytest.approx(60.0)  # stance of 60 frames in 100


def _pose_clip(skel, frames, local_of, heading=0.0, speed=1.0, fps=50.0):
    """A clip whose root walks straight at ``heading`` (radians about +Y from +Z), the whole body
    yawed to face it, joints rotated by ``local_of(t) -> {joint: quat}``."""
    t = np.arange(frames) / fps
    yaw = quat.from_axis_angle(Y, heading)
    root = skel.rest_translation[0] + speed * t[:, None] * np.array([math.sin(heading), 0.0, math.cos(heading)])
    local = np.tile(quat.IDENTITY, (frames, skel.num_joints, 1))
    local[:, 0] = yaw
    for j, q in local_of(t).items():
        local[:, skel.index(j)] = q
    return Clip(skel, t, root, local, fps)


@pytest.mark.parametrize("heading", [0.0, math.radians(30.0), math.radians(-135.0)])
def test_sagittal_angles_of_a_known_pose_follow_the_travel_direction(heading):
    """Hip flexed by phi with 10° of abduction, knee by kappa, ankle plantarflexed by beta, pelvis
    tilted forward by 5°: thigh inclination by hand (scipy), hip = thigh + tilt, knee = kappa,
    ankle = -beta, in the sagittal plane of a walk at any heading."""
    skel = biped()
    phi, kappa, beta, tilt = math.radians(25.0), math.radians(40.0), math.radians(12.0), math.radians(5.0)
    abd = Rotation.from_rotvec([0.0, 0.0, math.radians(10.0)])
    flex = Rotation.from_rotvec([-phi, 0.0, 0.0])
    q_hip = quat.from_xyzw((abd * flex).as_quat())
    pelvis = rx(tilt)  # the root rotates forward about +X (its top goes to +Z)

    def local_of(t):
        n = t.size
        yaw = quat.from_axis_angle(Y, heading)
        return {"humanoid_root": np.broadcast_to(quat.mul(yaw, pelvis), (n, 4)),
                "l_hip": np.broadcast_to(quat.mul(quat.conj(pelvis), q_hip), (n, 4)),  # the thigh's world rotation is q_hip
                "l_knee": np.broadcast_to(rx(kappa), (n, 4)),
                "l_talocrural": np.broadcast_to(rx(beta), (n, 4))}

    ang = cycle.joint_angles(PosedClip(skel, _pose_clip(skel, 120, local_of, heading)))
    d = ang.direction[60]
    np.testing.assert_allclose(d, [math.sin(heading), math.cos(heading)], atol=1e-9)
    v = (abd * flex).apply([0.0, -1.0, 0.0])  # the thigh in the walker's frame (facing +Z)
    want_thigh = math.atan2(v[2], -v[1])
    v = ang.values
    assert v["l_thigh"][60] == pytest.approx(want_thigh, abs=1e-9)
    assert v["l_hip"][60] == pytest.approx(want_thigh + tilt, abs=1e-9)
    assert v["l_knee"][60] == pytest.approx(kappa, abs=1e-9)
    # the right leg hangs from the tilted pelvis: its thigh leans back by the tilt, its hip is not flexed
    assert v["r_thigh"][60] == pytest.approx(-tilt, abs=1e-9) and v["r_hip"][60] == pytest.approx(0.0, abs=1e-9)
    assert v["r_knee"][60] == pytest.approx(0.0, abs=1e-9) and v["r_ankle"][60] == pytest.approx(0.0, abs=1e-9)
    assert v["trunk_pitch"][60] == pytest.approx(tilt, abs=1e-9)
    assert v["pelvis_yaw"][60] == pytest.approx(0.0, abs=1e-9)


def test_ankle_and_toe_signs():
    skel = biped()
    beta = math.radians(15.0)
    for sign, what in ((1.0, "plantar"), (-1.0, "dorsi")):
        ang = cycle.joint_angles(PosedClip(skel, _pose_clip(skel, 80, lambda t: {"l_talocrural": np.broadcast_to(rx(sign * beta), (t.size, 4))})))
        # R_x(+beta) turns +Z towards -Y: the toes go down, plantarflexion, negative
        assert ang.values["l_ankle"][40] == pytest.approx(-sign * beta, abs=1e-9), what
        # the toe tip rides on the ball joint: the toe segment turns with the foot, no MTP angle
        assert ang.values["l_toe"][40] == pytest.approx(0.0, abs=1e-9)
    ang = cycle.joint_angles(PosedClip(skel, _pose_clip(skel, 80, lambda t: {"l_metatarsophalangeal": np.broadcast_to(rx(-beta), (t.size, 4))})))
    assert ang.values["l_toe"][40] == pytest.approx(beta, abs=1e-9)  # toes bent up: MTP dorsiflexion


# ---------------------------------------------------------------------------- events of a cycle
def _curves(**kw):
    return {k: np.asarray(v, dtype=float) for k, v in kw.items()}


def test_events_of_a_hand_made_knee():
    p = cycle.PCT
    knee = np.interp(p, [0, 12, 40, 60, 65, 70, 74, 100], [4, 18, 3, 40, 50, 47, 64, 4])  # a 3° dip after 65 %
    ev = cycle_events.events_of(_curves(knee=knee), 60.0)
    assert ev["cycle.knee_heel_strike"] == 4
    assert (ev["cycle.knee_loading_peak"], ev["cycle.knee_loading_peak_pct"]) == (18, 12)
    assert ev["cycle.knee_late_stance_min"] == 3
    assert ev["cycle.knee_toe_off"] == 40
    assert (ev["cycle.knee_swing_peak"], ev["cycle.knee_swing_peak_pct"]) == (64, 74)
    assert ev["cycle.knee_swing_dip"] == pytest.approx(3.0)
    rising = np.interp(p, [0, 12, 40, 60, 72, 100], [4, 18, 3, 40, 64, 4])
    assert cycle_events.events_of(_curves(knee=rising), 60.0)["cycle.knee_swing_dip"] == 0.0


def test_events_of_yaw_and_trunk_curves():
    u = cycle.PCT / 100.0
    pelvis = 4.0 * np.sin(2 * np.pi * u)
    thorax = -2.0 * np.sin(2 * np.pi * (u - 0.07))  # counter-rotating, half the amplitude, 7 % later
    trunk = 1.0 + 0.5 * np.sin(4 * np.pi * u) + 2.0 * u  # twice per stride, on a drift
    ev = cycle_events.events_of(_curves(pelvis_yaw=pelvis, thorax_yaw=thorax, trunk_pitch=trunk), 60.0)
    assert ev["cycle.thorax_pelvis_lag"] == 7.0
    assert ev["cycle.thorax_pelvis_amplitude"] == pytest.approx(0.5, rel=1e-3)
    assert -1.0 < ev["cycle.thorax_pelvis_correlation"] < -0.85
    assert ev["cycle.trunk_pitch_per_stride"] == 2.0
    locked = cycle_events.events_of(_curves(pelvis_yaw=pelvis, thorax_yaw=-0.5 * pelvis), 60.0)
    assert locked["cycle.thorax_pelvis_correlation"] == pytest.approx(-1.0) and locked["cycle.thorax_pelvis_lag"] == 0.0


# ---------------------------------------------------------------------------- the CMU capture
def test_cmu_cycles_and_figures_against_sources(cmu):
    """SOURCES.md (an independent parser, FK and Zeni events): heel strikes left 54, 185, 312, right
    120, 249; 3 cycles; cadence 111.6; stance 66 %; knee 19.7° at heel strike, 33.6° loading peak, 0°
    in late stance, 70.1° ± 1.9° in swing; thigh range 66.5°, ankle range 33.3°."""
    ev = cmu.events
    assert ev.method == "kinematic"  # (a capture's floor contacts are not trusted)
    np.testing.assert_allclose(ev.heel_strikes["l"], [54, 185, 312], atol=1)
    np.testing.assert_allclose(ev.heel_strikes["r"], [120, 249], atol=1)
    assert cmu.count("knee") == 3 and sorted(cmu.sides["knee"]) == ["l", "l", "r"]
    t = cmu.angles.times
    strikes = np.sort(np.concatenate([ev.heel_strikes["l"], ev.heel_strikes["r"]]))
    assert 60.0 / np.mean(np.diff(t[strikes])) == pytest.approx(111.6, rel=0.01)
    assert cmu.toe_off_pct() == pytest.approx(66.0, abs=1.5)
    e = {k: v for k, (v, _) in cycle_events.cycle_events(cmu).items()}
    assert e["cycle.knee_heel_strike"] == pytest.approx(19.7, abs=1.0)
    assert e["cycle.knee_loading_peak"] == pytest.approx(33.6, abs=1.0)
    assert e["cycle.knee_late_stance_min"] == pytest.approx(0.0, abs=0.5)
    assert e["cycle.knee_swing_peak"] == pytest.approx(70.1, abs=1.9)
    deg = np.degrees
    assert np.ptp(deg(cmu.mean("thigh"))) == pytest.approx(66.5, abs=1.5)
    assert np.ptp(deg(cmu.mean("ankle"))) == pytest.approx(33.3, abs=1.5)


def test_rms_against_itself_and_a_shifted_copy(cmu):
    assert all(v == 0.0 for v in cycle.rms_against(cmu, cmu).values())
    shift = math.radians(3.0)
    moved = dataclasses.replace(cmu, curves={k: v + shift for k, v in cmu.curves.items()})
    r = cycle.rms_against(moved, cmu)
    assert sorted(r) == ["ankle", "hip", "knee", "thigh"]
    np.testing.assert_allclose(list(r.values()), shift, rtol=1e-12)
    late = dataclasses.replace(cmu, curves={k: np.roll(v, 5, axis=1) for k, v in cmu.curves.items()})
    assert cycle.rms_against(late, cmu)["knee"] > math.radians(5.0)  # a 5 % time shift shows


def test_the_stored_reference_is_the_capture_s(cmu):
    ref = cycle_events.reference_curves()
    for name in ("thigh", "hip", "knee", "ankle"):
        np.testing.assert_allclose(ref[name], cmu.mean(name), atol=1e-6)


# ---------------------------------------------------------------------------- our walks, from the file
def _nearest(a, b):
    return np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :]).min(axis=1)


@pytest.mark.parametrize("source", ["straight", "arc:90,2.0"])
def test_file_only_events_agree_with_the_written_contacts(source, tmp_path, walk_file):
    r, path = walk_file if source == "straight" else (None, None)
    if r is None:
        r = humanoid.walk(source)
        path = r.write(tmp_path / "arc.usda")
    ev = gait_events(r.clip.skeleton, r.contacts)
    cyc = cycle.read_cycle(path)
    assert cyc.events.method == "contacts"
    for foot, s in (("left", "l"), ("right", "r")):
        written_hs, written_to = ev.feet[foot]["hs"], ev.feet[foot]["runs"][1][:-1]
        assert _nearest(written_hs, cyc.events.heel_strikes[s]).max() <= 2
        assert _nearest(written_to, cyc.events.toe_offs[s]).max() <= 2
    assert cyc.count("knee") >= (6 if source == "straight" else 2)
    if source != "straight":  # the sagittal plane turns with the walk: the turn's heel strikes are found
        v, n = cycle_events.inner_knee_heel_strike(cyc)
        assert n >= 2 and v is not None
    else:
        assert cycle_events.inner_knee_heel_strike(cyc) == (None, 0)


def test_kinematic_events_need_no_floor(walk_file):
    """Zeni's events on our walk lie within a few frames of the written ones (at 60 fps)."""
    r, path = walk_file
    kin = cycle.read_cycle(path, method="kinematic").events
    ev = gait_events(r.clip.skeleton, r.contacts)
    for foot, s in (("left", "l"), ("right", "r")):
        assert kin.heel_strikes[s].size >= 3
        assert _nearest(kin.heel_strikes[s], ev.feet[foot]["hs"]).max() <= 6


# ---------------------------------------------------------------------------- CMP and ZMP
def test_cmp_zmp_separation_of_counter_swinging_masses_is_analytic():
    """Masses at 1.5 m and 0.5 m swinging against each other: the CoM stands still (CMP at 0), the
    ZMP moves by the angular momentum: x = -(1.5 - 0.5) ẍ / (2 g) = a ω² sin ωt / (2 g)."""
    t = np.arange(400) / 100.0
    a, w = 0.1, 2 * np.pi
    seg = np.zeros((t.size, 2, 3))
    seg[:, 0] = np.c_[a * np.sin(w * t), np.full(t.size, 1.5), np.zeros(t.size)]
    seg[:, 1] = np.c_[-a * np.sin(w * t), np.full(t.size, 0.5), np.zeros(t.size)]
    want = np.abs(a * w**2 * np.sin(w * t) / (2 * 9.81))
    for cutoff, tol in ((None, 2e-3), (cmp.CUTOFF, 3e-3)):  # (1 Hz passes a 6 Hz filter nearly whole)
        sep = cmp.separation(t, seg, [1.0, 1.0], cutoff=cutoff)
        np.testing.assert_allclose(sep[50:-50], want[50:-50], atol=tol)  # (the filter's ends left out)
        np.testing.assert_allclose(cmp.cmp_of(t, seg, [1.0, 1.0], cutoff=cutoff), 0.0, atol=1e-9)
    one = seg[:, :1]  # a single point mass: its own CMP and ZMP
    np.testing.assert_allclose(cmp.separation(t, one, [1.0]), 0.0, atol=1e-12)


def test_cmp_is_the_cart_table_of_the_com():
    t = np.arange(300) / 100.0
    seg = np.zeros((t.size, 1, 3))
    seg[:, 0] = np.c_[0.3 * t**2, 0.9 + 0.02 * np.sin(4 * np.pi * t), np.zeros(t.size)]
    c = cmp.cmp_of(t, seg, [70.0], cutoff=None)
    ydd = -0.02 * (4 * np.pi) ** 2 * np.sin(4 * np.pi * t)
    want = 0.3 * t**2 - seg[:, 0, 1] * 0.6 / (ydd + 9.81)
    np.testing.assert_allclose(c[2:-2, 0], want[2:-2], atol=2e-4)  # (second differences of a sine)


# ---------------------------------------------------------------------------- pops
def test_pop_ratio_finds_a_one_frame_jump():
    skel = biped()
    smooth = lambda t: {"l_knee": rx(0.5 + 0.4 * np.sin(2 * np.pi * t))}  # noqa: E731
    clip = _pose_clip(skel, 300, smooth, fps=60.0)
    r_smooth, _ = cycle_events.pop_ratio(PosedClip(skel, clip))
    assert 1.0 <= r_smooth < 1.1
    local = np.array(clip.local_rot)
    local[150, skel.index("l_knee")] = rx(0.5 + 0.4 * np.sin(2 * np.pi * 2.5) + 0.05)  # a 3° pop
    r_pop, where = cycle_events.pop_ratio(PosedClip(skel, Clip(skel, clip.times, clip.root_translation, local, 60.0)))
    assert r_pop > 5.0 and "l_knee" in where


# ---------------------------------------------------------------------------- the report and the plot
def test_the_walk_report_has_the_natural_gait_rows_informative(walk_file):
    r, _ = walk_file
    rep = r.report()
    keys = [n.key for n in cycle_events.NATURAL_GAIT]
    figs = {f.name: f for f in rep.figures}
    assert all(k in figs for k in keys)
    # (informative until the generator meets them; the thorax's mirror of the pelvis is a check)
    assert {k for k in keys if figs[k].hard} == {"cycle.thorax_pelvis_correlation"}
    assert figs["cycle.thorax_pelvis_correlation"].passed
    assert figs["cmp_zmp_separation_p90"].value > 0 and figs["cycle.rms_knee"].value > 0
    assert figs["cycle.knee_swing_peak"].value == pytest.approx(r.report().figure("knee_peak_swing").value, abs=3.0)
    # the switch: a norm made hard fails the report where the walk is outside its band
    hard = tuple(dataclasses.replace(n, hard=True) for n in cycle_events.NATURAL_GAIT)
    strict = cycle_events.natural_gait_figures(r.posed, r.contacts, norms=hard)
    outside = [f.name for f in strict.figures if f.passed is False]
    assert outside and set(strict.failures) == set(outside) and not strict.passed


def test_plot_against_writes_a_png_and_prints_the_rms(walk_file, tmp_path, capsys, monkeypatch):
    if not CMU.exists():
        pytest.skip(f"{CMU} is not available")
    from generators.cli import main

    _, path = walk_file
    out = tmp_path / "against.png"
    monkeypatch.chdir(_repo(""))
    assert main(["plot", str(path), "--against", str(CMU), "--names", NAMES, "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = capsys.readouterr().out.splitlines()
    rms = [ln for ln in lines if re.match(r"^(thigh|hip|knee|ankle|toe|shoulder) RMS \d+\.\d\d deg \(\d+ cycles against \d+\)$", ln)]
    assert [ln.split()[0] for ln in rms] == ["thigh", "hip", "knee", "ankle", "toe", "shoulder"]
    # the printed RMS is the library's
    names, units = read_name_map(_repo(NAMES))
    want = cycle.rms_against(cycle.read_cycle(path), cycle.read_cycle(CMU, names, units=units))
    assert float(rms[2].split()[2]) == pytest.approx(math.degrees(want["knee"]), abs=0.005)
    # a map fitting neither file
    assert main(["plot", str(path), "--against", str(path), "--names", NAMES, "-o", str(out)]) == 2
