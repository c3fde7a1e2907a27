"""Every size limit of the toolkit, with its reason: checked before anything is allocated, so that a
small hostile file or argument cannot take the machine.

Each limit is generous for real work and says so: the input files, the motion a generator
may be asked for, the hierarchies read, the pictures rendered. :func:`at_most` raises
:class:`LimitError` naming the culprit, its value, the limit and the reason, in one line.

Examples
--------
>>> at_most("footprints", 12, MAX_FOOTPRINTS)
>>> at_most("--steps", 10**9, MAX_FOOTPRINTS)
Traceback (most recent call last):
...
humanoid.limits.LimitError: --steps is 1e+09; the limit is 10000 (85 minutes of walking at 117 steps per minute)
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from .errors import HumanoidError

__all__ = [
    "Limit",
    "LimitError",
    "at_most",
    "shown",
    "check_clip",
    "checked_gravity",
    "GRAVITY_RANGE",
    "MAX_JSON_BYTES",
    "MAX_BVH_BYTES",
    "MAX_USD_BYTES",
    "MAX_JSON_DEPTH",
    "MAX_FOOTPRINTS",
    "MAX_DURATION",
    "MAX_CLIP_SAMPLES",
    "MAX_JOINTS",
    "MAX_DEPTH",
    "MAX_PREVIEW_FRAMES",
    "MAX_REACH_TIME",
    "MAX_HOLD_TIME",
    "MAX_WALK_TO",
    "MAX_MESH_BYTES",
    "MAX_MESH_FACES",
    "MAX_ECHO",
    "MAX_FPS",
    "MAX_FRAME_TIME",
    "MAX_COORDINATE",
    "MAX_ANGLE",
    "MAX_IMAGE_SIDE",
    "MAX_LAYERS",
    "MAX_METRES_PER_UNIT",
    "MAX_UNITS_PER_METRE",
]


class LimitError(HumanoidError):
    """A size beyond a limit of the toolkit; the message names it, the limit and why."""


@dataclass(frozen=True)
class Limit:
    """A bound and the reason for it (read in the error message)."""

    value: float
    reason: str

    def __int__(self) -> int:
        return int(self.value)

    def __float__(self) -> float:
        return float(self.value)


#: Footprint files, rigs and name maps (JSON): a 10,000-footprint file is about 1.5 MB.
MAX_JSON_BYTES = Limit(16 * 2**20, "16 MiB: a file of the most footprints allowed is about 1.5 MB")
#: BVH files: CMU 07_01 (2.6 s of 31 joints at 120 fps) is 0.24 MB; an hour of it is 330 MB.
MAX_BVH_BYTES = Limit(512 * 2**20, "512 MiB: about an hour and a half of a 31-joint capture at 120 fps")
#: USD files (usd-core reads them itself; the file is checked first).
MAX_USD_BYTES = Limit(2 * 2**30, "2 GiB")
#: JSON nesting: a footprint file nests 3 deep.
MAX_JSON_DEPTH = Limit(32, "a footprint file nests 3 deep")
#: Footprints of one walk.
MAX_FOOTPRINTS = Limit(10_000, "85 minutes of walking at 117 steps per minute")
#: Seconds of motion one generator call makes.
MAX_DURATION = Limit(3 * 3600.0, "three hours of motion")
#: Frames × joints of one clip: each costs about 0.3 kB of working memory in a walk.
MAX_CLIP_SAMPLES = Limit(24_000_000, "frames × joints: the longest walk of the most footprints at 60 fps, "
                                     "about 3 GB of working memory (bench/bench_memory.py)")
#: Joints of a skeleton read from a file (the default rig has 71; CMU's 31).
MAX_JOINTS = Limit(1024, "the default rig has 71 joints, a CMU capture 31")
#: Depth of a joint hierarchy read from a file (the default rig is 13 deep).
MAX_DEPTH = Limit(128, "the default rig is 13 joints deep")
#: Frames of one animated preview (GIF, MP4).
MAX_PREVIEW_FRAMES = Limit(20_000, "13 minutes at 25 fps")
#: Seconds one reach (or its return) of a grasp takes: natural reaches take about 0.5-1.5 s (Jeannerod 1984,
#: J Mot Behav 16:235); a hand that takes longer than ten seconds to get there is not reaching.
MAX_REACH_TIME = Limit(10.0, "a natural reach takes about a second; ten seconds is no longer a reach")
#: Seconds a grasp holds still: the held pose is repeated frame by frame.
MAX_HOLD_TIME = Limit(600.0, "ten minutes of holding still; a longer still pose is a pose, not a motion")
#: Metres a grasp walks to its target first (walk_to): one path to something in sight.
MAX_WALK_TO = Limit(100.0, "about 140 steps to something in sight; plan longer routes as a walk")
#: Object mesh files of a grasp: a 1-mm scan of a mug is a few MB.
MAX_MESH_BYTES = Limit(256 * 2**20, "256 MiB; a detailed scan of a hand-held object is a few MB")
#: Triangles of one object to grasp: every frame of the hand near it queries its surface.
MAX_MESH_FACES = Limit(1_000_000, "a detailed scan of a hand-held object has about 100,000")
#: Characters of a value echoed in an error message.
MAX_ECHO = 80
#: Frame rate of a clip read from a file (BVH 1 / Frame Time, USD timeCodesPerSecond).
MAX_FPS = Limit(10_000, "frames per second; captures run at 30 to 480 fps, high-speed cameras at a few thousand")
#: Seconds between frames of a clip read from a file: the slowest frame rate is one a second.
MAX_FRAME_TIME = Limit(1.0, "seconds, one frame a second; captures run at 30 to 480 fps")
#: Metres from the origin of any position read from a file (a root, a joint offset).
MAX_COORDINATE = Limit(1e6, "metres; a walk of the most footprints allowed covers about 10 km, and a float32 USD "
                            "coordinate resolves only 6 cm at 1e6 m")
#: Degrees of a BVH rotation channel (unwrapped angles may grow over a long capture).
MAX_ANGLE = Limit(1e9, "degrees; a joint turning once a second for three hours reaches 3.9e6, and a double "
                       "resolves 1e-7 degrees at 1e9")
#: Pixels of a side of a rendered picture.
MAX_IMAGE_SIDE = Limit(8192, "pixels; an 8192 x 8192 frame is 256 MiB in memory, and 8K video is 7680 x 4320")
#: Layers one USD stage may compose (its file, the sublayers, references and payloads it names).
MAX_LAYERS = Limit(1000, "a character and its props come in tens of layers")
#: Metres per file unit (BVH --units, USD metersPerUnit), and file units per metre: a file's
#: unit is between a micrometre and a kilometre.
MAX_METRES_PER_UNIT = Limit(1000.0, "a kilometre; files come in millimetres, centimetres, inches, metres or CMU's 0.056 m")
MAX_UNITS_PER_METRE = Limit(1e6, "a unit of a micrometre; files come in millimetres, centimetres, inches, metres or "
                                 "CMU's 0.056 m")


#: m/s²: the gravity a file may say its motion was made under, or a check be asked to measure
#: under (the walk's own envelope is narrower: 1–12, generators.footsteps.GRAVITY_RANGE)
GRAVITY_RANGE = (0.01, 1000.0)


def checked_gravity(g, where: str = "gravity") -> float:
    """``g`` as a float within :data:`GRAVITY_RANGE`; ValueError naming ``where`` otherwise.

    >>> checked_gravity(-1.0, "--gravity")
    Traceback (most recent call last):
    ...
    ValueError: --gravity is -1 m/s²; it must be within 0.01–1000
    """
    if isinstance(g, bool) or not isinstance(g, numbers.Real) or not math.isfinite(g):
        raise ValueError(f"{where} must be a finite number of m/s², got {shown(repr(g))}")
    v = float(g)
    lo, hi = GRAVITY_RANGE
    if not lo <= v <= hi:
        raise ValueError(f"{where} is {v:g} m/s²; it must be within {lo:g}–{hi:g}")
    return v


def shown(value) -> str:
    """A value as an error message echoes it: numbers compactly, anything long cut short."""
    if isinstance(value, float):
        text = f"{value:.6g}"
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**7:
        text = f"{value:.6g}"
    else:
        text = str(value)
    return text if len(text) <= MAX_ECHO else text[: MAX_ECHO - 20] + f"… ({len(text)} characters)"


def at_most(name: str, value, limit: Limit | float, reason: str | None = None) -> None:
    """Raise :class:`LimitError` unless ``value <= limit`` (``value`` finite)."""
    bound = float(limit)
    why = reason if reason is not None else getattr(limit, "reason", None)
    v = float(value)
    if not math.isfinite(v) or v > bound:
        lim = f"{bound:.6g}" if bound != int(bound) or bound >= 1e15 else str(int(bound))
        raise LimitError(f"{name} is {shown(value)}; the limit is {lim}" + (f" ({why})" if why else ""))


def check_clip(what: str, duration: float, fps: float, joints: int) -> None:
    """Raise :class:`LimitError` unless a clip of ``duration`` seconds at ``fps`` of ``joints``
    joints is within :data:`MAX_DURATION` and :data:`MAX_CLIP_SAMPLES`, before it is allocated.

    >>> check_clip("the walk", 3e6, 60.0, 71)
    Traceback (most recent call last):
    ...
    humanoid.limits.LimitError: the walk lasts 3e+06 s; the limit is 10800 s (three hours of motion)
    """
    d = float(duration)
    if not math.isfinite(d) or d > float(MAX_DURATION):
        raise LimitError(f"{what} lasts {shown(d)} s; the limit is {float(MAX_DURATION):g} s ({MAX_DURATION.reason})")
    frames = math.floor(d * float(fps)) + 1
    if frames * joints > float(MAX_CLIP_SAMPLES):
        raise LimitError(
            f"{what} is {shown(frames)} frames at {float(fps):g} fps × {joints} joints = {shown(frames * joints)}; "
            f"the limit is {int(MAX_CLIP_SAMPLES)} ({MAX_CLIP_SAMPLES.reason})"
        )
