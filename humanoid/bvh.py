"""Biovision Hierarchy (BVH) motion files: write a :class:`~humanoid.motion.Clip`, read any BVH.

BVH conventions, as read and written here
-----------------------------------------
* A joint's transform relative to its parent is ``T(OFFSET + position channels) · R(rotation
  channels)``, column vectors; the rotation channels are intrinsic rotations composed in the
  order they are listed, so ``Zrotation Xrotation Yrotation`` is ``R = Rz(a) Rx(b) Ry(c)``
  (:func:`humanoid.quat.from_euler_intrinsic` with ``order="ZXY"``). Angles are in degrees.
* The root's position channels are its absolute position (Blender's and MotionBuilder's
  reading); its OFFSET is only its rest position. :func:`write_bvh` writes a zero root OFFSET,
  so readers that add OFFSET and channels agree with those that do not.
* Non-root position channels replace that joint's OFFSET (Blender's reading). A
  :class:`~humanoid.motion.Clip` keeps non-root joints at fixed translations, so
  :func:`read_bvh` accepts them when they are constant over the clip (then they are the
  joint's rest translation) and raises :class:`~humanoid.errors.FileFormatError` when they
  move.
* BVH joints have no rest rotation: with all channels zero every joint frame is parallel to
  its parent's. Our joint transform ``T(rest_translation) · R(local_rot)`` is already of the
  BVH form, so the channels are simply ``local_rot`` as Euler angles, which bakes any
  non-identity ``rest_rotation`` into the motion: the posed joints are exact, only the rest
  pose is not stored (a skeleton read back has identity rest rotations).
* Frames are uniformly spaced at ``Frame Time = 1 / fps``; a clip read starts at time 0.
* BVH stores the hierarchy, one End Site per leaf joint and the motion. Segment masses,
  joint limits and the other sites are not stored.

Examples
--------
>>> import os, tempfile
>>> import numpy as np
>>> from humanoid import quat
>>> from humanoid.motion import Clip
>>> from humanoid.skeleton import Skeleton
>>> skel = Skeleton(["hips", "knee"], [-1, 0], [[0.0, 0.9, 0.0], [0.0, -0.45, 0.0]])
>>> rot = np.broadcast_to(quat.from_axis_angle([1.0, 0.0, 0.0], 0.3), (3, 2, 4))
>>> clip = Clip(skel, np.arange(3) / 30.0, [[0.0, 0.9, 0.1 * k] for k in range(3)], rot, 30.0)
>>> path = os.path.join(tempfile.mkdtemp(), "walk.bvh")
>>> write_bvh(path, clip, order="ZXY", units="cm")
>>> back = read_bvh(path)
>>> back.skeleton.names, back.num_frames, back.fps
(('hips', 'knee'), 3, 30.0)
>>> float(np.max(quat.angle_between(back.local_rot, clip.local_rot))) < 1e-6
True
>>> np.allclose(back.world()[1], clip.world()[1], atol=1e-6)
True
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import quat
from .atomic import replacing
from .files import read_text
from .limits import (MAX_ANGLE, MAX_BVH_BYTES, MAX_CLIP_SAMPLES, MAX_COORDINATE, MAX_DEPTH, MAX_FPS, MAX_FRAME_TIME,
                     MAX_JOINTS, MAX_METRES_PER_UNIT, MAX_UNITS_PER_METRE, at_most, shown)
from .errors import FileFormatError
from .motion import Clip
from .skeleton import Site, Skeleton

__all__ = ["write_bvh", "read_bvh"]

_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}  # metres per file unit
_END_KINDS = ("end", "fingertip", "sole")  # End Site sources, in order of preference
_IDENT_BAD = re.compile(r"[^A-Za-z0-9_]")
_CHANNEL = re.compile(r"^([XYZ])(position|rotation)$", re.IGNORECASE)
_AXIS = {"X": 0, "Y": 1, "Z": 2}
_BREAK = re.compile("\r\n|[\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029]")  # what str.splitlines splits at


def _metres_per_unit(units, *, allow_auto: bool) -> float | None:
    if isinstance(units, str):
        if allow_auto and units == "auto":
            return None
        if units in _UNITS:
            return _UNITS[units]
        choices = ("'auto', " if allow_auto else "") + ", ".join(repr(u) for u in _UNITS)
        raise ValueError(f"units must be {choices} or metres per file unit (a positive number), got {units!r}")
    if isinstance(units, bool) or not isinstance(units, (int, float, np.floating, np.integer)):
        raise TypeError(f"units must be a string or a number (metres per file unit), got {type(units).__name__}")
    s = float(units)
    if not (math.isfinite(s) and s > 0):
        raise ValueError(f"units (metres per file unit) must be a positive finite number, got {units!r}")
    at_most("units (metres per file unit)", s, MAX_METRES_PER_UNIT)
    at_most(f"1 / units {shown(s)} (file units per metre)", 1.0 / s, MAX_UNITS_PER_METRE)
    return s


# ====================================================================== writing
def write_bvh(
    path,
    clip: Clip,
    *,
    order: str = "ZXY",
    units="cm",
    precision: int = 6,
) -> None:
    """Write a clip as a BVH file.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write. It is written atomically: a temporary file beside it is
        renamed over it once complete, so a failure leaves no partial file.
    clip : Clip
        Uniformly sampled at ``clip.fps``; its start time is not stored (BVH has none).
    order : str
        Rotation channel order of every joint, a permutation of ``"XYZ"``; ``"ZXY"`` writes
        ``Zrotation Xrotation Yrotation``, i.e. ``R = Rz Rx Ry`` (intrinsic).
    units : {"cm", "m", "mm"} or float
        Length unit of the file, or metres per file unit.
    precision : int
        Decimals printed for angles (degrees) and lengths (file units). The default 6 keeps
        rotations to ~1e-8 rad and positions to 5e-7 file units.

    Notes
    -----
    The hierarchy is written depth first, children in skeleton order; each joint's OFFSET is
    its rest translation (the root's is zero, see the module notes). The root has the channels
    ``Xposition Yposition Zposition`` and three rotations in ``order``, the other joints the
    three rotations. A leaf joint's End Site is its site of kind "end", else "fingertip", else
    "sole" (the farthest from the joint if several), else half the incoming bone continued. The angles come from
    :func:`humanoid.quat.to_euler_intrinsic` and are unwrapped along the frames, so a curve
    never jumps by 360°; near gimbal lock (middle angle ±90°) a triple may still switch to
    its equivalent, which encodes the same rotation.
    """
    if not isinstance(clip, Clip):
        raise TypeError(f"clip must be a humanoid.motion.Clip, got {type(clip).__name__}")
    if not isinstance(order, str) or sorted(order) != ["X", "Y", "Z"]:
        raise ValueError(f"order must be a permutation of 'XYZ' (e.g. 'ZXY'), got {order!r}")
    scale = _metres_per_unit(units, allow_auto=False)
    if isinstance(precision, bool) or not isinstance(precision, (int, np.integer)) or not 0 <= precision <= 12:
        raise ValueError(f"precision must be an integer number of decimals in 0..12, got {precision!r}")
    precision = int(precision)
    T = clip.num_frames
    if T > 1:
        step = np.diff(clip.times)
        bad = np.abs(step * clip.fps - 1.0) > 1e-6
        if np.any(bad):
            f = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"BVH frames are uniformly spaced at 1/fps = {1.0 / clip.fps:.6g} s; the clip's frames {f} and "
                f"{f + 1} are {step[f]:.6g} s apart (resample the clip at its fps first)"
            )
    skel = clip.skeleton
    dfs = _depth_first(skel)

    euler = np.degrees(np.unwrap(quat.to_euler_intrinsic(clip.local_rot[:, dfs], order), axis=0))  # (T, J, 3)
    pos = clip.root_translation / scale
    motion = np.concatenate((pos, euler.reshape(euler.shape[0], -1)), axis=1)
    # Rounding first turns the -0.0 of tiny negatives into a clean 0.0 on print.
    motion = np.round(motion, precision) + 0.0
    if not np.all(np.isfinite(motion)):
        f = int(np.argwhere(~np.isfinite(motion))[0, 0])
        raise ValueError(f"the clip gives non-finite BVH channel values at frame {f}")

    lines = ["HIERARCHY"]
    _write_hierarchy(lines, skel, scale, order, precision)
    n_frames = motion.shape[0]
    lines += ["MOTION", f"Frames: {n_frames}", f"Frame Time: {1.0 / clip.fps:.10g}", ""]
    head = "\n".join(lines)
    C = motion.shape[1]
    row = " ".join([f"%.{precision}f"] * C) + "\n"
    body = (row * n_frames) % tuple(motion.ravel())
    _atomic_write(path, head + body)


def _depth_first(skel: Skeleton) -> list[int]:
    children: list[list[int]] = [[] for _ in range(skel.num_joints)]
    for j in range(1, skel.num_joints):
        children[int(skel.parents[j])].append(j)
    out, stack = [], [0]
    while stack:
        j = stack.pop()
        out.append(j)
        stack.extend(reversed(children[j]))
    return out


def _end_offset(skel: Skeleton, j: int) -> np.ndarray:
    sites = [s for s in skel.sites if s.joint == j]
    for kind in _END_KINDS:
        offsets = [s.offset for s in sites if s.kind == kind]
        if offsets:  # the farthest of them: the tip of a toe rather than the ball under it
            return max(offsets, key=lambda o: float(np.linalg.norm(o)))
    bone = skel.rest_translation[j]
    if j > 0 and np.linalg.norm(bone) > 1e-9:
        # The incoming bone lies along rest_translation in the parent's frame; the End Site is
        # given in the joint's own frame, rotated from the parent's by the rest rotation.
        return 0.5 * quat.rotate(quat.conj(skel.rest_rotation[j]), bone)
    return np.array([0.0, 0.05, 0.0])


def _write_hierarchy(lines: list[str], skel: Skeleton, scale: float, order: str, precision: int) -> None:
    fmt = f"%.{precision}f"
    rot_channels = " ".join(f"{a}rotation" for a in order)
    children: list[list[int]] = [[] for _ in range(skel.num_joints)]
    for j in range(1, skel.num_joints):
        children[int(skel.parents[j])].append(j)

    def vec(v) -> str:
        return " ".join(fmt % x for x in np.round(np.asarray(v) / scale, precision) + 0.0)

    def emit(j: int, depth: int) -> None:
        ind = "\t" * depth
        if j == 0:
            lines.append(f"ROOT {skel.names[0]}")
            lines.append("{")
            lines.append(f"\tOFFSET {vec([0.0, 0.0, 0.0])}")
            lines.append(f"\tCHANNELS 6 Xposition Yposition Zposition {rot_channels}")
        else:
            lines.append(f"{ind}JOINT {skel.names[j]}")
            lines.append(f"{ind}{{")
            lines.append(f"{ind}\tOFFSET {vec(skel.rest_translation[j])}")
            lines.append(f"{ind}\tCHANNELS 3 {rot_channels}")
        if children[j]:
            for c in children[j]:
                emit(c, depth + 1)
        else:
            lines.append(f"{ind}\tEnd Site")
            lines.append(f"{ind}\t{{")
            lines.append(f"{ind}\t\tOFFSET {vec(_end_offset(skel, j))}")
            lines.append(f"{ind}\t}}")
        lines.append(f"{ind}}}")

    # Depth is bounded by the skeleton (tens of joints), so recursion is safe here.
    emit(0, 0)


def _atomic_write(path, text: str) -> None:
    with replacing(path) as tmp:
        with open(tmp, "w", encoding="ascii", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


# ====================================================================== reading
@dataclass
class _Joint:
    name: str
    parent: int
    offset: np.ndarray
    line: int
    channels: list[tuple[str, int]] = field(default_factory=list)  # ("position"|"rotation", axis)
    first_column: int = 0
    end: np.ndarray | None = None


class _Lines:
    """The file's lines, read one at a time as token lists with 1-based line numbers (for
    messages): the hierarchy line by line, the motion in blocks of lines, so that no list of
    every line's tokens is ever built (a file within MAX_BVH_BYTES may hold 10^8 tokens)."""

    #: Characters of motion data parsed at a time.
    BLOCK = 1 << 22

    def __init__(self, path: str, text: str):
        self.path = path
        self.text = text
        self.pos = 0  # offset of the next line
        self.line = 0  # number of the last line read
        self._last = (0, 0)
        self.frames_at: tuple[int | None, int | None] = (None, None)  # where the frame lines begin

    def error(self, line: int | None, msg: str) -> FileFormatError:
        where = f"{self.path}, line {line}" if line is not None else self.path
        return FileFormatError(f"{where}: {msg}")

    def next(self, what: str) -> tuple[int, list[str]]:
        """The next non-empty line's number and tokens."""
        text = self.text
        while self.pos < len(text):
            self._last = (self.pos, self.line)
            m = _BREAK.search(text, self.pos)
            end, after = (m.start(), m.end()) if m else (len(text), len(text))
            toks = text[self.pos:end].split()
            self.pos = after
            self.line += 1
            if toks:
                return self.line, toks
        raise self.error(None, f"unexpected end of file, expected {what}")

    def back(self) -> None:
        """Un-read the line :meth:`next` returned last."""
        self.pos, self.line = self._last

    def blocks(self, start: int | None = None, line: int | None = None):
        """The rest of the file (or from offset ``start``, after line ``line``) in blocks of whole
        lines: ``(number of the block's first line, its lines, the offset after them)``."""
        text = self.text
        pos = self.pos if start is None else start
        n = self.line if line is None else line
        while pos < len(text):
            m = _BREAK.search(text, min(pos + self.BLOCK, len(text)))
            end = m.end() if m else len(text)
            lines = text[pos:end].splitlines()
            yield n + 1, lines, end
            n += len(lines)
            pos = end


