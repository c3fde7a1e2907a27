"""What every generator returns: the motion, its keys and planned contacts, its report, its files.

A :class:`Result` is the one contract between the generators (walk, grasp, and every gait to
come) and everything that follows them: the checks and the report are shared
(:func:`humanoid.checks.evaluate` on the posed clip, plus the generator's own checks), and so
are the writers (:meth:`Result.write` picks USD or BVH by the file's extension).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from .contacts import ContactSchedule
from .ground import Ground
from .motion import Clip
from .posed import PosedClip
from .report import Report

__all__ = ["Keys", "Result"]


@dataclass(frozen=True, eq=False)
class Keys:
    """The keys a clip was sampled from: what an animator edits.

    ``rotations`` is ``(key_times (K,), key_rots (K, J, 4))`` (w, x, y, z) shared by all
    joints, or ``{joint name: (key_times, key_rots (K_j, 4))}``; ``root`` is ``(key_times
    (K,), positions (K, 3))`` in metres, or None (the root's rest position); ``method`` how the
    rotations are interpolated (``"squad"`` or ``"slerp"``; the root by cubic Hermite).
    """

    rotations: object
    root: tuple | None = None
    method: str = "squad"

    @property
    def times(self) -> np.ndarray:
        """The union of every track's key times, seconds."""
        tracks = [self.rotations[0]] if isinstance(self.rotations, tuple) else [t for t, _ in self.rotations.values()]
        if self.root is not None:
            tracks.append(self.root[0])
        return np.unique(np.concatenate([np.atleast_1d(np.asarray(t, dtype=np.float64)) for t in tracks]))


@dataclass(frozen=True, eq=False)
class Result:
    """A generated motion.

    Attributes
    ----------
    generator : str
        Who made it (``"walk"``, ``"grasp"``, ...).
    clip : Clip
        The motion, frame by frame: what the files hold and the checks measure.
    keys : Keys or None
        The keys it was sampled from (squad rotations, Hermite root path), for a keys-only file.
    contacts : ContactSchedule or None
        Which sole sites the generator planned on the ground, per frame (None: the checks
        detect contacts from the motion).
    ground : Ground
        What the feet stand on.
    gravity : float
        m/s², for the balance checks.
    norms : tuple of GaitNorm or None
        The bands the gait figures are judged by (None: normal level walking,
        :data:`humanoid.gait.NORMAL_GAIT`).
    checks : tuple of callables
        The generator's own checks: each ``check(result) -> Report`` is added to the shared
        report.
    extras : tuple of Curves, Points or Mesh
        Geometry written into the file beside the character (an object held).
    debug : callable or None
        ``debug(result) -> extras``: debug geometry (footprints, CoM and ZMP paths), written
        with ``write(..., debug=True)``.
    detail : object
        The generator's own record (e.g. :class:`generators.walk.WalkResult`).
    info : mapping
        Timings and diagnostics.
    """

    generator: str
    clip: Clip
    keys: Keys | None = None
    contacts: ContactSchedule | None = None
    ground: Ground = field(default_factory=Ground)
    gravity: float = 9.81
    norms: tuple | None = None
    checks: tuple[Callable[["Result"], Report], ...] = ()
    extras: tuple = ()
    debug: Callable[["Result"], tuple] | None = None
    detail: object = None
    info: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.clip, Clip):
            raise TypeError(f"Result.clip must be a humanoid.motion.Clip, got {type(self.clip).__name__}")
        if self.contacts is not None and self.contacts.num_frames != self.clip.num_frames:
            raise ValueError(f"the contact schedule has {self.contacts.num_frames} frames, the clip {self.clip.num_frames}")
        object.__setattr__(self, "checks", tuple(self.checks))
        object.__setattr__(self, "extras", tuple(self.extras))
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))

    @cached_property
    def posed(self) -> PosedClip:
        """The clip posed on its skeleton, once (every check measures it)."""
        return PosedClip(self.clip.skeleton, self.clip)

    def release(self) -> None:
        """Let go of the posed clip :meth:`report` measured (world transforms and sites of every
        frame: the largest thing a Result holds, about 4.7 kB a frame); it is posed again if asked."""
        self.__dict__.pop("posed", None)

    def report(self) -> Report:
        """The shared checks (contacts, balance, gait figures) and the generator's own, measured
        on the clip (:func:`humanoid.checks.evaluate`)."""
        from .checks import evaluate
        from .gait import NORMAL_GAIT

        report = evaluate(self.posed, schedule=self.contacts, ground=self.ground, g=self.gravity,
                          norms=NORMAL_GAIT if self.norms is None else self.norms)
        for check in self.checks:
            report = report + check(self)
        return report

    def write(self, path, *, keys_only: bool = False, debug: bool = False, **options) -> Path:
        """Write the motion to ``path``, its format from the extension.

        Parameters
        ----------
        path : str or path-like
            ``.usda`` / ``.usdc``: UsdSkel with the skinned body and the extras
            (:func:`humanoid.usd.write_usd`); ``.bvh``: the skeleton and its motion
            (:func:`humanoid.bvh.write_bvh`; no mesh, no extras): :func:`humanoid.files.write_clip`.
            Written atomically.
        keys_only : bool
            USD only: write the keys instead of every frame (:func:`humanoid.usd.write_usd_keys`),
            for editing in a DCC. USD interpolates between samples by slerp, not squad, so
            between the keys the file plays back a slightly different motion: a planted foot
            may move by the few millimetres ``keys_only_errors`` reports.
        debug : bool
            USD only: also write the generator's debug geometry.
        **options
            The writer's: ``skin``, ``up_axis``, ``meters_per_unit``, ``root_name``, ``rig_data``
            (USD); ``units``, ``rotation_order``, ``precision`` (BVH).
        """
        from .files import write_clip

        target = Path(os.fspath(path))
        if target.suffix.lower() == ".bvh":
            if keys_only or debug:
                raise ValueError(f"{str(target)!r}: a BVH file holds frames only (no keys-only, no debug geometry)")
            return write_clip(target, self.clip, **options)
        options.setdefault("gravity", self.gravity)  # (USD keeps it: humanoid check balances under it)
        extras = self.extras + (tuple(self.debug(self)) if debug and self.debug is not None else ())
        if not keys_only:
            return write_clip(target, self.clip, extras=extras, **options)
        from .usd import write_usd_keys

        if self.keys is None:
            raise ValueError(f"the {self.generator} result has no keys to write (keys_only)")
        at = _nearest_frames(self.clip.times, self.keys.times)
        return write_usd_keys(target, self.clip.skeleton, self.keys.rotations, self.keys.root, fps=self.clip.fps,
                              method=self.keys.method, extras=tuple(_at_frames(e, at) for e in extras), **options)


def _nearest_frames(times: np.ndarray, at: np.ndarray) -> np.ndarray:
    k = np.clip(np.searchsorted(times, at), 1, max(len(times) - 1, 1)) if len(times) > 1 else np.zeros(len(at), int)
    if len(times) > 1:
        k = np.where(np.abs(times[k - 1] - at) <= np.abs(times[k] - at), k - 1, k)
    return k


def _at_frames(extra, frames: np.ndarray):
    """A per-frame extra at some of the clip's frames (a keys-only file samples it at its keys)."""
    from dataclasses import replace

    from .extras import Curves, Mesh

    if isinstance(extra, Curves) and extra.per_frame:
        return replace(extra, curves=[extra.curves[f] for f in frames])
    if isinstance(extra, Mesh) and extra.transforms is not None and extra.transforms.ndim == 3:
        return replace(extra, transforms=extra.transforms[frames])
    return extra
