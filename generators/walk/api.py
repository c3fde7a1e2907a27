"""``humanoid.walk(...)`` and the ``humanoid walk`` command: footprints, a path or a number of steps in, a walk out.

>>> import humanoid
>>> result = humanoid.walk(steps=4)
>>> result.clip.num_frames, len(result.detail.plan.footprints)
(216, 6)
>>> result.report().passed
True
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from typing import TYPE_CHECKING
import numpy as np

from generators import footsteps as fs
from humanoid.generator import Generator
from humanoid.result import Result
from humanoid.skeleton import Skeleton

from .style import GaitStyle

if TYPE_CHECKING:
    from .generate import WalkOptions

__all__ = ["walk", "parse_path", "GENERATOR"]

_PATHS = (fs.Straight, fs.Arc, fs.Polyline, fs.HermiteCurve)


def parse_path(spec: str):
    """A path from its text form: ``straight:DIST``, ``arc:ANGLE_DEG,RADIUS``,
    ``polyline:x,z;x,z;...`` or ``hermite:x,z;x,z;...`` (metres, degrees).

    >>> parse_path("arc:90,2").radius
    2.0
    """
    kind, _, arg = str(spec).partition(":")
    kind = kind.strip().lower()
    if kind == "straight":
        return fs.Straight(distance=_number(arg, spec))
    if kind == "arc":
        parts = arg.split(",")
        if len(parts) != 2:
            raise ValueError(f"path {spec!r}: expected 'arc:ANGLE_DEG,RADIUS'")
        return fs.Arc(angle=np.radians(_number(parts[0], spec)), radius=_number(parts[1], spec))
    if kind in ("polyline", "hermite"):
        try:
            pts = np.array([[float(v) for v in pair.split(",")] for pair in arg.split(";") if pair.strip()])
        except ValueError:
            pts = None
        if pts is None or pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(f"path {kind}: points must be 'x,z;x,z;...' in metres, got {arg!r}")
        return fs.Polyline(points=pts) if kind == "polyline" else fs.HermiteCurve(waypoints=pts)
    raise ValueError(f"path: unknown kind {kind!r} in {spec!r}; use straight:DIST, arc:ANGLE_DEG,RADIUS, "
                     "polyline:x,z;x,z;... or hermite:x,z;x,z;...")


def _file_style(source) -> GaitStyle:
    """The style knobs of a footprint file's gait block; out of range, an error naming the file."""
    knobs = fs.load_style(source)  # (its own errors name the file and the field)
    try:
        return GaitStyle(**knobs)
    except ValueError as exc:
        where = f"{source.name}: " if isinstance(source, fs.FootprintFile) else ""
        raise fs.FootprintError(f"{where}gait: {exc}") from None


def _number(text: str, spec: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"path {spec!r}: {text.strip()!r} is not a number") from None


def _skeleton(rig, height, mass) -> Skeleton:
    if isinstance(rig, Skeleton):
        if height is not None or mass is not None:
            raise ValueError("height and mass scale a built-in rig or a rig file, not a given Skeleton")
        return rig
    import rigs

    return rigs.load(rig, height=height, mass=mass)


def _kind_of(source) -> str:
    if isinstance(source, bool):
        raise TypeError("walk(source): a number of steps, a path or footprints, got a bool")
    if isinstance(source, (int, np.integer)):
        return "steps"
    if isinstance(source, _PATHS) or (isinstance(source, str) and not source.lower().endswith(".json")):
        return "path"
    return "footprints"


def _sources(source, steps, path, footprints) -> tuple[str, object]:
    """Which of the three ways the walk was given (one only): ``(kind, value)``."""
    given = [(k, v) for k, v in (("steps", steps), ("path", path), ("footprints", footprints)) if v is not None]
    if source is not None:
        given.append((_kind_of(source), source))
    if len(given) > 1:
        raise ValueError(f"walk: give one of steps, path or footprints, got {' and '.join(k for k, _ in given)}")
    return given[0] if given else ("steps", 10)