def read_bvh(path, *, units="auto", name: str | None = None) -> Clip:
    """Read a BVH file into a clip.

    Parameters
    ----------
    path : str or os.PathLike
    units : "auto", {"cm", "m", "mm"} or float
        Length unit of the file, or metres per file unit (e.g. ``0.056444`` for the CMU
        conversions, whose unit is 1/0.45 inch). ``"auto"`` takes centimetres when the rest
        skeleton reaches farther than 10 file units from its root (about the hip height of a
        human, so 90 for one in centimetres), else metres.
    name : str, optional
        The skeleton's name; the file's stem by default.

    Returns
    -------
    Clip
        Joints in the file's (depth-first) order, times from 0 at ``fps = 1 / Frame Time``
        (snapped to the integer or NTSC ``n·1000/1001`` rate that prints as that Frame Time,
        so ``.0083333`` reads as 120 fps). The skeleton has identity rest rotations, each End
        Site as a :class:`~humanoid.skeleton.Site` of kind "end" named ``<joint>_end``, and
        in ``meta``: ``bvh_units`` (metres per file unit used), ``bvh_names`` (joint name →
        name in the file; names that are not identifiers are sanitised), ``bvh_channels``
        (joint name → channel names in the file), ``source``, and with ``units="auto"``
        ``bvh_units_guess``: the unit assumed, and why, in a sentence.

    Raises
    ------
    FileFormatError
        Naming the line: no HIERARCHY or MOTION, a bad keyword, number or channel, more than
        one ROOT, a frame with the wrong number of values, fewer or more frame lines than
        ``Frames:``, non-finite values, moving non-root position channels.

    Notes
    -----
    See the module notes for the conventions. Each joint may list its channels in any order
    and any subset; the positions are applied before the rotations, and the rotations in the
    listed order.
    """
    p = os.fspath(path)
    text = read_text(p, limit=MAX_BVH_BYTES)  # (a regular file, its size capped; UTF-8 or an error naming the byte)
    scale = _metres_per_unit(units, allow_auto=True)
    src = _Lines(p, text)
    joints = _parse_hierarchy(src)
    n_frames, frame_time, ft_token, first_line = _parse_motion_header(src, len(joints))
    data = _parse_frames(src, n_frames, [f"{j.name} {'XYZ'[a]}{kind}" for j in joints for kind, a in j.channels])

    guess = None
    if scale is None:
        scale, guess = _guess_units(_rest_reach(joints))
    fps = _snap_fps(frame_time, ft_token)
    return _build_clip(src, joints, data, scale, fps, name if name is not None else Path(p).stem, guess)


