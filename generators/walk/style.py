"""The walk's style knobs: arm swing, trunk lean, bounce, knee bend and hip sway.

Five numbers an animator turns, each mapped onto the :class:`~generators.walk.generate.WalkOptions`
the generator already plans with, so that the physics (the reach, the ZMP plan, the dynamics
filter) sees the styled body and not a pose painted over a balanced one:

============  =======================  ==========================================================
knob          range (default)          what it changes
============  =======================  ==========================================================
arm_swing     0–1.6 (1)                × the shoulders' swing and the elbows' extra bend in the
                                       forward swing (``arm_swing``, ``elbow_swing``): 0 arms
                                       that hang, 1.6 a march
trunk_lean    0–10° (3°)               the lumbar spine's forward bend at full speed
                                       (``trunk_lean``, shared by vl5, vl3 and vl1; less while
                                       the walk speeds up and slows down): the trunk line, hips
                                       to the neck's base, leans by about 0.6 of it
bounce        0.5–1.5 (1)              × the pelvis's rise and fall from step to step
                                       (``bounce``, :func:`generators.walk.generate._root_height`):
                                       below 1 the peaks over the stance leg are lowered
                                       towards the dips of double support, above 1 the dips
                                       are deepened; the pelvis is only ever lowered, so every
                                       foot stays within reach
knee_bend     2–20° (5°)               the least flexion of a stance knee (``min_knee_flexion``,
                                       what the pelvis height is planned for): 2° straight-
                                       legged, 20° a relaxed, knee-soft walk
hip_sway      0–2 (1)                  × the pelvis's list (obliquity, the swing side's hip
                                       dropping) and its transverse rotation with the stride
                                       (``pelvis_obliquity``, ``pelvis_rotation``)
============  =======================  ==========================================================

Inside these ranges every check of the report holds on the test walks (straight, 90° arc,
S-curve, stairs, the Moon, rigs of 1.50 and 1.95 m; ``tests/test_style.py`` walks each range's
ends). Outside them the walk is refused before any work (a :class:`ValueError` naming the knob
and its range; the command exits with status 2).

Knobs left at ``None`` keep what the options say, so a style given in part changes only its own
parts. Angles are radians here, degrees in a footprint file's ``gait`` block (or its ``units``)
and on the command line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from generators.footsteps import STYLE_ANGLES as ANGLES

__all__ = ["GaitStyle", "RANGES", "FIELDS", "ANGLES"]

_DEG = math.pi / 180.0

#: each knob's range (radians for the angles)
RANGES = {
    "arm_swing": (0.0, 1.6),
    "trunk_lean": (0.0, 10.0 * _DEG),
    "bounce": (0.5, 1.5),
    "knee_bend": (2.0 * _DEG, 20.0 * _DEG),
    "hip_sway": (0.0, 2.0),
}


@dataclass(frozen=True)
class GaitStyle:
    """How the walk carries itself (module docstring: the ranges and what each knob does).

    >>> from generators.walk.generate import WalkOptions
    >>> o = GaitStyle(arm_swing=0.5, knee_bend=math.radians(12)).options(WalkOptions())
    >>> round(math.degrees(o.arm_swing), 1), round(math.degrees(o.min_knee_flexion), 1)
    (11.0, 12.0)
    >>> GaitStyle(bounce=3)
    Traceback (most recent call last):
    ...
    ValueError: bounce is 3; it must be within 0.5–1.5
    """

    arm_swing: float | None = None
    trunk_lean: float | None = None
    bounce: float | None = None
    knee_bend: float | None = None
    hip_sway: float | None = None

    def __post_init__(self):
        for name in FIELDS:
            v = getattr(self, name)
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
            lo, hi = RANGES[name]
            if not (lo - 1e-12 <= float(v) <= hi + 1e-12):
                raise ValueError(f"{name} is {_shown(name, float(v))}; it must be within {_shown(name, lo, hi)}")
            object.__setattr__(self, name, float(v))

    @property
    def given(self) -> dict:
        """The knobs that are set."""
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}

    def merged(self, other: "GaitStyle") -> "GaitStyle":
        """This style with ``other``'s knobs set where ``other`` sets them."""
        return replace(self, **other.given)

    def options(self, opts):
        """``opts`` (a :class:`~generators.walk.generate.WalkOptions`) with this style's knobs applied;
        the scales multiply the defaults of :class:`WalkOptions`, so a style does not compound with
        itself."""
        base = type(opts)()
        change = {}
        if self.arm_swing is not None:
            change.update(arm_swing=base.arm_swing * self.arm_swing, elbow_swing=base.elbow_swing * self.arm_swing)
        if self.trunk_lean is not None:
            change["trunk_lean"] = self.trunk_lean
        if self.bounce is not None:
            change["bounce"] = self.bounce
        if self.knee_bend is not None:
            change["min_knee_flexion"] = self.knee_bend
        if self.hip_sway is not None:
            change.update(pelvis_obliquity=base.pelvis_obliquity * self.hip_sway,
                          pelvis_rotation=base.pelvis_rotation * self.hip_sway)
        return replace(opts, **change) if change else opts


FIELDS = tuple(f.name for f in fields(GaitStyle))  # (the footprint file's gait block names the same: footsteps.STYLE_FIELDS)


def _shown(name: str, *values: float) -> str:
    if name in ANGLES:
        return "–".join(f"{math.degrees(v):g}°" for v in values)
    return "–".join(f"{v:g}" for v in values)
