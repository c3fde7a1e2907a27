"""Footprints: the data, the footprint file, validation, the footstep planner and gait parameters.

A walk is a sequence of :class:`Footprint` s, alternating left and right, the
way 3ds Max's Biped lays them down. The walk generator consumes a
:class:`FootstepPlan`: footprints whose landing times and stance durations are
all known, plus the :class:`GaitParams` they were timed with.

Conventions
-----------
Y up, the ground is the x–z plane, metres, seconds, radians in the Python API
(degrees in footprint files). A ground point is ``(x, z)``. **Heading** is a
right-handed rotation about +Y: heading 0 faces +Z, heading +90° faces +X. The
character's left at heading ``h`` is ``(cos h, -sin h)`` (at heading 0 that is
+X), its forward ``(sin h, cos h)``. So a heading that *increases* turns the
character to its **left** (counter-clockwise seen from above), and every signed
turn in this module (``Arc.angle``, a polyline corner) is positive to the left.

A footprint's ``position`` is the ground point under the ankle joint centre
when the foot is flat, ``height`` the ground's height there; ``time`` is heel
strike on it, ``duration`` how long the foot stays (heel strike → toe off).

What a walk is
--------------
* The walk **starts standing** on footprints 0 and 1 (both planted from their
  ``time``; the two may share it) and **ends standing** on the last two, which
  stay planted until :attr:`FootstepPlan.end_time`. The foot on footprint 0
  takes the first step (to footprint 2).
* Footprint ``k >= 2`` is reached by the foot leaving footprint ``k - 2``: it
  lifts off at ``footprints[k-2].time + footprints[k-2].duration`` and swings
  until ``footprints[k].time``. One foot is always down (a walk, not a run).

Timing (:func:`plan_footprints`)
--------------------------------
With ``T = 60 / cadence`` (the step period) and ``d = double_support`` (the
fraction of a gait cycle ``2 T`` with both feet down, both periods together),
a steady step has stance ``(1 + d) T``, swing ``(1 - d) T`` and two double
supports of ``d T`` per cycle of ``2 T``. Missing landing times are filled as

* ``t0 = start_time``, ``t1 = t0`` (standing);
* ``t2 = t1 + START_SHIFT · T + (1 - d) T``: the weight shifts onto the standing
  foot for :data:`START_SHIFT` step periods before the first foot lifts;
* ``t_k = t_{k-1} + T`` in the middle, and ``t_last = t_{last-1} + CLOSING_STEP · T``
  for the step that closes the feet (a slower last step).

Missing durations: the foot on footprint ``k`` lifts off ``(1 - d) · min(Δ, T)``
before it lands on ``k + 2``, where ``Δ = t_{k+2} - t_{k+1}`` (so the swing of a
steady step is ``(1 - d) T`` and a slow step lengthens the double support, not
the swing); the last two footprints stay until ``end_time = t_last + SETTLE · T``.

Limits (:func:`validate`)
-------------------------
All reach limits are multiples of the leg length ``L`` (hip → knee → ankle bone
lengths, ≈ 0.49 × stature; 0.86 m for the 1.75 m default rig):

=============================  ====================  =========================================
constant                       value                 what it bounds
=============================  ====================  =========================================
:data:`MAX_STEP`               1.2 L (1.03 m)        3-D distance between consecutive footprints
                                                     (both feet planted at double support)
:data:`MAX_STRIDE`             2.2 L (1.89 m)        distance between successive footprints of
                                                     the same foot (the swing)
:data:`MAX_LATERAL`            0.7 L (0.60 m)        sideways distance between consecutive
                                                     footprints, across the previous one's heading
:data:`CROSSOVER_TOLERANCE`    0.025 L (2.1 cm)      how far a foot may land on the wrong side of
                                                     the previous (other) foot's line
:data:`MAX_RISE`               0.29 L (0.25 m)       height change between consecutive footprints
:data:`MAX_TURN`               45°                   heading change between consecutive footprints
:data:`MIN_SWING`              0.7 √(L/g) (0.21 s)   the shortest swing the limb can make
:data:`MAX_SWING_SPEED`        1.35 √(g L) (3.9 m/s) the swinging foot's mean speed, footprint to
                                                     footprint (the swing leg's inertia moves the
                                                     ZMP out of the stance foot beyond it)
:data:`MIN_DOUBLE_SUPPORT`     0.165 √(L/g) (49 ms)  both feet down, heel strike to the other
                                                     foot's toe off: the weight's hand-over
:data:`MAX_TOE_OUT`            20°                   ``GaitParams.toe_out`` either way
=============================  ====================  =========================================

Normal walking sits well inside them: step 0.84 L, stride 1.67 L, swing 1.39 √(L/g), the
swinging foot at 1.2 √(g L), double supports of 0.35 √(L/g).

The walking envelope (:meth:`GaitParams.check`)
-----------------------------------------------
What the generator guarantees to walk with every check passing; beyond it a plan is refused
(``ValueError`` naming the parameter and the range). By dynamic similarity cadences scale
with ``√(g / L)`` and speeds with ``√(g L)``; the figures in brackets are for the default
0.86 m leg at 9.81 m/s²:

=============================  ===========================  ====================================
parameter                      range                        why
=============================  ===========================  ====================================
``gravity``                    1.0–12 m/s²                  :data:`GRAVITY_RANGE`: below 1 m/s² a
                                                            step takes seconds; the Moon 1.62,
                                                            Mars 3.71, Earth 9.81 (at 25 the
                                                            ZMP left the support at corners)
``double_support``             0.05–0.45 of the cycle       :data:`DOUBLE_SUPPORT_RANGE`: race
                                                            walking to the slowest shuffle
``cadence``                    60–150 steps/min at the      :data:`CADENCE_RANGE`: slow to brisk
                               reference, scaled            walking (normal 90–125, REFERENCE §4)
``step_length``                ≤ 1.0 L (0.86 m); 0.85 L at  :func:`max_gait_step`: longer steady
                               a double support of 0.45     steps need more knee than 70°
the steady swing and double    :data:`MAX_SWING_SPEED`,     a fast cadence with a long double
support                        :data:`MIN_DOUBLE_SUPPORT`   support leaves the swing too little
                                                            time (0.45 needs ≤ 90 steps/min)
=============================  ===========================  ====================================

The four together keep the speed at Froude number ``v² / (g L)`` ≤ 0.37 (the fastest: steps of
1.0 L at 123 steps/min with a double support of 0.10, 1.76 m/s), below the 0.5 where people
break into a run (Alexander 1989; Kram, Domingo & Ferris 1997, also in lowered gravity). The
swing speed, the hand-over and the gravity were narrowed (from 1.5 √(g L), 0.085 √(L/g) and
25 m/s²), and the walk's frame rate is held in its own time (``generate._check_walk_rate``), to
what a grid of the envelope's corners measured to pass (``bench/envelope.py``: statures 1.4,
1.75 and 2.2 m, gravities 1, 1.62, 3.71, 9.81 and 12 m/s², 24, 60 and 240 frames per second,
the fastest cadence at double supports of 0.05, 0.2 and 0.45 and with the longest steps at 0.2
and 0.45: 164 of the 165 corners admitted pass; README).

Planner (:func:`plan_path`)
---------------------------
Paths: :class:`Straight` (``steps=`` or ``distance=``), :class:`Arc`, :class:`Polyline`,
:class:`HermiteCurve`. The standing pairs straddle the path's start and end,
``stance_width`` apart; the walking feet land ``step_width / 2`` either side of the
path, heading along it turned outward by ``toe_out``. "N steps" are the N footfalls
after the standing pair, so a plan has N + 2 footprints; their lengths along the path,
in (local) step lengths, are ``0.5, 1, ..., 1, 0.5, 0``: half a step to start, half a
step to slow down, and the closing step beside the last. A path tighter than
:data:`MIN_TURN_RADIUS` (0.25 L) raises ``ValueError``.

Examples
--------
>>> params = GaitParams.default_for(0.86)
>>> round(params.cadence), round(params.step_length, 3), round(params.speed, 2)
(117, 0.718, 1.4)
>>> plan = plan_path(Straight(steps=6), params, leg_length=0.86)
>>> len(plan.footprints), plan.footprints[2].side
(8, 'left')
>>> [float(round(f.position[1] / params.step_length, 3)) for f in plan.footprints]  # z in steps
[0.0, 0.0, 0.5, 1.5, 2.5, 3.5, 4.0, 4.0]
>>> [f.side[0] for f in plan.footprints]
['l', 'r', 'l', 'r', 'l', 'r', 'l', 'r']
>>> plan.support_at(0.5), plan.support_at(0.7)  # standing, then on the right foot alone
((0, 1), (1,))
"""

from __future__ import annotations

import json
import math
import numbers
import os
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from humanoid.errors import HumanoidError
from humanoid.geometry import wrap_angle
from humanoid.interp import HermitePath
from humanoid.limits import MAX_FOOTPRINTS, LimitError, shown

__all__ = [
    "FootprintError",
    "Footprint",
    "GaitParams",
    "FootstepPlan",
    "Straight",
    "Arc",
    "Polyline",
    "HermiteCurve",
    "plan_path",
    "plan_footprints",
    "validate",
    "min_swing_time",
    "load_footprints",
    "load_gait",
    "load_style",
    "STYLE_FIELDS",
    "STYLE_ANGLES",
    "save_footprints",
    "running_max",
    "MAX_STEP",
    "MAX_STRIDE",
    "MAX_LATERAL",
    "CROSSOVER_TOLERANCE",
    "MAX_RISE",
    "MAX_TURN",
    "MIN_SWING",
    "MAX_SWING_SPEED",
    "MIN_DOUBLE_SUPPORT",
    "GRAVITY_RANGE",
    "DOUBLE_SUPPORT_RANGE",
    "CADENCE_RANGE",
    "MAX_GAIT_STEP",
    "GAIT_STEP_PER_DOUBLE_SUPPORT",
    "max_gait_step",
    "MAX_TOE_OUT",
    "START_SHIFT",
    "CLOSING_STEP",
    "SETTLE",
    "MIN_TURN_RADIUS",
]