def _guess_units(reach: float) -> tuple[float, str]:
    """Metres per file unit when the file does not say (BVH never does), and the reason, for the
    user to read: centimetres when the rest skeleton reaches farther than 10 units from its root
    (about a human's hip height in cm is 90), else metres."""
    scale, name = (0.01, "centimetres") if reach > 10.0 else (1.0, "metres")
    note = (f"assumed {name}: the rest skeleton reaches {reach:.4g} file units from its root "
            f"({'more' if reach > 10.0 else 'not more'} than 10)")
    metres = reach * scale
    if not 0.35 <= metres <= 2.5:  # (a person reaches about 0.9 m from the hips)
        note += (f", so the skeleton reaches {metres:.3g} m, {'small' if metres < 0.35 else 'large'} for a person; "
                 "the CMU conversions use 0.056444 m per unit")
    return scale, note + "; give the unit to override (units=, --units)"


def _floats(src: _Lines, line: int, toks: list[str], what: str) -> np.ndarray:
    try:
        v = np.array([float(t) for t in toks], dtype=np.float64)
    except ValueError:
        raise src.error(line, f"bad number in {what}: {' '.join(toks)!r}") from None
    if not np.all(np.isfinite(v)):
        raise src.error(line, f"non-finite number in {what}: {' '.join(toks)!r}")
    return v


