"""The trailing heel's rise fitted to the body (generators/walk/heel_rise.py, issue 14).

* the closed-form pitch that bends a knee by a given angle, against the foot placed by scipy's
  Rotation and the knee from the law of cosines;
* the roll's shape through a value at a time, with the script's rate at toe off, rising
  monotonically, and the foot track evaluating it;
* on the exported files of a straight walk, a 90° arc, rigs of 1.50 m and 1.95 m and the Moon
  walk: the knee at toe off inside the normal 35–45° on every fitted stance of the steady strides
  (20° or more on the first full stride's, leaving the standing start: 12° with the script), the worst pop of the
  leg joints under 1.7 times their 99th percentile of angular acceleration (2.42 with the scripted
  heel rise, at the first full stride's toe off), the swinging foot's toes inside their joint's
  range by 2° (they reached 69° of the rig's 70° with the script), the loading response of the
  steady strides 12–22° at 8–18 % of the cycle;
* a walk the fitted rise cannot balance within the filter's tolerance is made with the script.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import humanoid
from generators.walk import heel_rise
from generators.walk.generate import WalkOptions
from humanoid import cycle_events, quat
from humanoid.posed import PosedClip

A_THIGH, B_SHANK = 0.43, 0.425
V = np.array([0.004, 0.047, -0.136])  # (the ankle from the balls in the foot's frame, as the default rig's)


def _ankle(mtp, heading, pitch):
    """The ankle of a foot at its balls ``mtp``, turned by ``heading`` about +Y, pitched toe-up by
    ``pitch`` (heel-up negative) about its +X: by scipy's rotations."""
    rot = Rotation.from_euler("y", heading) * Rotation.from_euler("x", -pitch)
    return mtp + rot.apply(V)


def _knee(hip, ankle):
    d = np.linalg.norm(hip - ankle, axis=-1)
    return np.arccos(np.clip((d * d - A_THIGH**2 - B_SHANK**2) / (2 * A_THIGH * B_SHANK), -1, 1))


def test_the_pitch_for_a_knee_bends_it_so_far():
    rng = np.random.default_rng(7)
    n = 400
    heading = rng.uniform(-np.pi, np.pi, n)
    mtp = np.column_stack((rng.uniform(-1, 1, n), rng.uniform(0, 0.03, n), rng.uniform(-1, 1, n)))
    p_true = -rng.uniform(0.0, math.radians(65.0), n)  # heel-up
    ankle = np.array([_ankle(m, h, p) for m, h, p in zip(mtp, heading, p_true)])
    # a hip above and ahead of the ankle, the leg bent 5–60°
    knee = rng.uniform(math.radians(5.0), math.radians(60.0), n)
    d = np.sqrt(A_THIGH**2 + B_SHANK**2 + 2 * A_THIGH * B_SHANK * np.cos(knee))
    lean = rng.uniform(math.radians(-30.0), math.radians(10.0), n)  # (the leg line from vertical, forward positive)
    fwd = np.column_stack((np.sin(heading), np.zeros(n), np.cos(heading)))
    hip = ankle + d[:, None] * (np.cos(lean)[:, None] * np.array([0.0, 1.0, 0.0]) - np.sin(lean)[:, None] * fwd)
    p = heel_rise.pitch_for_knee(hip, mtp, heading, V, A_THIGH, B_SHANK, knee, p_true + rng.uniform(-0.02, 0.02, n))
    got = np.array([_knee(hh, _ankle(m, h, pp)) for hh, m, h, pp in zip(hip, mtp, heading, p)])
    np.testing.assert_allclose(got, knee, atol=1e-9)
    assert np.max(np.abs(p - p_true)) < 0.05  # (the root nearer the guess: the two meet where the leg is tangent)


def test_no_pitch_bends_a_knee_the_foot_cannot_reach():
    mtp, heading = np.zeros((2, 3)), np.zeros(2)
    hip = np.array([[0.0, 2.0, 0.0], [0.0, 0.3, -0.1]])  # out of the leg's reach; far inside it
    p = heel_rise.pitch_for_knee(hip, mtp, heading, V, A_THIGH, B_SHANK, np.radians([30.0, 5.0]), np.zeros(2))
    assert np.all(np.isnan(p))


@pytest.mark.parametrize("ratio, tau", [(0.3125, 0.5), (0.05, 0.4), (0.2, 0.6), (0.45, 0.55), (0.02, 0.3)])
def test_a_roll_shape_passes_its_point_and_leaves_at_the_scripts_rate(ratio, tau):
    (c, e), = heel_rise.roll_through([ratio], [tau])
    q = 1.0 - c - e
    u = np.linspace(0.0, 1.0, 2001)
    p = c * u**2 + e * u**3 + q * u**4
    slope = 2 * c * u + 3 * e * u**2 + 4 * q * u**3
    assert p[0] == 0.0 and slope[0] == 0.0 and p[-1] == pytest.approx(1.0, abs=1e-12)
    assert slope[-1] == pytest.approx(heel_rise.TOE_OFF_RATE, abs=1e-12)
    assert np.all(np.diff(p) >= -1e-12)  # (a heel that never sinks back)
    c_script, e_script = 1.5, -0.5
    feasible = c >= 0.0 - 1e-12  # (the lowest monotone shape with that end rate: c = 0)
    if feasible and 0.0 < c < 6.0:
        assert c * tau**2 + e * tau**3 + q * tau**4 == pytest.approx(ratio, abs=1e-12)
    assert (c, e) != (c_script, e_script) or ratio == pytest.approx(0.3125)


