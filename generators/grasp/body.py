"""The body a grasp keeps out of: the reaching arm's capsules against the rest of the body.

The body is :func:`humanoid.clearance.body_capsules` (the capsule model of the skinned body:
pelvis, torso, neck, head, the other arm, the legs); the reaching arm is its upper arm (less the
third next to the shoulder, which belongs to the shoulder girdle and always meets the trunk),
its forearm, and the hand's own capsules (:mod:`.hand`: a capsule per bone, the metacarpals
making the palm). :class:`BodyModel` measures, frame by frame, how far the arm's surface stays
off the body's (negative: it enters it by that much), and how far points (a target, an
object's vertices) are from the body.
"""

from __future__ import annotations

import numpy as np

from humanoid import hanim
from humanoid.clearance import Capsules, body_capsules, clearance, point_clearance

from . import hand as hd

__all__ = ["BodyModel", "BODY_MARGIN", "BODY_TOL", "TARGET_MARGIN"]

#: The reaching arm may press this far (m) into the body's capsule model, and no farther (the grasp's
#: check ``body.arm_clearance``). Why 5 mm: measured on :mod:`humanoid.skin`'s vertices at rest, the
#: capsules follow the skinned arm to 3.4 mm (the skin outside) and the thigh exactly, but the torso
#: only to ±13 mm and the pelvis to −11..+24 mm, so 5 mm into the model is, on the skin, anything from
#: a gap to a light press; and where a forearm rests on a thigh or a belly the soft tissue of both
#: (skin and subcutaneous fat, of the order of a centimetre) gives by a few millimetres under the
#: arm's own weight. Much deeper and the skinned arm visibly sinks into the limb it lies on. The
#: generator keeps the arm :data:`BODY_MARGIN` outside instead, so the check has 9 mm to spare.
BODY_TOL = 0.005
#: Where it can, the generator keeps the reaching arm this far (m) off the body's capsule model, at the
#: grasp and on every frame of the reach (the smoothing of the elbow's swivel and the balance's last
#: shifts move it by a millimetre or two).
BODY_MARGIN = 0.004
#: A target point must be at least this far (m) outside the body at the start: the palm's centre goes
#: to it, and the hand around that point is 3 cm thick (palm and curled fingers).
TARGET_MARGIN = 0.03
#: The fraction of the upper arm next to the shoulder that is left out (the shoulder girdle's).
_SHOULDER_PART = 1.0 / 3.0


def _hand_capsules(skeleton, side: str) -> Capsules:
    m = hd.hand_model(skeleton, side)
    parts, joints, offsets, radii = [], [], [], []
    for d in m.digits:
        for k in range(d.size):
            end = (d.joints[k + 1], np.zeros(3)) if k + 1 < d.size else (d.joints[k], np.asarray(d.tip))
            parts.append(f"{hanim.prefix(side)}hand")
            joints.append((d.joints[k], end[0]))
            offsets.append((np.zeros(3), end[1]))
            radii.append(d.radii[k])
    return Capsules(tuple(parts), joints, offsets, radii)


class BodyModel:
    """The reaching arm of ``side`` and the rest of the body, as capsules (read-only).

    Attributes
    ----------
    arm : Capsules
        The reaching arm: ``<p>upper_arm`` (its distal two thirds; not measured against the torso),
        ``<p>forearm``, ``<p>hand``.
    body : Capsules
        Everything else: pelvis, torso, neck, head, the other arm, both legs.
    """

    def __init__(self, skeleton, side: str):
        pre = hanim.prefix(side)
        caps = body_capsules(skeleton)
        self.side = side
        self.body = caps.without([pre + "upper_arm", pre + "forearm", pre + "hand"])
        ua = caps.select([pre + "upper_arm"])
        # the upper arm from a third of the way down: the same joints, the first end moved along the bone
        world_rot, world_pos = skeleton.rest_pose()
        ends = ua.ends(world_rot, world_pos)[0]
        start = ends[0] + _SHOULDER_PART * (ends[1] - ends[0])
        r0 = ua.radii[0, 0] + _SHOULDER_PART * (ua.radii[0, 1] - ua.radii[0, 0])
        upper = Capsules.at_rest(skeleton, [pre + "upper_arm"], [ua.joints[0]], [[start, ends[1]]], [[r0, ua.radii[0, 1]]])
        self.arm = upper + caps.select([pre + "forearm"]) + _hand_capsules(skeleton, side)

    def arm_parts(self, names) -> tuple:
        """The arm's part names for ``names`` without the side prefix (``"forearm"`` -> ``"l_forearm"``)."""
        return tuple(hanim.prefix(self.side) + n for n in names)

    def arm_clearance(self, world_rot, world_pos, *, parts=None):
        """The arm's clearance off the body in poses ``(T, J, 4)``, ``(T, J, 3)``: the smallest per
        frame ``(T,)`` (m, negative inside) and, per frame, the arm part and body part where it is."""
        arm, clear, ia, ib = self._worst(world_rot, world_pos, parts)
        return clear, [arm.parts[i] for i in ia], [self.body.parts[i] for i in ib]

    def _worst(self, world_rot, world_pos, parts):
        """The arm's capsules, and per frame the smallest clearance and the pair (arm, body capsule) that has it."""
        arm = self.arm if parts is None else self.arm.select(parts)
        c = clearance(arm, self.body, world_rot, world_pos)
        c[:, self._skip(arm)] = np.inf
        flat = c.reshape(c.shape[0], -1)
        k = np.argmin(flat, axis=1)
        ia, ib = np.unravel_index(k, c.shape[1:])
        return arm, flat[np.arange(c.shape[0]), k], ia, ib

    def _skip(self, arm: Capsules) -> np.ndarray:
        """The pairs not measured ``(len(arm), len(body))``: the upper arm and the torso, which the shoulder
        joins (reaching across the chest the upper arm lies against it: soft tissue the capsules cannot model)."""
        ua = np.array([p == hanim.prefix(self.side) + "upper_arm" for p in arm.parts])
        torso = np.array([p == "torso" for p in self.body.parts])
        return ua[:, None] & torso[None, :]

    def point_clearance(self, points, world_rot, world_pos):
        """The distance (m) of ``points (N, 3)`` from the body's surface in one pose (negative inside),
        ``(N,)``, and the body part nearest each point."""
        c = point_clearance(np.asarray(points, dtype=np.float64), self.body, world_rot, world_pos)
        k = np.argmin(c, axis=1)
        return c[np.arange(c.shape[0]), k], [self.body.parts[i] for i in k]