def _parse_hierarchy(src: _Lines) -> list[_Joint]:
    n, toks = src.next("HIERARCHY")
    if toks[0].upper() != "HIERARCHY":
        raise src.error(n, f"expected HIERARCHY, got {' '.join(toks)!r} (not a BVH file?)")
    joints: list[_Joint] = []
    column = 0
    # Stack of open blocks: a joint index, or -1 for an End Site.
    stack: list[int] = []
    pending: tuple[str, int | None, int] | None = None  # (kind, joint index or None, line) awaiting "{"
    n, toks = src.next("ROOT")
    while True:
        key = toks[0].upper()
        rest = toks[1:]
        if key in ("ROOT", "JOINT") or (key == "END" and rest[:1] and rest[0].upper() == "SITE"):
            if pending is not None:
                raise src.error(n, f"expected '{{' after line {pending[2]}, got {' '.join(toks)!r}")
            opens = bool(rest) and rest[-1] == "{"
            if opens:
                rest = rest[:-1]
            if key == "ROOT":
                if joints:
                    raise src.error(n, "a second ROOT: only one skeleton per file is supported")
                if stack:
                    raise src.error(n, "ROOT inside another joint")
            elif not joints:
                raise src.error(n, f"expected ROOT, got {toks[0]}")
            elif not stack or stack[-1] < 0:
                raise src.error(n, f"{toks[0]} outside a joint block")
            if key == "END":
                pending = ("end", None, n)
            else:
                if not rest:
                    raise src.error(n, f"{toks[0]} without a name")
                parent = -1 if key == "ROOT" else stack[-1]
                name = " ".join(rest)
                # (checked before the joint is kept: a hostile hierarchy stops at the limit)
                at_most(f"{src.path}, line {n}: the number of joints", len(joints) + 1, MAX_JOINTS)
                at_most(f"{src.path}, line {n}: the depth of joint {shown(name)!r}", len(stack) + 1, MAX_DEPTH)
                joints.append(_Joint(name, parent, np.zeros(3), n))
                pending = ("joint", len(joints) - 1, n)
            if opens:
                stack.append(-1 if pending[0] == "end" else pending[1])
                pending = None
        elif key == "{":
            if pending is None:
                raise src.error(n, "unexpected '{'")
            stack.append(-1 if pending[0] == "end" else pending[1])
            pending = None
        elif key == "}":
            if pending is not None:
                raise src.error(n, f"expected '{{' after line {pending[2]}")
            if not stack:
                raise src.error(n, "unmatched '}'")
            stack.pop()
        elif key == "OFFSET":
            if pending is not None or not stack:
                raise src.error(n, "OFFSET outside a joint block")
            if len(rest) != 3:
                raise src.error(n, f"OFFSET needs 3 numbers, got {len(rest)}")
            off = _floats(src, n, rest, "OFFSET")
            if stack[-1] < 0:
                # The End Site belongs to the innermost open joint.
                owner = next(j for j in reversed(stack) if j >= 0)
                joints[owner].end = off
            else:
                joints[stack[-1]].offset = off
        elif key == "CHANNELS":
            if pending is not None or not stack or stack[-1] < 0:
                raise src.error(n, "CHANNELS outside a joint block")
            j = joints[stack[-1]]
            if j.channels:
                raise src.error(n, f"joint {j.name!r} has a second CHANNELS line")
            try:
                count = int(rest[0])
            except (IndexError, ValueError):
                raise src.error(n, f"CHANNELS needs a count, got {' '.join(toks)!r}") from None
            names = rest[1:]
            if count != len(names):
                raise src.error(n, f"CHANNELS says {count} but lists {len(names)}: {' '.join(names)}")
            seen = set()
            for c in names:
                m = _CHANNEL.match(c)
                if m is None:
                    raise src.error(n, f"unknown channel {c!r} (expected Xposition ... Zrotation)")
                ch = (m.group(2).lower(), _AXIS[m.group(1).upper()])
                if ch in seen:
                    raise src.error(n, f"channel {c!r} listed twice")
                seen.add(ch)
                j.channels.append(ch)
            j.first_column = column
            column += count
        elif key == "MOTION":
            if pending is not None or stack:
                raise src.error(n, "MOTION before the hierarchy is closed (missing '}')")
            if not joints:
                raise src.error(n, "MOTION before any ROOT")
            src.back()  # let the motion parser read it again
            return joints
        else:
            raise src.error(n, f"unexpected {toks[0]!r} in the HIERARCHY section")
        if not stack and pending is None and joints:
            # The root block is closed: only MOTION may follow.
            try:
                n, toks = src.next("MOTION")
            except FileFormatError:
                raise src.error(n, "missing MOTION section: the file ends after the hierarchy") from None
            if toks[0].upper() != "MOTION":
                if toks[0].upper() == "ROOT":
                    raise src.error(n, "a second ROOT: only one skeleton per file is supported")
                raise src.error(n, f"expected MOTION after the hierarchy, got {' '.join(toks)!r}")
            src.back()
            return joints
        try:
            n, toks = src.next("MOTION")
        except FileFormatError:
            raise src.error(None, "missing MOTION section (the file ends inside HIERARCHY)") from None