SIDES = ("left", "right")

# ------------------------------------------------------------------ limits (see the table above)
MAX_STEP = 1.2  #: × leg length: consecutive footprints, 3-D distance between ankle ground points
MAX_STRIDE = 2.2  #: × leg length: successive footprints of the same foot
MAX_LATERAL = 0.7  #: × leg length: sideways distance across the previous footprint's heading
CROSSOVER_TOLERANCE = 0.025  #: × leg length: landing on the wrong side of the other foot's line
MAX_RISE = 0.29  #: × leg length: height change between consecutive footprints (0.25 m for 0.86 m)
MAX_TURN = math.radians(45.0)  #: heading change between consecutive footprints
MIN_SWING = 0.7  #: × √(leg length / gravity): the shortest swing, seconds
MAX_SWING_SPEED = 1.35  #: × √(gravity × leg length): the swinging foot's mean speed, m/s
MIN_DOUBLE_SUPPORT = 0.165  #: × √(leg length / gravity): the shortest double support, seconds

# ------------------------------------------------------------------ the walking envelope (GaitParams.check)
GRAVITY_RANGE = (1.0, 12.0)  #: m/s²
DOUBLE_SUPPORT_RANGE = (0.05, 0.45)  #: fraction of the gait cycle with both feet down
CADENCE_RANGE = (60.0, 150.0)  #: steps/min for a 0.86 m leg at 9.81 m/s², scaled by √(g / L)
MAX_GAIT_STEP = 1.0  #: × leg length: the steady step (at double supports up to 0.25; see max_gait_step)
#: × leg length per unit of double support beyond 0.25: over a long double support the hip moves
#: less while the foot swings, so the foot swings further past it, and the knee past 70° (at 0.45
#: and steps of 1.0 L: 82°)
GAIT_STEP_PER_DOUBLE_SUPPORT = 0.75
MAX_TOE_OUT = math.radians(20.0)  #: |GaitParams.toe_out|; keeps 2 × toe-out below MAX_TURN

# ------------------------------------------------------------------ timing of starts and stops
START_SHIFT = 1.0  #: step periods of weight shift before the first foot lifts
CLOSING_STEP = 1.25  #: the step that closes the feet takes this many step periods
SETTLE = 1.0  #: step periods standing on the last two footprints after the last lands

# ------------------------------------------------------------------ planner
#: × leg length: the tightest path radius the planner follows (a polyline corner
#: is rounded to at least this radius; an ``Arc`` must not be tighter).
MIN_TURN_RADIUS = 0.25
# The planner keeps each step's path turn to this fraction of what MAX_TURN leaves
# after the toe-out of both feet, so footprints stay clear of the limit.
_PLAN_TURN_FRACTION = 0.8
# Steps may stretch to this factor of the nominal length before one more is added.
_MAX_STRETCH = 1.15
_SAMPLE_SPACING = 0.002  # m between path samples; chord error on a 0.2 m radius < 3 µm
_TIME_TOL = 1e-5  # s: "end together"; files round each time and duration to 1 µs

# ------------------------------------------------------------------ normal adult walking (REFERENCE §2, §4)
_REF_LEG = 0.86  # m, the 1.75 m default rig (thigh 0.245 H + shank 0.246 H)
_REF_GRAVITY = 9.81
_REF_CADENCE = 117.0  # steps/min
_STEP_PER_LEG = 0.41 / 0.491  # step ≈ 0.41 H, leg = 0.491 H
_STEP_WIDTH_PER_LEG = 0.085 / (0.491 * 1.75)  # 7–10 cm between heel centres at 1.75 m
_STANCE_WIDTH_PER_LEG = 2 * 0.0555 / 0.491  # hip joint centres: the rig's rest pose stands so
_TOE_OUT = math.radians(6.0)
_DOUBLE_SUPPORT = 0.2


class FootprintError(HumanoidError):
    """A footprint, footprint file or footstep plan that cannot be walked; the message names
    the footprint's index (and field) and the limit it breaks."""


def _check_count(n: int, what: str) -> None:
    """Raise :class:`humanoid.limits.LimitError` if a walk of ``n`` footprints is beyond :data:`MAX_FOOTPRINTS`."""
    if n > int(MAX_FOOTPRINTS):
        raise LimitError(f"{what} has {shown(n)} footprints; the limit is {int(MAX_FOOTPRINTS)} ({MAX_FOOTPRINTS.reason})")


# ====================================================================== small helpers
def _forward(heading):
    """Unit ground vector ``(x, z)`` the character faces at ``heading`` (radians)."""
    heading = np.asarray(heading, dtype=float)
    return np.stack([np.sin(heading), np.cos(heading)], axis=-1)


def _left(heading):
    """Unit ground vector ``(x, z)`` to the character's left at ``heading``: forward turned +90° about +Y."""
    heading = np.asarray(heading, dtype=float)
    return np.stack([np.cos(heading), -np.sin(heading)], axis=-1)


def _real(value, what: str, error=FootprintError) -> float:
    if isinstance(value, float) and math.isfinite(value):  # the common case, first (bool is no float)
        return float(value)
    if value is None:  # (a file's null)
        raise error(f"{what} must be a number, got None")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{what} must be a number, got {type(value).__name__} {shown(repr(value))}")
    try:
        value = float(value)
    except OverflowError:  # an integer beyond floats (a file's 1000...0): not finite either
        raise error(f"{what} must be finite, got an integer of {len(str(abs(value)))} digits") from None
    if not math.isfinite(value):
        raise error(f"{what} must be finite, got {value}")
    return value


def _f3(x: float, sign: str = "", digits: int = 3) -> str:
    """A length or time in a message: to the millimetre or millisecond, or in 4 significant figures when
    it is absurd (a footprint 1e300 m away is not printed in 300 digits)."""
    return f"{x:{sign}.{digits}f}" if abs(x) < 1e9 else f"{x:{sign}.4g}"


def _leg(leg_length) -> float:
    leg = _real(leg_length, "leg_length", ValueError)
    if leg <= 0:
        raise ValueError(f"leg_length must be positive, got {leg}")
    return leg


# ====================================================================== data
@dataclass(frozen=True, eq=False)
class Footprint:
    """One footprint: where and when a foot is planted.

    Parameters
    ----------
    side : {"left", "right"}
    position : array_like, shape (2,)
        ``(x, z)`` ground point under the ankle joint centre when the foot is flat, metres.
    heading : float
        Direction the foot points, radians about +Y (0 faces +Z, π/2 faces +X).
    height : float
        Height (y) of the ground under the foot, metres.
    time : float or None
        Heel strike on this footprint, seconds; ``None`` until planned.
    duration : float or None
        Heel strike → toe off, seconds, positive; ``None`` until planned.
    """

    side: str
    position: np.ndarray
    heading: float = 0.0
    height: float = 0.0
    time: float | None = None
    duration: float | None = None

    def __post_init__(self):
        if self.side not in SIDES:
            raise FootprintError(f"field 'side' must be 'left' or 'right', got {shown(repr(self.side))}")
        pos = self.position
        if type(pos) is np.ndarray and pos.dtype == np.float64 and pos.shape == (2,) and math.isfinite(pos[0] + pos[1]):
            pos = pos.copy()  # already two finite floats (as the planner makes them)
        elif isinstance(pos, (str, bytes)) or not isinstance(pos, (Sequence, np.ndarray)) or len(pos) != 2:
            raise FootprintError(f"field 'position' must be [x, z], two numbers, got {shown(repr(pos))}")
        else:
            pos = np.array([_real(p, "field 'position'") for p in pos])
        pos.setflags(write=False)
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "heading", _real(self.heading, "field 'heading'"))
        object.__setattr__(self, "height", _real(self.height, "field 'height'"))
        if self.time is not None:
            object.__setattr__(self, "time", _real(self.time, "field 'time'"))
        if self.duration is not None:
            duration = _real(self.duration, "field 'duration'")
            if duration <= 0:
                raise FootprintError(f"field 'duration' must be positive, got {duration} s")
            object.__setattr__(self, "duration", duration)

    @property
    def forward(self) -> np.ndarray:
        """Unit ground vector ``(x, z)`` the foot points along."""
        return _forward(self.heading)

    @property
    def world_pos(self) -> np.ndarray:
        """``(x, height, z)``: the ground point under the ankle in world space."""
        return np.array([self.position[0], self.height, self.position[1]])

    @property
    def toe_off(self) -> float | None:
        """``time + duration``: when the foot leaves this footprint (``None`` until planned)."""
        if self.time is None or self.duration is None:
            return None
        return self.time + self.duration


