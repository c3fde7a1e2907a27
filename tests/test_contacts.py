"""Contacts on feet planted, sliding, hovering and sinking by known amounts; contacts detected from the motion."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import (
    PELVIS_Y,
    SHANK,
    SOLES,
    THIGH,
    Z,
    all_contact,
    biped,
    standing,
    synthetic_walk,
)

from humanoid import quat
from humanoid.contacts import (
    ContactSchedule,
    MissingSitesError,
    contact_checks,
    detect_contacts,
    group_feet,
    heel_of,
)
from humanoid.geometry import runs
from humanoid.ground import Ground, Patch
from humanoid.motion import Clip
from humanoid.posed import PosedClip
from humanoid.skeleton import Skeleton


@pytest.fixture(scope="module")
def walk():
    return synthetic_walk()


# ---------------------------------------------------------------------------- contacts


def test_planted_feet_pass_every_contact_check():
    skel = biped()
    rep = contact_checks(PosedClip(skel, standing(skel, 30)), all_contact(30))
    assert rep.passed, rep.to_table()
    assert {c.name for c in rep.checks} == {
        "contact.height.left", "contact.drift.left", "contact.height.right", "contact.drift.right", "ground.penetration",
        "feet.overlap",
    }
    assert all(c.value == pytest.approx(0.0, abs=1e-9) for c in rep.checks)
    assert rep.figure("foot_skating_ratio").value == 0.0


def test_sliding_foot_fails_the_drift_check_and_names_the_foot():
    skel = biped()
    T = 30
    local = np.tile(quat.IDENTITY, (T, skel.num_joints, 1))
    leg = THIGH + SHANK  # hip to ankle
    slide = np.linspace(0.0, 0.003, T)  # the left sole slides 3 mm sideways during its stance
    local[:, skel.index("l_hip")] = quat.from_axis_angle(Z, np.arcsin(slide / leg))
    local[:, skel.index("l_talocrural")] = quat.from_axis_angle(Z, -np.arcsin(slide / leg))  # sole stays flat
    rep = contact_checks(PosedClip(skel, standing(skel, T, local=local)), all_contact(T))
    left, right = rep.check("contact.drift.left"), rep.check("contact.drift.right")
    assert not left.passed and left.value == pytest.approx(3.0, abs=1e-6)
    assert "left foot" in left.detail and "l_" in left.detail
    assert right.passed and right.value == 0.0
    assert rep.failures == ("contact.drift.left",)


def test_hovering_foot_fails_the_height_check():
    skel = biped()
    root = np.broadcast_to(skel.rest_translation[0] + [0, 0.003, 0], (20, 3))
    rep = contact_checks(PosedClip(skel, standing(skel, 20, root=root)), all_contact(20))
    for foot in ("left", "right"):
        c = rep.check(f"contact.height.{foot}")
        assert not c.passed and c.value == pytest.approx(3.0, abs=1e-9)
    assert rep.check("contact.drift.left").passed and rep.check("ground.penetration").passed


def test_joint_under_the_ground_fails():
    probe = dict(name="l_radiocarpal", parent="humanoid_root", translation=[0.3, -PELVIS_Y - 0.005, 0.0])
    skel = biped(extra=[probe])
    rep = contact_checks(PosedClip(skel, standing(skel, 10)), all_contact(10))
    c = rep.check("ground.penetration")
    assert not c.passed and c.value == pytest.approx(5.0, abs=1e-9) and "l_radiocarpal" in c.detail
    # on a 1 cm platform under the feet only, the soles are inside it, not in contact height
    plat = Ground(patches=[Patch([0.0, 0.0], [0.2, 0.2], 0.01)], default=0.0)
    rep = contact_checks(PosedClip(biped(), standing(biped(), 10)), all_contact(10), plat)
    assert rep.check("contact.height.left").value == pytest.approx(10.0)
    assert rep.check("ground.penetration").value == pytest.approx(10.0)


def test_field_skating_ratio_counts_frame_pairs_as_stated():
    skel = biped()
    T = 21
    root = np.tile(skel.rest_translation[0], (T, 1))
    root[5:10, 2] += 0.03 * np.arange(1, 6)  # five steps of 3 cm while on the floor, then stands
    root[10:, 2] = root[9, 2]
    rep = contact_checks(PosedClip(skel, standing(skel, T, fps=30.0, root=root)), all_contact(T))
    assert rep.figure("foot_skating_ratio").value == pytest.approx(5 / 20)
    # 3 cm at 30 fps is 0.9 m/s, above 0.5 m/s: the speed form counts the same pairs
    assert rep.figure("foot_skating_ratio_speed").value == pytest.approx(5 / 20)
    assert not rep.check("contact.drift.left").passed


def test_detect_contacts_thresholds_and_debouncing():
    skel = Skeleton.from_parent_names(
        [dict(name="root", parent=None, translation=[0, 0, 0])], sites=[("s", "root", [0, 0, 0], "sole")]
    )
    T = 40
    y = np.full(T, 0.05)
    y[0:12] = 0.0  # on the floor
    y[12] = 0.02  # one frame up: a glitch, filled
    y[13:25] = 0.005  # within 1 cm: still contact
    y[30:32] = 0.0  # a two-frame touch: dropped
    y[36:] = 0.0  # on the floor again until the end
    clip = Clip(skel, np.arange(T) / 30.0, np.stack((0 * y, y, 0 * y), -1), np.tile(quat.IDENTITY, (T, 1, 1)), 30.0)
    c = detect_contacts(PosedClip(skel, clip))["s"]
    want = np.zeros(T, bool)
    want[0:25] = True
    want[36:] = True
    np.testing.assert_array_equal(c, want)
    # moving fast on the floor is no contact
    z = np.where(np.arange(T) >= 20, 0.01 * (np.arange(T) - 20), 0.0)  # 0.3 m/s from frame 20
    clip = Clip(skel, np.arange(T) / 30.0, np.stack((0 * z, 0 * z, z), -1), np.tile(quat.IDENTITY, (T, 1, 1)), 30.0)
    c = detect_contacts(PosedClip(skel, clip))["s"]
    assert c[:20].all() and not c[21:].any()


def test_detect_contacts_recovers_the_planned_schedule_of_the_walk(walk):
    skel, clip, planned, _ = walk
    found = detect_contacts(PosedClip(skel, clip))
    assert found.sites == SOLES
    for k in range(len(SOLES)):
        ps, pe = runs(planned.contact[:, k])
        keep = pe - ps + 1 >= 3  # the plan's one-frame contact at the clip's last frame is too short to detect
        ps, pe = ps[keep], pe[keep]
        fs, fe = runs(found.contact[:, k])
        assert ps.size == fs.size
        assert np.all(np.abs(fs - ps) <= 2) and np.all(np.abs(fe - pe) <= 2)
    # and the detected contacts of a planted walk still pass (the edge frames add < 2 mm)
    assert contact_checks(PosedClip(skel, clip), found).passed


def test_schedule_validation():
    with pytest.raises(ValueError, match=r"shape \(T, 2\)"):
        ContactSchedule(("a", "b"), np.zeros((5, 3), bool))
    with pytest.raises(ValueError, match="unique"):
        ContactSchedule(("a", "a"), np.zeros((5, 2), bool))
    with pytest.raises(ValueError, match="not in the schedule"):
        ContactSchedule(("a",), np.zeros((5, 1), bool), feet={"left": ("b",)})
    skel = biped()
    with pytest.raises(ValueError, match="has 5 frames, the clip 10"):
        contact_checks(PosedClip(skel, standing(skel, 10)), all_contact(5))
    bare = Skeleton(["m"], np.array([-1]), [[0.0, 1.0, 0.0]], mass=[1.0])
    with pytest.raises(MissingSitesError, match="no sole sites"):
        detect_contacts(PosedClip(bare, standing(bare, 5)))


def test_feet_are_grouped_by_leg_and_named_by_side():
    skel = biped()
    feet = group_feet(skel, SOLES)
    assert feet == {"left": [0, 1, 2, 3], "right": [4, 5, 6, 7]}
    assert heel_of(skel, SOLES, feet["left"]) == 0
    # legs whose names say no side are named by their joint
    rows = [dict(name="root", parent=None, translation=[0, 1, 0], mass=1.0)]
    rows += [dict(name=f"leg{k}", parent="root", translation=[0.1 * k, -1, 0]) for k in (1, 2)]
    odd = Skeleton.from_parent_names(rows, sites=[(f"p{k}", f"leg{k}", [0, 0, 0], "sole") for k in (1, 2)])
    assert group_feet(odd, ("p1", "p2")) == {"leg1": [0], "leg2": [1]}
    # a schedule may name its feet; the checks then use those names
    sched = ContactSchedule(SOLES, np.ones((10, 8), bool), feet={"A": SOLES[:4], "B": SOLES[4:]})
    rep = contact_checks(PosedClip(skel, standing(skel, 10)), sched)
    assert {c.name for c in rep.checks} >= {"contact.drift.A", "contact.height.B"}