def _parse_motion_header(src: _Lines, num_joints: int) -> tuple[int, float, str, int]:
    try:
        n, toks = src.next("MOTION")
    except FileFormatError:
        raise src.error(None, "missing MOTION section") from None
    if toks[0].upper() != "MOTION":
        raise src.error(n, f"expected MOTION, got {' '.join(toks)!r}")
    n, toks = src.next("'Frames: N'")
    if len(toks) != 2 or toks[0].lower() != "frames:":
        raise src.error(n, f"expected 'Frames: N', got {' '.join(toks)!r}")
    try:
        count = int(toks[1])
    except ValueError:
        raise src.error(n, f"bad frame count {toks[1]!r}") from None
    if count < 1:
        raise src.error(n, f"the file has {count} frames; a clip needs at least one")
    # (before anything is read or allocated for the frames)
    at_most(f"{src.path}, line {n}: 'Frames: {shown(toks[1])}' × {num_joints} joints", count * num_joints, MAX_CLIP_SAMPLES)
    n, toks = src.next("'Frame Time: dt'")
    if len(toks) != 3 or toks[0].lower() != "frame" or toks[1].lower() != "time:":
        raise src.error(n, f"expected 'Frame Time: dt', got {' '.join(toks)!r}")
    try:
        dt = float(toks[2])
    except ValueError:
        raise src.error(n, f"bad frame time {toks[2]!r}") from None
    if not (math.isfinite(dt) and dt > 0):
        raise src.error(n, f"frame time must be a positive number of seconds, got {toks[2]!r}")
    at_most(f"{src.path}, line {n}: the Frame Time (seconds)", dt, MAX_FRAME_TIME)
    at_most(f"{src.path}, line {n}: the frame rate (1 / Frame Time {shown(toks[2])})", 1.0 / dt, MAX_FPS)
    return count, dt, toks[2], n