@dataclass(frozen=True)
class GaitParams:
    """How a walk steps: lengths, rhythm and gravity. Build one with :meth:`default_for`.

    Parameters
    ----------
    step_length : float
        Nominal distance along the path from one footfall to the next (other) foot's, metres
        (half a stride). Normal adult walking: ≈ 0.84 leg lengths (0.41 × stature).
    step_width : float
        Sideways distance between the left and right ankle centres while walking, metres
        (≥ 0; 7–10 cm between heel centres in adults, and the heels sit under the ankles).
    stance_width : float
        Distance between the ankle centres when standing at the start and the end, metres
        (> 0; the default rig stands with its ankles under its hip joint centres, 0.111 × stature).
    toe_out : float
        Outward rotation of each foot from the walking direction, radians (≈ 6°; negative
        is toe-in; ``|toe_out| <=`` :data:`MAX_TOE_OUT`).
    cadence : float
        Steps per minute (≈ 117 for adults at Earth gravity).
    double_support : float
        Fraction of a gait cycle with both feet down, both periods together, in (0, 0.5) (≈ 0.2).
    gravity : float
        m/s²; used by :meth:`default_for` and by the swing-speed limit.

    ``speed`` (m/s), ``step_time``, ``stance_time`` and ``swing_time`` (s) are derived; change a
    field with ``dataclasses.replace`` or set the speed with :meth:`with_speed`.
    """

    step_length: float
    step_width: float
    stance_width: float
    toe_out: float
    cadence: float
    double_support: float = _DOUBLE_SUPPORT
    gravity: float = _REF_GRAVITY

    def __post_init__(self):
        for f in fields(self):
            value = _real(getattr(self, f.name), f.name, ValueError)
            object.__setattr__(self, f.name, value)
        for name in ("step_length", "stance_width", "cadence", "gravity"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.step_width < 0:
            raise ValueError(f"step_width must be >= 0, got {self.step_width}")
        if abs(self.toe_out) > MAX_TOE_OUT:
            raise ValueError(
                f"toe_out of {shown(math.degrees(self.toe_out))}° is beyond the limit ±{math.degrees(MAX_TOE_OUT):.0f}°"
            )
        lo, hi = DOUBLE_SUPPORT_RANGE
        if not lo <= self.double_support <= hi:
            raise ValueError(f"double_support is {self.double_support:g}; the walking envelope is {lo:g}–{hi:g} "
                             "of the gait cycle (race walking to the slowest shuffle)")
        lo, hi = GRAVITY_RANGE
        if not lo <= self.gravity <= hi:
            raise ValueError(f"gravity is {self.gravity:g} m/s²; the walking envelope is {lo:g}–{hi:g} m/s² "
                             "(below it a step takes seconds; above it, past 1.2 g, the walk's balance was not "
                             "measured to hold: at 25 m/s² the ZMP left the support by 12-15 mm)")

    def check(self, leg_length: float) -> None:
        """Raise ``ValueError`` unless this gait is inside the walking envelope for a leg of
        ``leg_length`` m (the table in the module docstring): the cadence, the step length, and
        the steady step's swing speed and double support (which together keep the speed under
        the walk–run transition).

        >>> GaitParams.default_for(0.86).check(0.86)
        >>> replace(GaitParams.default_for(0.86), double_support=0.45).check(0.86)
        Traceback (most recent call last):
        ...
        ValueError: double_support 0.45 at 117 steps/min leaves the swing 0.282 s: the foot would average 5.09 m/s, beyond the 3.92 m/s a walking foot reaches (1.35 × √(g L)) for a leg of 0.860 m at 9.81 m/s²; at this double support the cadence may be at most 90 steps/min, at this cadence the double support at most 0.28
        """
        self.check_cadence(leg_length)
        self.check_steady_step(leg_length)

    def check_cadence(self, leg_length: float) -> None:
        """The cadence part of :meth:`check` (which a footprint walk's steps do not change)."""
        leg = _leg(leg_length)
        g = self.gravity
        scale = math.sqrt((g / _REF_GRAVITY) * (_REF_LEG / leg))
        lo, hi = (c * scale for c in CADENCE_RANGE)
        at = f"for a leg of {leg:.3f} m at {g:g} m/s²"
        if not lo * (1 - 1e-3) <= self.cadence <= hi * (1 + 1e-3):  # (the range as printed: the leg is 0.859 m)
            raise ValueError(
                f"cadence is {self.cadence:.4g} steps/min; the walking envelope is {lo:.0f}–{hi:.0f} steps/min {at} "
                f"(slow to brisk walking: {CADENCE_RANGE[0]:g}–{CADENCE_RANGE[1]:g} for a {_REF_LEG} m leg on Earth, "
                "scaled by dynamic similarity)"
            )

    def check_steady_step(self, leg_length: float) -> None:
        """The steady step's part of :meth:`check`: its length at this double support, and the
        swing speed and weight hand-over it leaves at this cadence."""
        leg = _leg(leg_length)
        g = self.gravity
        at = f"for a leg of {leg:.3f} m at {g:g} m/s²"
        longest = max_gait_step(self.double_support) * leg
        if self.step_length > longest * (1 + 1e-9):
            raise ValueError(
                f"step_length is {self.step_length:.3f} m; the walking envelope ends at {longest:.3f} m at a double "
                f"support of {self.double_support:g} ({max_gait_step(self.double_support):.3g} × leg length {leg:.3f} m: "
                "longer steady steps, or longer double supports, need more than 70° of knee in swing)"
            )
        d, T = self.double_support, self.step_time
        swing, stride = (1.0 - d) * T, 2.0 * self.step_length
        v_swing = MAX_SWING_SPEED * math.sqrt(g * leg)
        if stride / swing > v_swing * (1 + 1e-9):
            c_max = v_swing * (1.0 - d) * 60.0 / stride
            d_max = 1.0 - stride * self.cadence / (60.0 * v_swing)
            tail = f"at this double support the cadence may be at most {math.floor(c_max):.0f} steps/min"
            if d_max >= DOUBLE_SUPPORT_RANGE[0]:
                tail += f", at this cadence the double support at most {math.floor(d_max * 100) / 100:.2f}"
            raise ValueError(
                f"double_support {d:g} at {self.cadence:.4g} steps/min leaves the swing {swing:.3f} s: the foot would "
                f"average {stride / swing:.2f} m/s, beyond the {v_swing:.2f} m/s a walking foot reaches "
                f"({MAX_SWING_SPEED:g} × √(g L)) {at}; {tail}"
            )
        shortest = MIN_DOUBLE_SUPPORT * math.sqrt(leg / g)
        if d * T < shortest * (1 - 1e-9):
            raise ValueError(
                f"double_support {d:g} at {self.cadence:.4g} steps/min leaves {d * T * 1e3:.1f} ms with both feet down; "
                f"the weight's hand-over takes at least {shortest * 1e3:.1f} ms ({MIN_DOUBLE_SUPPORT:g} × √(L/g)) {at}: "
                f"at this double support the cadence may be at most {math.floor(60.0 * d / shortest):.0f} steps/min, "
                f"at this cadence the double support must be at least {math.ceil(shortest / T * 100) / 100:.2f}"
            )

    @classmethod
    def default_for(cls, leg_length: float, *, gravity: float = _REF_GRAVITY) -> "GaitParams":
        """Normal adult walking scaled to a leg length and a gravity by dynamic similarity.

        At Earth gravity and a 0.86 m leg (a 1.75 m adult): step 0.41 × stature (0.84 leg
        lengths), 117 steps/min, 1.4 m/s, step width 8.5 cm, toe-out 6°, double support 20 %
        (REFERENCE §4). Other legs and gravities keep the Froude number ``v² / (g L)``: every
        length scales with ``L``, step frequency with ``√(g / L)``, speed with ``√(g L)``.

        ``gravity=1.62`` gives a plausible Moon walk: the same steps at √(1.62 / 9.81) ≈ 0.41
        times the cadence (≈ 47 steps/min, 0.57 m/s for the default rig). (Apollo astronauts
        often preferred a loping gait; this is the walk dynamic similarity predicts.)

        >>> moon = GaitParams.default_for(0.86, gravity=1.62)
        >>> round(moon.cadence, 1), round(moon.speed, 2)
        (47.5, 0.57)
        """
        leg = _leg(leg_length)
        g = _real(gravity, "gravity", ValueError)
        if g <= 0:
            raise ValueError(f"gravity must be positive, got {g}")
        return cls(
            step_length=_STEP_PER_LEG * leg,
            step_width=_STEP_WIDTH_PER_LEG * leg,
            stance_width=_STANCE_WIDTH_PER_LEG * leg,
            toe_out=_TOE_OUT,
            cadence=_REF_CADENCE * math.sqrt((g / _REF_GRAVITY) * (_REF_LEG / leg)),
            double_support=_DOUBLE_SUPPORT,
            gravity=g,
        )

    def with_speed(self, speed: float) -> "GaitParams":
        """The same steps at the cadence that walks at ``speed`` m/s."""
        speed = _real(speed, "speed", ValueError)
        if speed <= 0:
            raise ValueError(f"speed must be positive, got {speed}")
        return replace(self, cadence=60.0 * speed / self.step_length)

    @property
    def step_time(self) -> float:
        """Seconds from one footfall to the next (other) foot's: ``60 / cadence``."""
        return 60.0 / self.cadence

    @property
    def speed(self) -> float:
        """Walking speed, m/s: ``step_length / step_time``."""
        return self.step_length / self.step_time

    @property
    def stance_time(self) -> float:
        """A steady step's stance: ``(1 + double_support) · step_time``."""
        return (1.0 + self.double_support) * self.step_time

    @property
    def swing_time(self) -> float:
        """A steady step's swing: ``(1 - double_support) · step_time``."""
        return (1.0 - self.double_support) * self.step_time

    def froude(self, leg_length: float) -> float:
        """Froude number ``v² / (g L)`` of this gait for a leg of ``leg_length`` m."""
        return self.speed**2 / (self.gravity * _leg(leg_length))


@dataclass(frozen=True, eq=False)
class FootstepPlan:
    """Timed footprints: what the walk generator consumes.

    Every footprint has its ``time`` and ``duration``; the sequence is checked as in
    :func:`validate` except for the limits that need the leg length (reach, swing speed),
    which :func:`plan_path` and ``plan_footprints(..., leg_length=)`` check.
    """

    footprints: tuple[Footprint, ...]
    params: GaitParams

    def __post_init__(self):
        fps = tuple(self.footprints)
        object.__setattr__(self, "footprints", fps)
        if not isinstance(self.params, GaitParams):
            raise TypeError(f"params must be GaitParams, got {type(self.params).__name__}")
        _check_types(fps)
        for k, fp in enumerate(fps):
            for name in ("time", "duration"):
                if getattr(fp, name) is None:
                    raise FootprintError(f"footprint {k}: field {name!r} is missing; plan_footprints fills it")
        _check_sequence(fps)

    @property
    def start_time(self) -> float:
        """When the walk begins: footprint 0's time (the standing start)."""
        return self.footprints[0].time

    @property
    def end_time(self) -> float:
        """When the walk ends standing: the last footprint's landing plus the settle period,
        i.e. the end of the last two stances."""
        return self.footprints[-1].toe_off

    def support_at(self, t: float) -> tuple[int, ...]:
        """Indices of the footprints a foot stands on at time ``t`` (stances are closed intervals).

        Raises ``ValueError`` outside ``[start_time, end_time]``.
        """
        t = _real(t, "t", ValueError)
        if not self.start_time <= t <= self.end_time:
            raise ValueError(f"t = {t} s is outside the plan [{self.start_time}, {self.end_time}] s")
        return tuple(k for k, fp in enumerate(self.footprints) if fp.time <= t <= fp.toe_off)


# ====================================================================== validation
def _check_types(footprints) -> None:
    for k, fp in enumerate(footprints):
        if not isinstance(fp, Footprint):
            raise TypeError(f"footprint {k} must be a Footprint, got {type(fp).__name__}")


def _check_sequence(fps: Sequence[Footprint]) -> None:
    """The checks that need neither the leg length nor the gravity: count, alternation, timing order."""
    if len(fps) < 2:
        raise FootprintError(
            f"need at least two footprints (a walk starts standing on footprints 0 and 1), got {len(fps)}"
        )
    n = len(fps)
    for k in range(1, n):
        if fps[k].side == fps[k - 1].side:
            raise FootprintError(
                f"footprint {k}: the {fps[k].side} foot twice in a row (footprint {k - 1} is {fps[k - 1].side} too); "
                "footprints must alternate sides"
            )
    for k in range(1, n):
        t, prev = fps[k].time, fps[k - 1].time
        if t is None or prev is None:
            continue
        if k == 1 and t < prev:
            raise FootprintError(
                f"footprint 1: field 'time': {_f3(t)} s is earlier than footprint 0's {_f3(prev)} s "
                "(the two standing footprints may share a time, no more)"
            )
        if k > 1 and t <= prev:
            raise FootprintError(
                f"footprint {k}: field 'time': {_f3(t)} s is not later than footprint {k - 1}'s {_f3(prev)} s; "
                "landing times must strictly increase (only footprints 0 and 1 may share one)"
            )
    for k in range(n):
        off = fps[k].toe_off
        if off is None:
            continue
        nxt = fps[k + 1].time if k + 1 < n else None
        if nxt is not None and off <= nxt:
            raise FootprintError(
                f"footprint {k}: field 'duration': {_f3(fps[k].duration)} s ends the stance at {_f3(off)} s, "
                f"not after footprint {k + 1} lands at {_f3(nxt)} s: no foot would be on the ground "
                "(a walk always keeps one down)"
            )
        again = fps[k + 2].time if k + 2 < n else None
        if again is not None and off >= again:
            raise FootprintError(
                f"footprint {k}: field 'duration': {_f3(fps[k].duration)} s keeps the foot planted until {_f3(off)} s, "
                f"but it lands on footprint {k + 2} at {_f3(again)} s: it cannot swing"
            )
    a, b = fps[-2].toe_off, fps[-1].toe_off
    if a is not None and b is not None and abs(a - b) > _TIME_TOL:
        raise FootprintError(
            f"footprints {n - 2} and {n - 1} end the walk standing: their stances must end together, "
            f"got {_f3(a)} s and {_f3(b)} s"
        )


def _longest_step(fps: list) -> tuple[int, float]:
    """The footprint ``k >= 2`` ending the longest stride, and half that stride (m; 0 for fewer
    than three footprints)."""
    if len(fps) < 3:
        return 2, 0.0
    pos = np.array([f.world_pos for f in fps], dtype=np.float64)
    half = 0.5 * np.linalg.norm(pos[2:] - pos[:-2], axis=-1)
    k = int(np.argmax(half >= half.max() - 1e-9))  # (the first of equal strides)
    return k + 2, float(half[k])


def max_gait_step(double_support: float) -> float:
    """The longest steady step, × leg length, at a double support (fraction of the cycle):
    :data:`MAX_GAIT_STEP` up to 0.25, then shorter by :data:`GAIT_STEP_PER_DOUBLE_SUPPORT` per
    unit (0.925 at 0.35, 0.85 at 0.45), as the corners of the envelope measured the swing knee."""
    return min(MAX_GAIT_STEP, MAX_GAIT_STEP + GAIT_STEP_PER_DOUBLE_SUPPORT * (0.25 - float(double_support)))


def min_swing_time(leg_length: float, gravity: float = _REF_GRAVITY) -> float:
    """The shortest swing a leg of ``leg_length`` m can make at ``gravity``: ``MIN_SWING · √(L / g)``."""
    return MIN_SWING * math.sqrt(_leg(leg_length) / gravity)


def validate(footprints: Sequence[Footprint], leg_length: float, params: GaitParams | None = None) -> None:
    """Raise :class:`FootprintError` if the footprints cannot be walked by legs of ``leg_length``.

    Checks, in this order, naming the first offending footprint and the limit (see the table
    in the module docstring): at least two footprints; alternating sides; landing times
    increasing (0 and 1 may be equal); each stance lasting past the other foot's next landing
    and ending before its own; the last two stances ending together; then per step the reach
    (:data:`MAX_STEP`, :data:`MAX_STRIDE`, :data:`MAX_LATERAL`), cross-over
    (:data:`CROSSOVER_TOLERANCE`), turn (:data:`MAX_TURN`) and height change
    (:data:`MAX_RISE`); then per swing its time (:data:`MIN_SWING`) and speed
    (:data:`MAX_SWING_SPEED`) and the double support before it (:data:`MIN_DOUBLE_SUPPORT`).
    Timing checks apply where times and durations are given. ``params`` supplies the
    gravity (9.81 m/s² if omitted).
    """
    fps = list(footprints)
    _check_types(fps)
    leg = _leg(leg_length)
    if params is not None and not isinstance(params, GaitParams):
        raise TypeError(f"params must be GaitParams or None, got {type(params).__name__}")
    gravity = params.gravity if params is not None else _REF_GRAVITY
    _check_sequence(fps)

    for k in _steps_near_limits(fps, leg):  # the exact checks, on the steps anywhere near a limit
        _check_step(fps, k, leg)

    shortest = min_swing_time(leg, gravity)
    fastest = MAX_SWING_SPEED * math.sqrt(gravity * leg)
    handover = MIN_DOUBLE_SUPPORT * math.sqrt(leg / gravity)
    at = f"for a leg of {leg:.3f} m at g = {gravity:g} m/s²"
    for k in range(2, len(fps)):
        off, land = fps[k - 2].toe_off, fps[k].time
        if off is None or land is None:
            continue
        if land - off < shortest:
            raise FootprintError(
                f"footprint {k}: the swing from footprint {k - 2} takes {_f3(land - off)} s "
                f"(toe off {_f3(off)} s, heel strike {_f3(land)} s), too fast for the limb: the minimum is "
                f"{shortest:.3f} s ({MIN_SWING:g} × √(L/g)) {at}"
            )
        reach = float(np.linalg.norm(fps[k].world_pos - fps[k - 2].world_pos))
        if reach > fastest * (land - off):
            raise FootprintError(
                f"footprint {k}: the swing from footprint {k - 2} covers {_f3(reach)} m in {_f3(land - off)} s "
                f"({reach / (land - off):.2f} m/s), faster than a walking foot: the limit is {fastest:.2f} m/s "
                f"({MAX_SWING_SPEED:g} × √(g L)) {at}"
            )
        lift = fps[k - 1].toe_off
        if lift is not None and lift - land < handover:
            raise FootprintError(
                f"footprint {k}: both feet are down for {_f3((lift - land) * 1e3, digits=1)} ms (it lands at {_f3(land)} s, "
                f"footprint {k - 1}'s foot lifts at {_f3(lift)} s): the weight's hand-over takes at least "
                f"{handover * 1e3:.1f} ms ({MIN_DOUBLE_SUPPORT:g} × √(L/g)) {at}"
            )



def _steps_near_limits(fps: list, leg: float) -> np.ndarray:
    """The steps ``k >= 1`` whose reach, stride, sideways step, cross-over, turn or rise comes
    within 0.1 % of its limit (all at once; :func:`_check_step` decides on them exactly)."""
    p = np.array([[f.position[0], f.height, f.position[1]] for f in fps])
    heading = np.array([f.heading for f in fps])
    step = np.linalg.norm(p[1:] - p[:-1], axis=-1)
    stride = np.concatenate(([0.0], np.linalg.norm(p[2:] - p[:-2], axis=-1)))
    across = np.sum((p[1:] - p[:-1])[:, [0, 2]] * _left(heading[:-1]), axis=-1)
    sign = np.array([1.0 if f.side == "left" else -1.0 for f in fps[1:]])
    turn = np.abs(wrap_angle(heading[1:] - heading[:-1]))
    rise = np.abs(p[1:, 1] - p[:-1, 1])
    near = 0.999
    flagged = (
        (step > near * MAX_STEP * leg)
        | (stride > near * MAX_STRIDE * leg)
        | (np.abs(across) > near * MAX_LATERAL * leg)
        | (sign * across < -CROSSOVER_TOLERANCE * leg * near + 1e-9)
        | (turn > near * MAX_TURN)
        | (rise > near * MAX_RISE * leg)
        | ~np.isfinite(step + stride + across + turn + rise)
    )
    return np.flatnonzero(flagged) + 1


def _check_step(fps: list, k: int, leg: float) -> None:
    """The reach, stride, sideways, cross-over, turn and height checks of step ``k`` (in that order)."""
    a, b = fps[k - 1], fps[k]
    leg_txt = f"for a leg of {leg:.3f} m"
    step = float(np.linalg.norm(b.world_pos - a.world_pos))
    if step > MAX_STEP * leg:
        raise FootprintError(
            f"footprint {k}: step of {_f3(step)} m from footprint {k - 1} exceeds the reach limit "
            f"{MAX_STEP * leg:.3f} m ({MAX_STEP:g} × leg length) {leg_txt}"
        )
    if k >= 2:
        stride = float(np.linalg.norm(b.world_pos - fps[k - 2].world_pos))
        if stride > MAX_STRIDE * leg:
            raise FootprintError(
                f"footprint {k}: stride of {_f3(stride)} m from footprint {k - 2} (the same foot) exceeds the "
                f"reach limit {MAX_STRIDE * leg:.3f} m ({MAX_STRIDE:g} × leg length) {leg_txt}"
            )
    across = float((b.position - a.position) @ _left(a.heading))  # + is a's left
    if abs(across) > MAX_LATERAL * leg:
        raise FootprintError(
            f"footprint {k}: sideways step of {_f3(abs(across))} m from footprint {k - 1} exceeds the limit "
            f"{MAX_LATERAL * leg:.3f} m ({MAX_LATERAL:g} × leg length) {leg_txt}"
        )
    outward = across if b.side == "left" else -across
    if outward < -CROSSOVER_TOLERANCE * leg:
        wrong = "right" if b.side == "left" else "left"
        raise FootprintError(
            f"footprint {k}: the {b.side} foot crosses over the {a.side} foot of footprint {k - 1}: it lands "
            f"{_f3(-outward)} m to that foot's {wrong} (across footprint {k - 1}'s heading), beyond the "
            f"tolerance {CROSSOVER_TOLERANCE * leg:.3f} m ({CROSSOVER_TOLERANCE:g} × leg length)"
        )
    turn = float(wrap_angle(b.heading - a.heading))
    if abs(turn) > MAX_TURN + 1e-12:
        raise FootprintError(
            f"footprint {k}: turn of {math.degrees(turn):+.1f}° from footprint {k - 1} exceeds the limit "
            f"{math.degrees(MAX_TURN):.0f}° per step"
        )
    rise = b.height - a.height
    if abs(rise) > MAX_RISE * leg:
        raise FootprintError(
            f"footprint {k}: height change of {_f3(rise, '+')} m from footprint {k - 1} exceeds the limit "
            f"{MAX_RISE * leg:.3f} m per step ({MAX_RISE:g} × leg length) {leg_txt}"
        )


# ====================================================================== timing
def plan_footprints(
    footprints: Sequence[Footprint],
    params: GaitParams,
    *,
    leg_length: float | None = None,
    start_time: float = 0.0,
) -> FootstepPlan:
    """Fill in missing landing times and durations from the gait parameters.

    Given times and durations are kept. The rules (slower first and last steps, swing and
    double support from the cadence and ``double_support``) are in the module docstring.
    With ``leg_length`` the result is also checked by :func:`validate` (reach, swing speed);
    without it only the sequence and timing order are.

    >>> fps = [Footprint("left", (0.1, 0.0)), Footprint("right", (-0.1, 0.0)),
    ...        Footprint("left", (0.04, 0.4)), Footprint("right", (-0.1, 0.4))]
    >>> plan = plan_footprints(fps, GaitParams.default_for(0.86))
    >>> [round(f.time, 3) for f in plan.footprints]
    [0.0, 0.0, 0.923, 1.564]
    """
    fps = list(footprints)
    _check_count(len(fps), "the walk")
    _check_types(fps)
    if not isinstance(params, GaitParams):
        raise TypeError(f"params must be GaitParams, got {type(params).__name__}")
    if leg_length is not None:  # (the steady step the gait is held to: the footprints' longest)
        params.check_cadence(leg_length)
        k, half = _longest_step(fps)
        try:
            replace(params, step_length=max(half, 1e-3)).check_steady_step(leg_length)
        except ValueError as exc:
            raise FootprintError(f"footprint {k}: its step (half the stride of {_f3(2 * half)} m from footprint "
                                 f"{k - 2}) at this gait: {exc}") from None
    start_time = _real(start_time, "start_time", ValueError)
    _check_sequence(fps)  # before filling, so that a given bad time is reported as given
    T, d, n = params.step_time, params.double_support, len(fps)

    times: list[float] = []
    for k, fp in enumerate(fps):
        if fp.time is not None:
            times.append(fp.time)
        elif k == 0:
            times.append(start_time)
        elif k == 1:
            times.append(times[0])
        elif k == 2:
            times.append(times[1] + START_SHIFT * T + (1.0 - d) * T)
        elif k == n - 1:
            times.append(times[-1] + CLOSING_STEP * T)
        else:
            times.append(times[-1] + T)

    for k in range(2, n):
        if times[k] <= times[k - 1]:
            given = "given" if fps[k].time is not None else "filled in from the cadence"
            raise FootprintError(
                f"footprint {k}: field 'time': {_f3(times[k])} s ({given}) is not later than footprint {k - 1}'s "
                f"{_f3(times[k - 1])} s; landing times must strictly increase"
            )
    given_ends = [times[k] + fps[k].duration for k in (n - 2, n - 1) if fps[k].duration is not None]
    end = max(given_ends) if given_ends else times[-1] + SETTLE * T
    out = []
    for k, fp in enumerate(fps):
        duration = fp.duration
        if duration is None:
            if k + 2 < n:
                swing = (1.0 - d) * min(times[k + 2] - times[k + 1], T)
                duration = times[k + 2] - swing - times[k]
            else:
                duration = end - times[k]
        try:
            out.append(Footprint(fp.side, fp.position, fp.heading, fp.height, times[k], duration))
        except FootprintError as exc:
            raise FootprintError(f"footprint {k}: {exc}") from None
    if leg_length is not None:
        validate(out, leg_length, params)
    return FootstepPlan(tuple(out), params)


# ====================================================================== paths
def _points(value, what: str, minimum: int) -> np.ndarray:
    pts = np.array(value, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"{what} must have shape (n, 2) of (x, z) points, got shape {pts.shape}")
    if len(pts) < minimum:
        raise ValueError(f"{what} needs at least {minimum} points, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{what} must be finite")
    pts.setflags(write=False)
    return pts


def _point(value, what: str) -> np.ndarray:
    return _points([value], what, 1)[0]


@dataclass(frozen=True, eq=False)
class Straight:
    """A straight walk from ``start`` along ``heading`` (radians): ``steps`` or ``distance``, not both.

    ``steps = N`` (≥ 2) counts the footfalls after the standing start; the first is half a
    step, the last closes the feet side by side, the one before it is half a step too:
    ``N = 2`` walks half a step, ``N >= 3`` walks ``N - 2`` steps of ``params.step_length``.
    ``distance`` (m, > 0) picks the number of steps that divides it nearest to the step length,
    never stretching a step beyond 1.15 times it.
    """

    steps: int | None = None
    distance: float | None = None
    heading: float = 0.0
    start: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self):
        if (self.steps is None) == (self.distance is None):
            raise ValueError("Straight needs exactly one of steps= or distance=")
        if self.steps is not None:
            if isinstance(self.steps, bool) or not isinstance(self.steps, numbers.Integral):
                raise TypeError(f"steps must be an integer, got {type(self.steps).__name__}")
            if self.steps < 2:
                raise ValueError(
                    f"steps must be at least 2 (the first step and the one that closes the feet), got {self.steps}"
                )
        else:
            distance = _real(self.distance, "distance", ValueError)
            if distance <= 0:
                raise ValueError(f"distance must be positive, got {distance}")
            object.__setattr__(self, "distance", distance)
        object.__setattr__(self, "heading", _real(self.heading, "heading", ValueError))
        object.__setattr__(self, "start", _point(self.start, "start"))

    def _length_bound(self, params) -> float:
        return self.distance if self.distance is not None else params.step_length * max(self.steps - 2, 0.5)

    def _samples(self, params, leg):
        length = self.distance if self.distance is not None else params.step_length * _step_profile(self.steps).sum()
        return _line(self.start, self.heading, length)


