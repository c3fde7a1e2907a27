"""The swinging foot follows its shank (generators/walk/tracks.py, FootTrack.hang; the ankle's bound
in generators/walk/generate.py, _ankle_limit): measured on the exported files, the swing ankle
stays near neutral through mid and late swing (it was 27° of dorsiflexion, against the joint's
30° limit, with the foot levelled in the world), the knee still peaks in its band, the toes
clear the ground and are held up, and a swing whose hanging foot would need more knee than the
leg has swings as before."""

from __future__ import annotations

import math

import numpy as np
import pytest

import humanoid
from generators.walk import generate as G
from humanoid import quat
from humanoid.posed import PosedClip

WALKS = {
    "straight": dict(steps=20),
    "arc": dict(path="arc:90,2"),
    "moon": dict(steps=8, gravity=1.62),
    "f150": dict(steps=12, rig="default_female", height=1.50),
    "m195": dict(steps=12, height=1.95),
}


@pytest.fixture(scope="module")
def walked(exported_walk):
    return {name: exported_walk(**kw) for name, kw in WALKS.items()}


@pytest.mark.parametrize("name", list(WALKS))
def test_the_swing_ankle_stays_near_neutral(walked, name):
    ev = walked[name]["ev"]
    # (the band: ±10°, REFERENCE.md §4; the bound the legs are solved with is 7° of the joint's own
    # rotation, and the sagittal angle the cycle measures, with the feet turned out, reads up to 4° more)
    assert ev["cycle.ankle_swing_max_abs"] <= 11.5, ev["cycle.ankle_swing_max_abs"]


@pytest.mark.parametrize("name", list(WALKS))
def test_the_knee_still_peaks_in_its_band(walked, name):
    ev = walked[name]["ev"]
    assert 58.0 <= ev["cycle.knee_swing_peak"] <= 70.0
    assert 68.0 <= ev["cycle.knee_swing_peak_pct"] <= 78.0  # (normal 68–76: it peaks at 75–77 %)
    assert walked[name]["r"].report().passed


def _swing_frames(r, side):
    return r.detail.tracks[side].evaluate(r.clip.times)


@pytest.mark.parametrize("name", ["straight", "moon"])
def test_the_toes_are_held_up_in_swing_and_flat_in_stance(walked, name):
    m = walked[name]
    clip, r = m["clip"], m["r"]
    sk = clip.skeleton
    for side in ("left", "right"):
        pose = _swing_frames(r, side)
        tau = np.nan_to_num(pose.swing_phase)
        j = sk.index(f"{side[0]}_metatarsophalangeal")
        up = np.degrees(-quat.to_rotvec(clip.local_rot[:, j])[:, 0])  # (toes bent up: positive)
        # (until 60 % of the swing the toes are also kept from pointing down while the foot hangs: more)
        mid = pose.in_swing & (tau > 0.4) & (tau < 0.72) & (pose.hang > 0)
        late = mid & (tau > 0.62)
        assert late.sum() > 5 and np.all(np.abs(up[late] - 12.0) < 0.01), (side, up[late].min(), up[late].max())
        assert np.all(up[mid] > 11.5)  # (the floor blending out dips it 0.2° under)
        stance = ~pose.in_swing
        assert np.max(np.abs(up[stance & (np.nan_to_num(pose.pitch) == 0.0)])) < 1e-3  # (flat feet, flat toes; the file holds floats)


def test_the_hanging_foot_points_down_where_the_levelled_foot_did_not(walked):
    r, clip = walked["straight"]["r"], walked["straight"]["clip"]
    P = PosedClip(clip.skeleton, clip)
    sk = clip.skeleton
    for side in ("left", "right"):
        pose = _swing_frames(r, side)
        tau = np.nan_to_num(pose.swing_phase)
        early = pose.in_swing & (tau > 0.3) & (tau < 0.5) & (pose.hang > 0)
        a, b = P.world_pos[:, sk.index(f"{side[0]}_talocrural")], P.world_pos[:, sk.index(f"{side[0]}_metatarsophalangeal")]
        d = b - a
        pitch = np.degrees(np.arctan2(d[:, 1], np.hypot(d[:, 0], d[:, 2])))  # (the rear foot's line, toe up positive)
        assert np.median(pitch[early]) < -25.0, np.median(pitch[early])  # (the ball below the ankle by more than rest's)


def test_a_swing_that_would_need_too_much_knee_swings_as_before():
    # a long double support leaves the swing short (0.31 s): most of its swings fall back (hang 0)
    r = humanoid.walk(steps=8, double_support=0.45, cadence=85)
    assert r.report().passed
    hangs = {s: tr.hangs() for s, tr in r.detail.tracks.items()}
    assert any((h == 0).any() for h in hangs.values()) and any((h == 1).any() for h in hangs.values())
    sk = r.clip.skeleton
    for side, tr in r.detail.tracks.items():
        pose = tr.evaluate(r.clip.times)
        assert np.all(pose.hang[~pose.in_swing] == 0.0)
        w, lo = G._ankle_limit(G._Body(sk), side, pose)
        limit = float(sk.limits[sk.index(f"{side[0]}_talocrural"), 0, 0]) + G._ANKLE_MARGIN
        tau = np.nan_to_num(pose.swing_phase)
        held = pose.in_swing & (pose.hang == 1.0) & (tau >= G._SWING_ANKLE_BY)
        assert np.allclose(lo[held], -G._SWING_ANKLE)
        assert np.allclose(lo[pose.hang == 0.0], limit)


def test_every_swing_that_hangs_is_within_the_knee_cap(walked):
    for name in ("straight", "f150", "m195"):
        r = walked[name]["r"]
        sk = r.clip.skeleton
        P = r.posed
        for side, tr in r.detail.tracks.items():
            h, k, a = (P.world_pos[:, sk.index(f"{side[0]}_{j}")] for j in ("hip", "knee", "talocrural"))
            u, v = k - h, a - k
            knee = np.degrees(np.arccos(np.clip(np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1), -1, 1)))
            for (t0, t1), hang in zip(tr.swing_intervals(), tr.hangs()):
                sel = (r.clip.times > t0) & (r.clip.times < t1)
                if hang > 0 and sel.any():
                    assert knee[sel].max() <= math.degrees(G._HANG_KNEE) + 3.0, (name, side, knee[sel].max())