def _parse_frames(src: _Lines, n_frames: int, columns: list[str]) -> np.ndarray:
    """The motion lines as a ``(n_frames, n_channels)`` array, read block by block: memory
    follows the lines the file has, not the count its header claims."""
    n_channels = len(columns)
    start, start_line = src.pos, src.line
    parts: list[np.ndarray] = []
    done = 0  # frame lines read
    last = None  # number of the last frame line
    for first, lines, end in src.blocks():
        rows = [(first + i, toks) for i, ln in enumerate(lines) if (toks := ln.split())]
        if not rows:
            continue
        if done + len(rows) > n_frames:
            raise src.error(rows[n_frames - done][0], f"more frame lines than 'Frames: {n_frames}'")
        counts = np.fromiter((len(t) for _, t in rows), dtype=np.int64, count=len(rows))
        bad = np.flatnonzero(counts != n_channels)
        if bad.size:
            f = int(bad[0])
            if f == len(rows) - 1 and done + f + 1 < n_frames and not src.text[end:].strip():
                raise src.error(rows[f][0], f"the file ends inside frame {done + f}: {counts[f]} of its {n_channels} "
                                            f"values, and 'Frames: {n_frames}' (a truncated file?)")
            raise src.error(rows[f][0], f"frame {done + f} has {counts[f]} values, the hierarchy declares {n_channels} channels")
        try:
            block = np.array([t for _, toks in rows for t in toks], dtype=np.float64).reshape(len(rows), n_channels)
        except ValueError:
            # Find the offending token only now, on the slow path.
            for f, (n, toks) in enumerate(rows):
                for t in toks:
                    try:
                        float(t)
                    except ValueError:
                        raise src.error(n, f"bad number {shown(t)!r} in frame {done + f}") from None
            raise
        finite = np.isfinite(block)
        if not np.all(finite):
            f, c = (int(v) for v in np.argwhere(~finite)[0])
            raise src.error(rows[f][0], f"non-finite value {shown(rows[f][1][c])!r} in frame {done + f}, channel {c} ({columns[c]})")
        parts.append(block)
        done += len(rows)
        last = rows[-1][0]
    if done < n_frames:
        raise src.error(last, f"'Frames: {n_frames}' but the file has only {done} frame lines")
    src.frames_at = (start, start_line)
    return np.concatenate(parts) if len(parts) > 1 else parts[0]