@dataclass(frozen=True, eq=False)
class Arc:
    """A circular walk from ``start`` facing ``heading``: turn ``angle`` radians (> 0 turns LEFT,
    counter-clockwise seen from above; from heading 0 a left turn bends toward +X) on a circle
    of ``radius`` m (at least :data:`MIN_TURN_RADIUS` leg lengths)."""

    angle: float
    radius: float
    heading: float = 0.0
    start: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self):
        angle = _real(self.angle, "angle", ValueError)
        radius = _real(self.radius, "radius", ValueError)
        if angle == 0 or radius <= 0:
            raise ValueError(f"Arc needs a non-zero angle and a positive radius, got angle={angle}, radius={radius}")
        object.__setattr__(self, "angle", angle)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "heading", _real(self.heading, "heading", ValueError))
        object.__setattr__(self, "start", _point(self.start, "start"))

    @property
    def center(self) -> np.ndarray:
        """Centre of the circle, ``(x, z)``: on the left of ``start`` for a left turn."""
        return self.start + math.copysign(self.radius, self.angle) * _left(self.heading)

    def _length_bound(self, params) -> float:
        return self.radius * abs(self.angle)

    def _samples(self, params, leg):
        return _arc(self.start, self.heading, self.radius, self.angle)


@dataclass(frozen=True, eq=False)
class Polyline:
    """A walk along the straight segments through ``points`` ``[(x, z), ...]`` (≥ 2, no repeats),
    starting at the first facing the second.

    Corners are rounded with circular arcs: the tightest radius on which the planner keeps full
    steps (≈ 1.9 m for the default gait of a 0.86 m leg) where the segments leave room, a
    tighter one (with shorter steps) where they do not; a corner may use up to half of each
    segment it joins, all of the first or last. A corner that would need a radius under
    :data:`MIN_TURN_RADIUS` raises ``ValueError``."""

    points: np.ndarray

    def __post_init__(self):
        pts = _points(self.points, "points", 2)
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(seg < 1e-6):
            i = int(np.argmin(seg))
            raise ValueError(f"points {i} and {i + 1} coincide")
        object.__setattr__(self, "points", pts)

    def _length_bound(self, params) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    def _samples(self, params, leg):
        pts = self.points
        delta = np.diff(pts, axis=0)
        seg = np.linalg.norm(delta, axis=1)
        heads = np.arctan2(delta[:, 0], delta[:, 1])
        n_seg = len(seg)
        turns = [float(wrap_angle(heads[i] - heads[i - 1])) for i in range(1, n_seg)]
        # the share of each segment a corner at either end may use
        share = [seg[i] / 2 if 0 < i < n_seg - 1 else seg[i] for i in range(n_seg)]
        if n_seg == 1:
            share = [seg[0]]
        tangent_len = []
        for i, turn in enumerate(turns, start=1):
            if abs(turn) < 1e-9:
                tangent_len.append(0.0)
                continue
            half = math.tan(abs(turn) / 2)
            room = min(share[i - 1], share[i])
            t_len = min(max(_free_radius(params, leg), MIN_TURN_RADIUS * leg) * half, room)
            if abs(turn) > math.radians(179.0) or t_len / half < MIN_TURN_RADIUS * leg - 1e-12:
                raise ValueError(
                    f"polyline corner at point {i} turns {math.degrees(turn):+.1f}°: its segments leave room for a "
                    f"radius of {t_len / half:.3f} m, under the planner's minimum {MIN_TURN_RADIUS * leg:.3f} m "
                    f"({MIN_TURN_RADIUS:g} × leg length)"
                )
            tangent_len.append(t_len)
        pieces = []
        for i in range(n_seg):
            cut_in = tangent_len[i - 1] if i > 0 else 0.0
            cut_out = tangent_len[i] if i < n_seg - 1 else 0.0
            a = pts[i] + _forward(heads[i]) * cut_in
            length = seg[i] - cut_in - cut_out
            if length > 1e-9:
                pieces.append(_line(a, heads[i], length))
            if i < n_seg - 1 and tangent_len[i] > 0:
                turn = turns[i]
                start = pts[i + 1] - _forward(heads[i]) * tangent_len[i]
                pieces.append(_arc(start, heads[i], tangent_len[i] / math.tan(abs(turn) / 2), turn))
        return _join(pieces)


