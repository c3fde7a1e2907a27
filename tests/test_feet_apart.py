"""The feet never pass through each other: the per-frame ``feet.overlap`` check, and the walk's
swings bowed along the turn and around the planted foot (generators.walk.swing_paths)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation
from synthetic import ANKLE_H, PELVIS_DROP, PELVIS_Y, SHANK, THIGH, all_contact, biped, standing

from humanoid import quat
from humanoid.contacts import FEET_OVERLAP_TOL, contact_checks
from humanoid.geometry import convex_overlap
from humanoid.posed import PosedClip
from humanoid.skeleton import Skeleton

# the biped's sole sites about its ankle (tests/synthetic.py)
_SITES = {"heel": [0, -ANKLE_H, -0.05], "ball_medial": [-0.03, -ANKLE_H, 0.14], "ball_lateral": [0.03, -ANKLE_H, 0.14],
          "toe_tip": [0, -ANKLE_H, 0.20]}


def _feet(x_right: float, raise_right: float) -> Skeleton:
    """Two straight legs; the right hip at ``x_right`` (the left's at +0.06) and ``raise_right`` higher."""
    rows = [dict(name="humanoid_root", parent=None, translation=[0, PELVIS_Y, 0], mass=50.0, com=[0, 0.05, 0])]
    sites = []
    for s, x, up in (("l", 0.06, 0.0), ("r", x_right, raise_right)):
        rows += [dict(name=f"{s}_hip", parent="humanoid_root", translation=[x, -PELVIS_DROP + up, 0]),
                 dict(name=f"{s}_knee", parent=f"{s}_hip", translation=[0, -THIGH, 0]),
                 dict(name=f"{s}_talocrural", parent=f"{s}_knee", translation=[0, -SHANK, 0]),
                 dict(name=f"{s}_metatarsophalangeal", parent=f"{s}_talocrural", translation=[0, -0.04, 0.14])]
        for n, off in _SITES.items():
            joint = f"{s}_talocrural" if n == "heel" else f"{s}_metatarsophalangeal"
            o = np.array(off) - (0 if n == "heel" else np.array([0, -0.04, 0.14]))
            sites.append((f"{s}_{n}", joint, o.tolist(), "sole"))
    return Skeleton.from_parent_names(rows, sites=sites, name="feet")


def _overlap(skel) -> float:
    rep = contact_checks(PosedClip(skel, standing(skel, 5)), all_contact(5))
    c = next(c for c in rep.checks if c.name == "feet.overlap")
    return c.value, c.passed


def _kite(x: float) -> np.ndarray:
    p = np.array([[x + v[0], v[2]] for v in _SITES.values()])
    return p[ConvexHull(p).vertices]


@pytest.mark.parametrize("x_right", [0.06, 0.03, 0.01])
def test_feet_on_each_other_fail_by_the_outlines_overlap(x_right):
    value, passed = _overlap(_feet(x_right, 0.0))
    expected = float(convex_overlap(_kite(0.06), _kite(x_right)))  # (scipy's hull order, the SAT of test_geometry)
    assert expected > 0.005
    assert value == pytest.approx(expected * 1e3, abs=1e-6)
    assert not passed


def test_a_foot_above_the_other_ankle_does_not_touch_it():
    # right foot straight over the left one, its sole 1 cm above the left ankle: apart; 1 cm below it: inside
    assert _overlap(_feet(0.06, ANKLE_H + 0.01)) == (0.0, True)
    value, passed = _overlap(_feet(0.06, ANKLE_H - 0.01))
    assert value > 50 and not passed


def test_standing_feet_apart_pass():
    skel = biped()
    value, passed = _overlap(skel)
    assert value == 0.0 and passed


def test_a_rolled_leg_is_measured_on_the_frame_it_happens():
    skel = biped()
    T, theta = 12, np.radians(7.0)
    local = np.tile(quat.IDENTITY, (T, skel.num_joints, 1))
    local[6:, skel.index("r_hip")] = quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), theta)  # the right foot swings in
    rep = contact_checks(PosedClip(skel, standing(skel, T, local=local)), all_contact(T))
    c = next(c for c in rep.checks if c.name == "feet.overlap")
    # the oracle: the sites placed with scipy's rotation, their hull by scipy
    hip = np.array([-0.06, PELVIS_Y - PELVIS_DROP, 0.0])
    r = Rotation.from_rotvec([0, 0, theta])
    ankle = hip + r.apply([0, -(THIGH + SHANK), 0])
    right = np.array([ankle + r.apply(off) for off in _SITES.values()])[:, [0, 2]]
    left = np.array([[0.06 + v[0], v[2]] for v in _SITES.values()])
    expected = float(convex_overlap(left[ConvexHull(left).vertices], right[ConvexHull(right).vertices]))
    assert expected > FEET_OVERLAP_TOL
    assert c.value == pytest.approx(expected * 1e3, rel=1e-6)
    assert "frame 6" in c.detail and "(6, 7, 8" in c.detail and not c.passed