def test_a_roll_too_late_for_a_monotone_rise_is_the_latest_that_is():
    (c, e), = heel_rise.roll_through([0.0], [0.5])  # (flat at mid-roll: no monotone quartic with the end rate)
    assert c == 0.0 and e == pytest.approx(4.0 - heel_rise.TOE_OFF_RATE)


def test_the_foot_track_rolls_as_its_fitted_shape():
    r = humanoid.walk(steps=8)
    for side, tr in r.detail.tracks.items():
        fitted = [i for i, st in enumerate(tr.stances) if heel_rise.rolls_with_body(tr, i)]
        assert fitted and any(tr.stances[i].roll_shape != (1.5, -0.5) for i in fitted)
        for i in fitted:
            st = tr.stances[i]
            t = np.linspace(st.t_heel_off, st.t_off, 41)[1:]
            pose = tr.evaluate(t)
            tau = (t - st.t_heel_off) / (st.t_off - st.t_heel_off)
            c, e = st.roll_shape
            want = -tr.toe_off_pitch * st.roll_out * (c * tau**2 + e * tau**3 + (1 - c - e) * tau**4)
            np.testing.assert_allclose(pose.pitch, want, atol=1e-12)


# ---------------------------------------------------------------------------- the walks, from their files
WALKS = {
    "straight": dict(steps=14),
    "arc": dict(path="arc:90,2"),
    "f150": dict(steps=12, rig="default_female", height=1.50),
    "m195": dict(steps=12, height=1.95),
    "moon": dict(steps=8, gravity=1.62),
}


def _legs(sk):
    return sorted({int(j) for s in "lr" for j in sk.subtree(sk.index(f"{s}_hip"))})


@pytest.fixture(scope="module")
def measured(exported_walk):
    return {name: exported_walk(**kw) for name, kw in WALKS.items()}


@pytest.mark.parametrize("name", list(WALKS))
def test_the_knee_at_toe_off_is_normal_on_every_fitted_stance(measured, name):
    m = measured[name]
    clip, r = m["clip"], m["r"]
    sk = clip.skeleton
    P = PosedClip(sk, clip)
    for side, tr in r.detail.tracks.items():
        s = side[0]
        h, k, a = (P.world_pos[:, sk.index(f"{s}_{j}")] for j in ("hip", "knee", "talocrural"))
        u, v = k - h, a - k
        knee = np.degrees(np.arccos(np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)))
        for i, st in enumerate(tr.stances):
            if heel_rise.rolls_with_body(tr, i):
                f = int(np.floor((st.t_off - clip.times[0]) * clip.fps + 1e-9))  # (the last frame of the stance)
                # (the first full stride's push-off, the body still rising from the standing start
                # and its hip far ahead of the foot, bends the knee less: 21–33°, 12° with the script)
                assert (34.0 if i > 1 else 20.0) <= knee[f] <= 45.0, (side, i, knee[f])  # (the mean: 35–45)
    assert 35.0 <= m["ev"]["cycle.knee_toe_off"] <= 45.0


@pytest.mark.parametrize("name", list(WALKS))
def test_the_legs_do_not_pop(measured, name):
    clip = measured[name]["clip"]
    ratio, where = cycle_events.pop_ratio(PosedClip(clip.skeleton, clip), _legs(clip.skeleton))
    assert ratio <= 1.7, where


@pytest.mark.parametrize("name", list(WALKS))
def test_the_swinging_toes_stay_inside_their_range(measured, name):
    clip = measured[name]["clip"]
    sk = clip.skeleton
    for s in "lr":
        j = sk.index(f"{s}_metatarsophalangeal")
        bent = -quat.to_rotvec(clip.local_rot[:, j])[:, 0]
        assert bent.max() <= -sk.limits[j, 0, 0] - math.radians(2.0) + 1e-6, s


def test_the_steady_loading_response_is_normal(measured):
    ev = measured["straight"]["ev"]
    assert 12.0 <= ev["cycle.knee_loading_peak"] <= 22.0 and 8.0 <= ev["cycle.knee_loading_peak_pct"] <= 18.0


def test_the_heel_rise_bounds_hold():
    opts = WalkOptions()
    r = humanoid.walk(steps=10)
    for tr in r.detail.tracks.values():
        for i, st in enumerate(tr.stances):
            if heel_rise.rolls_with_body(tr, i):
                theta = tr.toe_off_pitch * st.roll_out
                assert opts.min_toe_off_pitch - 1e-9 <= theta <= opts.toe_off_pitch + 1e-9


def test_a_walk_the_fit_cannot_balance_is_made_with_the_script(monkeypatch):
    """With the fitted walk made to miss the tolerance, the scripted one is made too and the better
    balanced kept; without the miss, only the fitted one."""
    import generators.walk.generate as G

    made, real_walk, missed = [], G._walk, [True]
    departures = []

    def walk(*a, fit, **kw):
        made.append(fit)
        r, departure = real_walk(*a, fit=fit, **kw)
        departures.append(departure)
        return r, (1.0 if fit and missed[0] else departure)  # (a fitted walk that never came within the tolerance)

    monkeypatch.setattr(G, "_walk", walk)
    r = humanoid.walk(steps=8)
    assert made == [True, False] and r.info["heel_rise"] == "scripted"
    assert all(st.roll_shape == (1.5, -0.5) for tr in r.detail.tracks.values() for st in tr.stances)
    made.clear()
    departures.clear()
    missed[0] = False
    r = humanoid.walk(steps=8)
    assert made == [True] and r.info["heel_rise"] == "fitted"
    assert departures[0] <= WalkOptions().dynamics_tolerance
    assert departures[0] == min(v for k, v in r.info.items() if k.startswith("zmp_error_pass_"))  # (the best pass's)
    assert any(st.roll_shape != (1.5, -0.5) for tr in r.detail.tracks.values() for st in tr.stances)