@dataclass(frozen=True, eq=False)
class HermiteCurve:
    """A walk along the cubic Hermite curve through ``waypoints`` ``[(x, z), ...]`` (≥ 2).

    The curve (:class:`humanoid.interp.HermitePath`) is parameterised by cumulative chord
    length ``u``, so ``tangents`` (shape ``(n, 2)``) are in metres per metre of chord: unit
    vectors give the natural shape, longer ones a fuller bend. Without them the chord tangents
    ``(p[i+1] - p[i-1]) / (u[i+1] - u[i-1])`` are used, with natural (zero second derivative)
    ends. The curve must not stop or reverse (no cusps).
    """

    waypoints: np.ndarray
    tangents: np.ndarray | None = None

    def __post_init__(self):
        pts = _points(self.waypoints, "waypoints", 2)
        if np.any(np.linalg.norm(np.diff(pts, axis=0), axis=1) < 1e-6):
            raise ValueError("consecutive waypoints coincide")
        object.__setattr__(self, "waypoints", pts)
        if self.tangents is not None:
            tan = _points(self.tangents, "tangents", len(pts))
            if len(tan) != len(pts):
                raise ValueError(f"tangents must have shape ({len(pts)}, 2) like waypoints, got {tan.shape}")
            object.__setattr__(self, "tangents", tan)

    def hermite_path(self) -> HermitePath:
        """The curve as a :class:`humanoid.interp.HermitePath` over the chord-length parameter."""
        pts = self.waypoints
        u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        if self.tangents is not None:
            return HermitePath(u, pts, self.tangents, self.tangents)
        return HermitePath.from_keys(u, pts, method="chord")

    def _length_bound(self, params) -> float:
        """The curve's length from 16 chords per span (its tangents may make it much longer
        than the chords between the waypoints)."""
        path = self.hermite_path()
        u = path.times
        q = np.concatenate([np.linspace(u[i], u[i + 1], 16, endpoint=False) for i in range(len(u) - 1)] + [u[-1:]])
        return float(np.linalg.norm(np.diff(path(q), axis=0), axis=1).sum())

    def _samples(self, params, leg):
        path = self.hermite_path()
        u = path.times
        per = np.maximum(50, np.ceil(np.diff(u) / (_SAMPLE_SPACING / 4)).astype(int))
        q = np.concatenate([np.linspace(u[i], u[i + 1], per[i], endpoint=False) for i in range(len(u) - 1)] + [u[-1:]])
        xz, dxz = path(q), path(q, nu=1)
        speed = np.linalg.norm(dxz, axis=1)
        theta = np.unwrap(np.arctan2(dxz[:, 0], dxz[:, 1]))
        # a stop or a reversal: the direction jumps between neighbouring samples
        jump = (speed[:-1] < 1e-9) | (np.abs(np.diff(theta)) > math.radians(30.0))
        if np.any(jump):
            near = int(np.searchsorted(u, q[int(np.argmax(jump))], side="right")) - 1
            raise ValueError(f"the Hermite curve stops or reverses (a cusp) between waypoints {near} and {near + 1}")
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xz, axis=0), axis=1))])
        return s, xz, theta