# ---------------------------------------------------------------------------- the walk's swings

def test_side_bump_vanishes_to_second_order_at_both_ends():
    from generators.walk.tracks import side_bump

    h = 1e-4
    for end in (0.0, 1.0):
        u = np.array([end - h, end, end + h]).clip(0, 1)
        y = side_bump(u)
        assert abs(y[1]) < 1e-15
        assert abs(y[2] - y[0]) / (u[2] - u[0]) < 1e-6  # slope
    assert side_bump(0.5) == pytest.approx(1.0) and np.all(side_bump(np.linspace(0, 1, 101)) <= 1.0 + 1e-12)
    c = np.polynomial.polynomial.Polynomial([0, 0, 0, 64, -192, 192, -64])  # 64 u³ (1 − u)³ expanded
    assert np.allclose(side_bump(np.linspace(0, 1, 11)), c(np.linspace(0, 1, 11)))
    assert np.allclose(c.deriv(2)(np.array([0.0, 1.0])), 0.0)


def _feet_check(result):
    return next(c for c in result.report().checks if c.name == "feet.overlap")


@pytest.mark.parametrize("path", ["arc:90,1.5", "arc:720,1"])
def test_a_tight_turn_passes_only_because_its_swings_go_around(path, monkeypatch):
    from generators.walk import generate
    from generators.walk.api import walk

    bowed = walk(path=path)
    assert _feet_check(bowed).passed and bowed.report().passed
    monkeypatch.setattr(generate, "turn_bows", lambda tracks: tracks)  # swings along the chord
    monkeypatch.setattr(generate, "clear_swings", lambda tracks, poses, t, solved: tracks)
    assert not _feet_check(walk(path=path)).passed


def test_straight_walks_swing_along_the_chord():
    from generators.walk.api import walk

    tracks = walk(steps=10).detail.tracks
    for tr in tracks.values():
        assert tr.lateral is not None and np.all(tr.lateral == 0.0)


def test_a_bowed_swing_keeps_the_ankle_path_smooth_into_the_stances():
    from generators.walk.api import walk

    result = walk(path="arc:90,1.5")
    tr = result.detail.tracks["right"]
    assert np.abs(tr.lateral).max() > 0.02  # (bowed)
    dt = 1e-4
    for a, b in zip(tr.stances[:-1], tr.stances[1:]):
        for t0 in (a.t_off, b.t_on):  # velocity and acceleration continuous across toe off and heel strike
            p = tr.evaluate(t0 + dt * np.arange(-2, 3)).ankle_pos
            v_in, v_out = (p[2] - p[0]) / (2 * dt), (p[4] - p[2]) / (2 * dt)
            assert np.linalg.norm(v_out - v_in) < 0.05, (t0, v_in, v_out)


def test_a_closed_hermite_loop_keeps_the_feet_apart():
    # the other reproduction: the planner moves its overlapping footprints apart, and no
    # frame brings one foot into the other
    from generators.walk.api import walk

    result = walk(path="hermite:0,0;1,1;0,2;-1,1;0,0")
    check = _feet_check(result)
    assert check.passed and check.value == 0.0 and result.report().passed