def walk(
    source=None,
    rig="default",
    *,
    steps: int | None = None,
    path=None,
    footprints=None,
    height: float | None = None,
    mass: float | None = None,
    fps: float = 60.0,
    gravity: float | None = None,
    step_length: float | None = None,
    step_width: float | None = None,
    toe_out: float | None = None,
    cadence: float | None = None,
    speed: float | None = None,
    double_support: float | None = None,
    arm_swing: float | None = None,
    trunk_lean: float | None = None,
    bounce: float | None = None,
    knee_bend: float | None = None,
    hip_sway: float | None = None,
    style: GaitStyle | None = None,
    options: WalkOptions | None = None,
) -> Result:
    """Walk a rig over footprints, along a path, or straight ahead.

    Parameters
    ----------
    source : int, str, path-like, path object, sequence of Footprint or FootstepPlan, optional
        What to walk, by type: a number of steps; a path (``"arc:90,2"``, see
        :func:`parse_path`, or a :mod:`generators.footsteps` path object); a footprint file
        (``.json``, format in the README), footprints or a plan. Or give one of ``steps``,
        ``path``, ``footprints`` by name. Ten steps straight ahead by default.
    rig : str, path-like or Skeleton
        A built-in rig (``"default"``, ``"default_female"``), a rig file, or a skeleton.
    height, mass : float, optional
        Stature (m) and body mass (kg) the rig is scaled to.
    fps : float
        Frames per second of the clip.
    gravity : float, optional
        m/s² (9.81; 1.62 walks on the Moon: the gait is scaled by the Froude number).
    step_length, step_width, toe_out, cadence, speed, double_support : float, optional
        The gait, in metres, radians, steps per minute, m/s and a fraction of the gait cycle;
        the footprint file's or the rig's defaults otherwise (``speed`` sets the cadence, or with
        ``cadence`` the step length; all three over-determine the gait).
    arm_swing, trunk_lean, bounce, knee_bend, hip_sway : float, optional
        The style knobs (:mod:`generators.walk.style`: what each does, and the range inside which
        every check holds): the arms' swing and the pelvis's bounce and sway as scales of the
        normal (1), the trunk's lean and the stance knee's least bend in radians. They override
        ``style``'s, which override the footprint file's ``gait`` block.
    style : GaitStyle, optional
        The same knobs in one object.
    options : WalkOptions, optional
        Style and numerics of the motion in detail (``fps`` above and the style knobs take precedence).

    Returns
    -------
    Result
        ``result.clip``, ``result.keys``, ``result.contacts``, ``result.report()``,
        ``result.write(path)``; ``result.detail`` holds the plan and the foot tracks.
    """
    from .generate import WalkOptions, generate_walk

    t0 = time.perf_counter()
    knobs = GaitStyle(**{k: v for k, v in (("arm_swing", arm_swing), ("trunk_lean", trunk_lean), ("bounce", bounce),
                                          ("knee_bend", knee_bend), ("hip_sway", hip_sway)) if v is not None})
    kind, value = _sources(source, steps, path, footprints)
    looks = GaitStyle()
    skel = _skeleton(rig, height, mass)
    leg = skel.leg_length()
    plan = value if isinstance(value, fs.FootstepPlan) else None
    if kind == "footprints" and isinstance(value, (str, os.PathLike)):
        value = fs.FootprintFile.read(value)  # (once: its gait and its footprints)
    if plan is None:
        if kind == "footprints" and isinstance(value, (fs.FootprintFile, dict)):
            params = fs.load_gait(value, leg)
            looks = _file_style(value)
            if gravity is not None:
                params = replace(params, gravity=gravity)
        else:
            params = fs.GaitParams.default_for(leg, gravity=9.81 if gravity is None else gravity)
        changes = {k: v for k, v in (("step_length", step_length), ("step_width", step_width), ("toe_out", toe_out),
                                     ("cadence", cadence), ("double_support", double_support)) if v is not None}
        if changes:
            params = replace(params, **changes)
        if speed is not None:
            if cadence is not None and step_length is not None:
                raise ValueError(f"speed {speed:g} m/s, cadence {cadence:g} steps/min and step_length {step_length:g} m "
                                 "over-determine the gait (speed = step_length × cadence / 60): give two of them")
            if cadence is not None:  # the steps that walk at this speed at this cadence
                params.check_cadence(leg)  # (the cadence first: it names its own envelope)
                params.with_speed(speed)  # (validates the speed)
                params = replace(params, step_length=60.0 * speed / cadence)
            else:
                params = params.with_speed(speed)
            try:  # (a footprint walk is held to its own steps: plan_footprints)
                params.check_cadence(leg) if kind == "footprints" else params.check(leg)
            except ValueError as exc:
                raise ValueError(f"speed {speed:g} m/s at {params.step_length:.3f} m steps: {exc}") from None
        if kind == "footprints":
            prints = fs.load_footprints(value) if isinstance(value, (fs.FootprintFile, dict)) else list(value)
            plan = fs.plan_footprints(prints, params, leg_length=leg)
        elif kind == "path":
            plan = fs.plan_path(parse_path(value) if isinstance(value, str) else value, params, leg_length=leg)
        else:
            plan = fs.plan_path(fs.Straight(steps=int(value)), params, leg_length=leg)
    elif any(v is not None for v in (gravity, step_length, step_width, toe_out, cadence, speed, double_support)):
        raise ValueError("walk: a FootstepPlan is already timed; its gait cannot be changed here")
    t1 = time.perf_counter()
    looks = looks.merged(style or GaitStyle()).merged(knobs)
    opts = looks.options(replace(options or WalkOptions(), fps=float(fps)))
    result = generate_walk(plan, skel, opts)
    info = dict(result.info, style=looks.given, time_plan_s=t1 - t0, time_generate_s=time.perf_counter() - t1)
    return replace(result, info=info)