def _path_name(path) -> str:
    return {Straight: "straight", Arc: "arc", Polyline: "polyline", HermiteCurve: "hermite"}[type(path)]


def _line(start, heading, length):
    n = max(2, int(math.ceil(length / _SAMPLE_SPACING)) + 1)
    s = np.linspace(0.0, length, n)
    return s, start + s[:, None] * _forward(heading), np.full(n, float(heading))


def _arc(start, heading, radius, angle):
    """Samples of a circular arc from ``start`` facing ``heading``, turning ``angle`` (> 0 left)."""
    length = radius * abs(angle)
    n = max(2, int(math.ceil(length / _SAMPLE_SPACING)) + 1)
    s = np.linspace(0.0, length, n)
    sign = math.copysign(1.0, angle)
    theta = heading + sign * s / radius
    center = start + sign * radius * _left(heading)
    return s, center - sign * radius * _left(theta), theta


def _join(pieces):
    s_all, xz_all, th_all = [], [], []
    offset = 0.0
    for j, (s, xz, th) in enumerate(pieces):
        if j:
            s, xz, th = s[1:], xz[1:], th[1:]
        s_all.append(s + offset)
        xz_all.append(xz)
        th_all.append(th)
        offset = s_all[-1][-1]
    return np.concatenate(s_all), np.concatenate(xz_all), np.unwrap(np.concatenate(th_all))


# ====================================================================== planner
def running_max(x: np.ndarray, size: int) -> np.ndarray:
    """The maximum of ``x`` over a centred window of ``size`` (odd) samples, the ends held
    (scipy's ``maximum_filter1d(x, size, mode="nearest")``), in O(n) by van Herk's blocks: the
    window starting at ``i`` is the suffix maximum of its first block and the prefix maximum
    of the next."""
    half = size // 2
    xp = np.pad(np.asarray(x, dtype=np.float64), (half, half + size), mode="edge")
    m = len(xp) // size * size
    blocks = xp[:m].reshape(-1, size)
    prefix = np.maximum.accumulate(blocks, axis=1).ravel()
    suffix = np.maximum.accumulate(blocks[:, ::-1], axis=1)[:, ::-1].ravel()
    i = np.arange(len(x))
    return np.maximum(suffix[i], prefix[i + size - 1])


def _step_profile(n_steps: int) -> np.ndarray:
    """Lengths along the path, in (local) step lengths, of the ``n_steps`` footfalls after the
    standing pair: 0.5 (the first), 1 ... 1, 0.5 (slowing down), 0 (the closing step beside
    the last); ``n_steps = 2`` is half a step and the closing one."""
    if n_steps == 2:
        return np.array([0.5, 0.0])
    return np.array([0.5] + [1.0] * (n_steps - 3) + [0.5, 0.0])


def _local_step(curvature: np.ndarray, params: GaitParams, leg: float) -> np.ndarray:
    """The step length the planner uses where the path's curvature (1/m, the largest within
    a step) is ``curvature``: ``params.step_length``, shortened so that, even stretched by
    ``_MAX_STRETCH``, a step keeps two margins:

    * the path turns at most ``_PLAN_TURN_FRACTION · (MAX_TURN - 2 |toe_out|)`` per step, so
      consecutive footprints, whose headings also differ by the two feet's toe-out, stay
      inside :data:`MAX_TURN`;
    * the outer foot does not cross the inner foot's line: on a circle the outer foot lands
      ``κ ℓ² cos τ / 2 - ℓ sin τ - w cos τ`` to the inner side of it (to second order in
      ``κ ℓ``; ``τ`` toe-out, ``w`` step width), kept under half of :data:`CROSSOVER_TOLERANCE`.
    """
    kappa = np.maximum(curvature, 1e-12)
    tau, w = params.toe_out, params.step_width
    turn = _PLAN_TURN_FRACTION * (MAX_TURN - 2 * abs(tau)) / kappa
    a = 0.5 * kappa * math.cos(tau)
    c = w * math.cos(tau) + 0.5 * CROSSOVER_TOLERANCE * leg
    cross = (math.sin(tau) + np.sqrt(math.sin(tau) ** 2 + 4 * a * c)) / (2 * a)
    return np.minimum(params.step_length, np.minimum(turn, cross) / _MAX_STRETCH)