def test_the_swing_foot_s_planned_shadow_is_where_the_clip_puts_its_sole_sites():
    """``tracks.sole_shadow`` (what the swing bows keep clear) against the rig's own forward
    kinematics of the written clip: exact over the stances, within the bows' screen in swing
    (where the leg solve's ankle clamp turns the foot off its track)."""
    import humanoid
    from generators.walk.swing_paths import NEAR
    from generators.walk.tracks import sole_shadow

    r = humanoid.walk(path="arc:90,2")
    t = r.clip.times
    for side, track in r.detail.tracks.items():
        pose = track.evaluate(t)
        planned = sole_shadow(track.model, pose)  # (T, K, 2)
        names = [s.name for s in track.model.sole_sites]
        sites = r.posed.sites(names)[..., [0, 2]]  # (T, S, 2)
        # each outline vertex is one of the foot's sole sites: the nearest at the first frame
        which = [int(np.argmin(np.linalg.norm(sites[0] - v, axis=-1))) for v in planned[0]]
        d = sites[:, which] - planned
        gap = np.linalg.norm(d, axis=-1)
        assert gap[~pose.in_swing].max() < 1e-6
        # (the steady swings' ankle is held near neutral by the clamp, which pitches the hanging
        # foot further down than its track: that moves its outline along the foot, up to 2.8 cm,
        # and hardly across it, where the swing passes the planted foot)
        fwd = quat.rotate(pose.foot_rot, np.array([0.0, 0.0, 1.0]))[:, [0, 2]]
        fwd /= np.linalg.norm(fwd, axis=-1, keepdims=True)
        across = np.abs(d[..., 0] * fwd[:, None, 1] - d[..., 1] * fwd[:, None, 0])
        assert across[pose.in_swing].max() < 0.006
        assert gap[pose.in_swing].max() < NEAR


def test_a_toe_off_foot_s_shadow_lies_behind_the_flat_foot_under_its_ankle():
    """The defining geometry: a foot pitched toe-down by θ about its ankle covers its rest
    outline turned about the ankle (scipy's Rotation of the rest offsets)."""
    import rigs
    from generators.walk.tracks import FootPose, foot_model, sole_shadow

    m = foot_model(rigs.load("default"), "left")
    theta = np.radians(40.0)
    ankle = np.array([[0.1, 0.2, 0.3]])
    rot = quat.from_axis_angle([1.0, 0.0, 0.0], theta)[None]  # (+X turns +Z towards −Y: toe down, the heel rises)
    pose = FootPose(ankle, rot, quat.identity((1,)), np.array([theta]), np.array([True]), np.array([0.5]))
    got = sole_shadow(m, pose)[0]
    rel = m.outline_sites - m.ankle_off
    want = (ankle + Rotation.from_rotvec([theta, 0.0, 0.0]).apply(rel))[:, [0, 2]]
    np.testing.assert_allclose(got, want, atol=1e-12)
    flat = ankle[0, [0, 2]] + rel[:, [0, 2]]
    assert got[:, 1].max() < flat[:, 1].max() - 0.01 and got[:, 1].min() < flat[:, 1].min() - 0.01


def test_short_steps_beside_the_planted_foot_are_not_bowed_out():
    """Steps of 4.3 cm on a 1.50 m walker (found by the hostile hypothesis search): the swing
    foot passes the planted one side by side all the way, the footprints' own gap near toe off and
    heel strike; the swings were bowed out by up to 0.48 m to keep a full centimetre there, and
    the walk failed its toe clearance. Every check passes, and no swing is bowed by a centimetre."""
    import humanoid

    r = humanoid.walk(height=1.5, toe_out=0.0, step_length=0.0429688)
    rep = r.report()
    assert rep.passed, rep.failures
    for track in r.detail.tracks.values():
        assert np.linalg.norm(track.lateral, axis=-1).max() < 0.01