def _frame_line(src: _Lines, frame: int) -> int | None:
    """The number of the line of frame ``frame`` (for a message: read the lines again)."""
    start, line = src.frames_at
    if start is None:
        return None
    seen = 0
    for first, lines, _ in src.blocks(start, line):
        for i, ln in enumerate(lines):
            if ln.split():
                if seen == frame:
                    return first + i
                seen += 1
    return None


def _snap_fps(dt: float, token: str) -> float:
    # The printed frame time carries limited digits (CMU: ".0083333" for 1/120 s). Take the
    # integer or NTSC rate whose frame time prints as the same digits, if there is one.
    mant = token.lower().split("e")[0].lstrip("+-")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    exp = int(token.lower().split("e")[1]) if "e" in token.lower() else 0
    half_ulp = 0.5 * 10.0 ** (exp - decimals) * (1 + 1e-9)
    raw = 1.0 / dt
    for cand in (round(raw), round(raw * 1.001) / 1.001):
        if cand > 0 and abs(1.0 / cand - dt) <= half_ulp:
            return float(cand)
    return raw


def _rest_reach(joints: list[_Joint]) -> float:
    pos = np.zeros((len(joints), 3))
    reach = 0.0
    for j, jt in enumerate(joints):
        if jt.parent >= 0:
            pos[j] = pos[jt.parent] + jt.offset
        reach = max(reach, float(np.linalg.norm(pos[j])))
        if jt.end is not None:
            reach = max(reach, float(np.linalg.norm(pos[j] + jt.end)))
    return reach


def _sanitise(names: list[str]) -> list[str]:
    out: list[str] = []
    used: set[str] = set()
    for raw in names:
        s = _IDENT_BAD.sub("_", raw) or "_"
        if s[0].isdigit():
            s = "_" + s
        base, k = s, 2
        while s in used:
            s = f"{base}_{k}"
            k += 1
        used.add(s)
        out.append(s)
    return out