def _free_radius(params: GaitParams, leg: float) -> float:
    """The tightest radius on which :func:`_local_step` keeps the full ``step_length``."""
    tau, stretched = params.toe_out, _MAX_STRETCH * params.step_length
    by_turn = stretched / (_PLAN_TURN_FRACTION * (MAX_TURN - 2 * abs(tau)))
    room = params.step_width * math.cos(tau) + 0.5 * CROSSOVER_TOLERANCE * leg + stretched * math.sin(tau)
    by_crossing = math.cos(tau) * stretched**2 / (2 * room) if room > 0 else math.inf
    return max(by_turn, by_crossing)


def plan_path(
    path,
    params: GaitParams | None = None,
    *,
    leg_length: float,
    start_side: str = "left",
    start_time: float = 0.0,
) -> FootstepPlan:
    """Footprints along a path, timed, validated.

    Parameters
    ----------
    path : Straight, Arc, Polyline or HermiteCurve
    params : GaitParams, optional
        ``GaitParams.default_for(leg_length)`` if omitted.
    leg_length : float
        Hip → knee → ankle, metres: sets the limits and, without ``params``, the gait.
    start_side : {"left", "right"}
        The side of footprint 0, which is also the foot that takes the first step.
    start_time : float
        When the walk starts, seconds.

    Returns
    -------
    FootstepPlan
        Footprint 0 and 1 stand side by side at the path's start (``stance_width`` apart,
        across the path), the last two at its end. Between them the feet land alternately
        ``step_width / 2`` left and right of the path, heading along its tangent turned
        outward by ``toe_out``. Steps divide the path evenly in units of a local step length:
        ``step_length``, shortened where the path bends so that the path turns at most
        ``0.8 (MAX_TURN - 2 |toe_out|)`` per step and the outer foot stays clear of the
        inner foot's line (on a curve the inner foot's steps are shorter still, being nearer
        the centre). The first step is half a step, the last two are half a step and the
        step that closes the feet. Timing as in :func:`plan_footprints`.

    Raises
    ------
    FootprintError
        If the plan breaks a limit of :func:`validate` (e.g. ``params`` with too long a step).
    ValueError
        A path tighter than :data:`MIN_TURN_RADIUS`, or a bad argument.
    """
    leg = _leg(leg_length)
    params = GaitParams.default_for(leg) if params is None else params
    if not isinstance(params, GaitParams):
        raise TypeError(f"params must be GaitParams, got {type(params).__name__}")
    if start_side not in SIDES:
        raise ValueError(f"start_side must be 'left' or 'right', got {shown(repr(start_side))}")
    if not isinstance(path, (Straight, Arc, Polyline, HermiteCurve)):
        raise TypeError(f"path must be Straight, Arc, Polyline or HermiteCurve, got {type(path).__name__}")
    params.check(leg)
    if isinstance(path, Straight) and path.steps is not None:
        _check_count(path.steps + 2, f"a walk of {shown(path.steps)} steps")
    else:
        length = path._length_bound(params)
        _check_count(int(min(length / params.step_length, 1e18)) + 3,
                     f"the {_path_name(path)} path of {shown(length)} m at {params.step_length:.3f} m steps")

    s_raw, xz_raw, th_raw = path._samples(params, leg)
    total = float(s_raw[-1])
    if isinstance(path, Straight):  # no bend to measure: its two ends are the line exactly
        n_grid = 2
        s, xz, theta = np.array([0.0, total]), xz_raw[[0, -1]], th_raw[[0, -1]]
    else:
        n_grid = max(2, int(math.ceil(total / _SAMPLE_SPACING)) + 1)
        s = np.linspace(0.0, total, n_grid)
        xz = np.stack([np.interp(s, s_raw, xz_raw[:, 0]), np.interp(s, s_raw, xz_raw[:, 1])], axis=1)
        theta = np.interp(s, s_raw, th_raw)

    ell = params.step_length
    if n_grid > 2:
        curvature = np.abs(np.gradient(theta, s))
        tightest = MIN_TURN_RADIUS * leg
        if np.max(curvature) * tightest > 1.01:  # 1 %: the samples' own error on a circle
            at = int(np.argmax(curvature))
            raise ValueError(
                f"the path bends with a radius of {1 / curvature[at]:.3f} m at {s[at]:.3f} m along it, tighter "
                f"than the planner's minimum {tightest:.3f} m ({MIN_TURN_RADIUS:g} × leg length)"
            )
        window = 2 * int(math.ceil(_MAX_STRETCH * ell / (s[1] - s[0]))) + 1
        local = _local_step(running_max(curvature, window), params, leg)
    else:
        local = np.full(n_grid, ell)

    if isinstance(path, Straight) and path.steps is not None:
        n_steps = path.steps
        u = s / ell
    else:
        u = np.concatenate([[0.0], np.cumsum(np.diff(s) * 0.5 * (1 / local[1:] + 1 / local[:-1]))])
        whole = max(1, int(round(u[-1])))
        if u[-1] / whole > _max_stretch(params, leg):
            whole += 1
        n_steps = whole + 2
    _check_count(n_steps + 2, f"the {_path_name(path)} path's plan")
    profile = _step_profile(n_steps)
    s_fall = np.interp(np.cumsum(profile) / profile.sum() * u[-1], u, s)
    s_all = np.concatenate([[0.0, 0.0], s_fall])

    other = "right" if start_side == "left" else "left"
    n = len(s_all)
    headings = np.interp(s_all, s, theta)
    points = np.column_stack((np.interp(s_all, s, xz[:, 0]), np.interp(s_all, s, xz[:, 1])))
    sign = np.where(np.arange(n) % 2 == 0, 1.0, -1.0) * (1.0 if start_side == "left" else -1.0)
    width = np.full(n, params.step_width)
    width[:2] = width[-2:] = params.stance_width
    yaw = headings + sign * params.toe_out
    for _ in range(8):  # soles that would overlap side by side: apart until they clear (short steps, tight turns)
        positions = points + (sign * 0.5 * width)[:, None] * _left(headings)
        overlap = _sole_overlaps(positions, yaw, leg)
        if not np.any(overlap > 0):
            break
        widen = np.zeros(n)
        walking = (np.arange(n) >= 2) & (np.arange(n) < n - 2)
        for k in np.flatnonzero(overlap > 0):  # the walking footprint of a pair moves (both, if both walk or stand)
            pair = [j for j in (k, k + 1) if walking[j]] or [k, k + 1]
            widen[pair] = np.maximum(widen[pair], 2.0 * overlap[k] / len(pair))
        width = width + 1.2 * widen + (widen > 0) * 0.002 * leg
    footprints = [Footprint(start_side if k % 2 == 0 else other, positions[k], float(yaw[k])) for k in range(n)]
    return plan_footprints(footprints, params, leg_length=leg, start_time=start_time)


# The sole the planner keeps consecutive footprints clear of: the default rig's sole sites about
# the ankle, in leg lengths (x to the foot's left, z forward; the left foot's, mirrored for the
# right), grown by 5 % for other rigs' feet. The walk checks the rig's own soles.
_SOLE = np.array([[0.0, -0.069], [0.034, -0.069], [0.056, 0.158], [0.0, 0.241], [-0.056, 0.158], [-0.034, -0.069]]) * 1.05


def _sole_overlaps(positions: np.ndarray, yaw: np.ndarray, leg: float) -> np.ndarray:
    """How far each consecutive pair of footprints' soles overlap (m), ``(N - 1,)``."""
    from humanoid.geometry import convex_overlap

    x, z = _SOLE[:, 0] * leg, _SOLE[:, 1] * leg
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]  # heading h turns +Z towards +X
    outline = np.stack([x * c + z * s, z * c - x * s], -1) + positions[:, None, :]
    return convex_overlap(outline[:-1], outline[1:])


def _max_stretch(params: GaitParams, leg: float) -> float:
    """How far the planner may stretch a step beyond ``step_length``: :data:`_MAX_STRETCH`, or
    less where the swing would then outrun :data:`MAX_SWING_SPEED` (with 5 % to spare for the
    outer foot on a bend); a fast gait gets one more, shorter step instead."""
    room = MAX_SWING_SPEED * math.sqrt(params.gravity * leg) * params.swing_time / (2.0 * params.step_length)
    return max(1.0, min(_MAX_STRETCH, room / 1.05))


# ====================================================================== files
FORMAT = "humanoid-footprints"
VERSION = 1
_TOP_FIELDS = ("format", "version", "description", "units", "gait", "footprints")
_FOOTPRINT_FIELDS = ("side", "position", "heading", "height", "time", "duration")
_FOOTPRINT_REQUIRED = ("side", "position")
#: the gait block's style knobs (generators/walk/style.py says what each does and its range): the
#: walk's, not the plan's, so :func:`load_gait` passes over them and :func:`load_style` reads them
STYLE_FIELDS = ("arm_swing", "trunk_lean", "bounce", "knee_bend", "hip_sway")
STYLE_ANGLES = ("trunk_lean", "knee_bend")  # (in the file's angle unit, degrees by default)
_GAIT_FIELDS = tuple(f.name for f in fields(GaitParams)) + ("speed",) + STYLE_FIELDS
_UNITS = {"length": ("m",), "angle": ("deg", "rad"), "time": ("s",)}