# ---------------------------------------------------------------------- the command
def _add_arguments(p: argparse.ArgumentParser):
    src = p.add_mutually_exclusive_group()
    src.add_argument("--footprints", metavar="FILE.json", help="a footprint file (see generators/examples/)")
    src.add_argument("--path", metavar="SPEC", help="straight:DIST | arc:ANGLE_DEG,RADIUS | polyline:x,z;x,z;... | hermite:x,z;x,z;...")
    src.add_argument("--steps", type=int, help="walk straight ahead for N footfalls (default 10)")
    p.add_argument("--rig", default="default", help="a built-in rig or a rig file")
    p.add_argument("--height", type=float, help="stature in metres")
    p.add_argument("--mass", type=float, help="body mass in kg")
    p.add_argument("--fps", type=float, default=60.0, help="frame rate (default 60)")
    p.add_argument("--gravity", type=float, help="m/s² (9.81; 1.62 walks on the Moon)")
    p.add_argument("--step-length", type=float, help="metres")
    p.add_argument("--step-width", type=float, help="metres between the ankle centres")
    p.add_argument("--toe-out", type=float, help="degrees")
    p.add_argument("--cadence", type=float, help="steps per minute")
    p.add_argument("--speed", type=float, help="m/s (sets the cadence)")
    p.add_argument("--double-support", type=float, help="fraction of the gait cycle (0.2)")
    st = p.add_argument_group("style (generators/walk/style.py; inside these ranges every check holds)")
    st.add_argument("--arm-swing", type=float, help="× the normal arm swing, 0–1.6 (1)")
    st.add_argument("--trunk-lean", type=float, help="degrees of forward lean at speed, 0–10 (3)")
    st.add_argument("--bounce", type=float, help="× the pelvis's rise and fall, 0.5–1.5 (1)")
    st.add_argument("--knee-bend", type=float, help="degrees: the stance knee's least bend, 2 straight-legged – 20 relaxed (5)")
    st.add_argument("--hip-sway", type=float, help="× the pelvis's list and rotation, 0–2 (1)")

    def kwargs(args) -> dict:
        return dict(steps=args.steps, path=args.path, footprints=args.footprints, rig=args.rig, height=args.height,
                    mass=args.mass, fps=args.fps, gravity=args.gravity, step_length=args.step_length,
                    step_width=args.step_width, toe_out=None if args.toe_out is None else np.radians(args.toe_out),
                    cadence=args.cadence, speed=args.speed, double_support=args.double_support,
                    arm_swing=args.arm_swing, trunk_lean=_radians(args.trunk_lean), bounce=args.bounce,
                    knee_bend=_radians(args.knee_bend), hip_sway=args.hip_sway)

    return kwargs


def _radians(deg):
    return None if deg is None else float(np.radians(deg))


def _summary(result: Result) -> str:
    clip, info = result.clip, result.info
    return (f"{len(result.detail.plan.footprints)} footprints, {clip.num_frames} frames at {clip.fps:g} fps "
            f"({clip.duration:.2f} s), {info['keys']} keys; plan {info['time_plan_s']:.2f} s, "
            f"generate {info['time_generate_s']:.2f} s")


GENERATOR = Generator(
    name="walk",
    summary="generate a walk from footprints or a path (default: 10 steps forward)",
    run=walk,
    add_arguments=_add_arguments,
    default_output="walk.usda",
    describe=_summary,
    input_options=("footprints", "rig"),
)