def _check_ranges(src: _Lines, joints: list[_Joint], data: np.ndarray, scale: float) -> None:
    """Every length within MAX_COORDINATE once in metres, every angle within MAX_ANGLE: the
    joint, and the frame and channel, named (a finite but absurd value would reach the checks)."""
    unit = f"metres at {scale:.6g} m per file unit"
    for jt in joints:
        for what, v in (("OFFSET", jt.offset), ("End Site OFFSET", jt.end)):
            if v is not None:
                at_most(f"{src.path}, line {jt.line}: the {what} of joint {shown(jt.name)!r} ({unit})",
                        float(np.max(np.abs(v))) * scale, MAX_COORDINATE)
    for kind, limit, factor, unit in (("position", MAX_COORDINATE, scale, unit), ("rotation", MAX_ANGLE, 1.0, "degrees")):
        cols = [(jt, jt.first_column + c, axis) for jt in joints for c, (k, axis) in enumerate(jt.channels) if k == kind]
        if not cols:
            continue
        worst = np.max(np.abs(data[:, [c for _, c, _ in cols]]), axis=0) * factor
        if np.all(worst <= float(limit)):
            continue
        k = int(np.argmax(worst))
        jt, c, axis = cols[k]
        f = int(np.argmax(np.abs(data[:, c])))
        line = _frame_line(src, f)
        where = f"{src.path}, line {line}" if line is not None else src.path
        at_most(f"{where}: frame {f}, channel {c} ({shown(jt.name)} {'XYZ'[axis]}{kind}, {unit})",
                float(np.abs(data[f, c])) * factor, limit)


def _build_clip(src: _Lines, joints: list[_Joint], data: np.ndarray, scale: float, fps: float, name: str,
                units_guess: str | None = None) -> Clip:
    T = data.shape[0]
    J = len(joints)
    _check_ranges(src, joints, data, scale)
    names = _sanitise([j.name for j in joints])
    rest_t = np.stack([j.offset for j in joints]) * scale
    root = np.broadcast_to(rest_t[0], (T, 3)).copy()
    local = np.empty((T, J, 4))
    local[:] = quat.IDENTITY
    # Joints with the same rotation axis sequence are converted together.
    groups: dict[tuple[int, ...], list[int]] = {}
    for j, jt in enumerate(joints):
        pos_cols = {axis: jt.first_column + c for c, (kind, axis) in enumerate(jt.channels) if kind == "position"}
        if pos_cols:
            cols = [pos_cols.get(a) for a in range(3)]
            value = np.stack(
                [data[:, c] * scale if c is not None else np.full(T, rest_t[j, a]) for a, c in enumerate(cols)], axis=1
            )
            if j == 0:
                root = value
            else:
                spread = np.max(np.ptp(value, axis=0))
                # Constant up to print noise: 1e-6 m, or one part in 1e6 of the value.
                tol = max(1e-6, 1e-6 * float(np.max(np.abs(value))))
                if spread > tol:
                    raise src.error(
                        jt.line,
                        f"joint {jt.name!r} has position channels that move by {spread:.6g} m over the clip; "
                        "only the root may translate in a humanoid Clip",
                    )
                rest_t[j] = value[0]
        seq = tuple(axis for kind, axis in jt.channels if kind == "rotation")
        if seq:
            groups.setdefault(seq, []).append(j)
    for seq, js in groups.items():
        cols = np.array(
            [[joints[j].first_column + c for c, (kind, _) in enumerate(joints[j].channels) if kind == "rotation"] for j in js]
        )  # (G, len(seq))
        ang = np.radians(data[:, cols])  # (T, G, len(seq))
        q = np.broadcast_to(quat.IDENTITY, (T, len(js), 4))
        for k, axis in enumerate(seq):
            q = quat.mul(q, quat.from_axis_angle(np.eye(3)[axis], ang[..., k]))
        local[:, js] = q
    sites = tuple(
        Site(f"{names[j]}_end", j, jt.end * scale, "end") for j, jt in enumerate(joints) if jt.end is not None
    )
    channel_names = {
        names[j]: tuple(f"{'XYZ'[a]}{kind}" for kind, a in jt.channels) for j, jt in enumerate(joints)
    }
    skel = Skeleton(
        names=tuple(names),
        parents=np.array([jt.parent for jt in joints], dtype=np.int64),
        rest_translation=rest_t,
        sites=sites,
        name=name,
        meta={
            "source": f"BVH {src.path}",
            "bvh_units": scale,
            **({} if units_guess is None else {"bvh_units_guess": units_guess}),
            "bvh_names": {n: jt.name for n, jt in zip(names, joints)},
            "bvh_channels": channel_names,
        },
    )
    return Clip(skel, np.arange(T) / fps, root, local, fps)