def _once(obj, at: str) -> None:
    """Refuse an object of the file with a key given twice: which of the two was meant is not known."""
    twice = getattr(obj, "duplicates", None)
    if twice:
        raise FootprintError(f"{at}field {shown(repr(twice[0]))} given twice")


@dataclass(frozen=True, eq=False)
class FootprintFile:
    """A footprint file read once: its document and its name (for messages). Both
    :func:`load_footprints` and :func:`load_gait` take one."""

    doc: dict
    name: str

    @classmethod
    def read(cls, path) -> "FootprintFile":
        """Read a footprint file: a regular file, its size and nesting capped (humanoid.limits)."""
        from humanoid.errors import FileFormatError
        from humanoid.files import read_json, remembering_duplicates

        try:
            doc = read_json(path, object_pairs_hook=remembering_duplicates)
        except FileFormatError as exc:
            raise FootprintError(str(exc)) from None
        if not isinstance(doc, dict):
            raise FootprintError(f"{path}: expected a JSON object with a 'footprints' list, got {type(doc).__name__}")
        return cls(doc, os.fspath(path))


def _read(source) -> tuple[dict, str]:
    """The document and a prefix for messages (the file name, or nothing for a dict)."""
    if isinstance(source, dict):
        return source, ""
    if isinstance(source, FootprintFile):
        return source.doc, f"{source.name}: "
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"expected a path, a FootprintFile or a dict, got {type(source).__name__}")
    f = FootprintFile.read(source)
    return f.doc, f"{f.name}: "


def _angle_scale(doc: dict, where: str) -> float:
    units = doc.get("units", {})
    if not isinstance(units, dict):
        raise FootprintError(f"{where}'units' must be an object like {{\"angle\": \"deg\"}}")
    _once(units, f"{where}units: ")
    for key, value in units.items():
        if key not in _UNITS:
            raise FootprintError(f"{where}units: unknown field {shown(repr(key))}; allowed: {', '.join(_UNITS)}")
        if value not in _UNITS[key]:
            raise FootprintError(f"{where}units: {key} must be one of {', '.join(_UNITS[key])}, got {shown(repr(value))}")
    return math.pi / 180.0 if units.get("angle", "deg") == "deg" else 1.0


def load_footprints(source) -> list[Footprint]:
    """Read footprints from a footprint file (path) or its parsed JSON (dict).

    The format, written by :func:`save_footprints`::

        {"format": "humanoid-footprints", "version": 1,         # optional
         "units": {"length": "m", "angle": "deg", "time": "s"}, # optional; angle may be "rad"
         "gait": {"step_length": 0.72, "cadence": 117, ...},    # optional, see load_gait
         "footprints": [
           {"side": "left", "position": [0.097, 0.0], "heading": 6.0, "height": 0.0,
            "time": 0.0, "duration": 0.65},
           ...]}

    ``side`` and ``position`` ([x, z], metres) are required; ``heading`` (degrees unless
    ``units.angle`` is ``"rad"``, 0 faces +Z, 90 faces +X) and ``height`` default to 0;
    ``time`` and ``duration`` (seconds) may be missing or null: :func:`plan_footprints`
    fills them. Besides each field's type the sequence is checked (alternating sides,
    increasing times, consistent durations); the reach limits need the leg length, see
    :func:`validate`.

    Raises
    ------
    FootprintError
        Naming the file, the footprint's index and the field: a wrong type, a non-finite
        number, an unknown field (listing the allowed ones), a missing field, a field given
        twice, ...
    """
    doc, where = _read(source)
    _once(doc, where)
    for key in doc:
        if key not in _TOP_FIELDS:
            raise FootprintError(f"{where}unknown top-level field {shown(repr(key))}; allowed: {', '.join(_TOP_FIELDS)}")
    if "format" in doc and doc["format"] != FORMAT:
        raise FootprintError(f"{where}'format' must be {FORMAT!r}, got {shown(repr(doc['format']))}")
    if "version" in doc and (doc["version"] != VERSION or isinstance(doc["version"], bool)):  # (true == 1)
        raise FootprintError(f"{where}unsupported version {shown(repr(doc['version']))}; this reader knows version {VERSION}")
    scale = _angle_scale(doc, where)
    rows = doc.get("footprints")
    if not isinstance(rows, list):
        raise FootprintError(f"{where}'footprints' must be a list of footprint objects")
    _check_count(len(rows), f"{where.rstrip(': ') or 'the footprint file'}")
    out = []
    for k, row in enumerate(rows):
        at = f"{where}footprint {k}: "
        if not isinstance(row, dict):
            raise FootprintError(f"{at}must be an object with fields {', '.join(_FOOTPRINT_FIELDS)}")
        _once(row, at)
        for key in row:
            if key not in _FOOTPRINT_FIELDS:
                raise FootprintError(f"{at}unknown field {shown(repr(key))}; allowed: {', '.join(_FOOTPRINT_FIELDS)}")
        for key in _FOOTPRINT_REQUIRED:
            if key not in row:
                raise FootprintError(f"{at}missing required field {key!r}")
        kwargs = {key: row[key] for key in ("side", "position", "height", "time", "duration") if key in row}
        if "heading" in row:
            kwargs["heading"] = _real(row["heading"], "field 'heading'", lambda msg: FootprintError(at + msg)) * scale
        try:
            out.append(Footprint(**kwargs))
        except FootprintError as exc:
            raise FootprintError(f"{at}{exc}") from None
    try:
        _check_sequence(out)
    except FootprintError as exc:
        raise FootprintError(f"{where}{exc}") from None
    return out


def load_gait(source, leg_length: float) -> GaitParams:
    """The gait of a footprint file: ``GaitParams.default_for(leg_length, gravity=...)`` with the
    file's ``"gait"`` fields in place of the defaults.

    The fields are those of :class:`GaitParams` (``toe_out`` in the file's angle unit,
    degrees by default), or ``speed`` (m/s) instead of ``cadence``.
    """
    doc, where = _read(source)
    gait = doc.get("gait", {})
    at = f"{where}gait: "
    if not isinstance(gait, dict):
        raise FootprintError(f"{at}must be an object with fields {', '.join(_GAIT_FIELDS)}")
    _once(gait, at)
    for key in gait:
        if key not in _GAIT_FIELDS:
            raise FootprintError(f"{at}unknown field {shown(repr(key))}; allowed: {', '.join(_GAIT_FIELDS)}")
    if "speed" in gait and "cadence" in gait:
        raise FootprintError(f"{at}give cadence or speed, not both")
    values = {key: _real(v, f"field {shown(repr(key))}", lambda msg: FootprintError(at + msg)) for key, v in gait.items()
              if key not in STYLE_FIELDS}
    if "toe_out" in values:
        values["toe_out"] *= _angle_scale(doc, where)
    speed = values.pop("speed", None)
    leg = _leg(leg_length)
    try:
        params = replace(GaitParams.default_for(leg, gravity=values.get("gravity", _REF_GRAVITY)), **values)
        return params.with_speed(speed) if speed is not None else params
    except ValueError as exc:
        raise FootprintError(f"{at}{exc}") from None


def load_style(source) -> dict:
    """The style knobs of a footprint file's ``"gait"`` block (:data:`STYLE_FIELDS`), as numbers, the
    angles in radians; their ranges are the walk's to check (:class:`generators.walk.style.GaitStyle`)."""
    doc, where = _read(source)
    gait = doc.get("gait", {})
    if not isinstance(gait, dict):  # (load_gait says how it should be)
        return {}
    at = f"{where}gait: "
    out = {key: _real(v, f"field {shown(repr(key))}", lambda msg: FootprintError(at + msg))
           for key, v in gait.items() if key in STYLE_FIELDS}
    scale = _angle_scale(doc, where)
    return {k: v * scale if k in STYLE_ANGLES else v for k, v in out.items()}


def _footprint_row(fp: Footprint) -> dict:
    row = {
        "side": fp.side,
        "position": [round(float(fp.position[0]), 6), round(float(fp.position[1]), 6)],
        "heading": round(math.degrees(fp.heading), 6),
        "height": round(fp.height, 6),
    }
    if fp.time is not None:
        row["time"] = round(fp.time, 6)
    if fp.duration is not None:
        row["duration"] = round(fp.duration, 6)
    return row


def save_footprints(path, plan_or_list, *, params: GaitParams | None = None) -> None:
    """Write a :class:`FootstepPlan` (with its gait) or a list of footprints (with ``params``
    if given) as a footprint file, one footprint per line, headings in degrees, lengths and
    times rounded to 1 µm / 1 µs."""
    if isinstance(plan_or_list, FootstepPlan):
        fps, params = plan_or_list.footprints, plan_or_list.params if params is None else params
    else:
        fps = list(plan_or_list)
        _check_types(fps)
    head = {"format": FORMAT, "version": VERSION, "units": {"length": "m", "angle": "deg", "time": "s"}}
    if params is not None:
        gait = {f.name: round(getattr(params, f.name), 9) for f in fields(params)}
        gait["toe_out"] = round(math.degrees(params.toe_out), 9)
        head["gait"] = gait
    lines = [f"  {json.dumps(k)}: {json.dumps(v)}," for k, v in head.items()]
    rows = ",\n".join(f"    {json.dumps(_footprint_row(fp))}" for fp in fps)
    text = "{\n" + "\n".join(lines) + '\n  "footprints": [\n' + rows + "\n  ]\n}\n"
    Path(path).write_text(text, encoding="utf-8")
