"""Read, validate and write rig files (the ``humanoid-rig`` JSON format, version 1).

The format is described in :mod:`rigs`. Reading is two passes: this module
checks the file's structure (known keys, required fields, types, finite
numbers) and raises :class:`~humanoid.errors.FileFormatError` naming the file,
the row and the field; :class:`~humanoid.skeleton.Skeleton` then checks the
hierarchy and the values (duplicate names, unknown parents, cycles, unit
rotations, non-negative masses, ``min <= max`` limits), and its
:class:`~humanoid.errors.SkeletonError` is re-raised with the file name in front.
"""

from __future__ import annotations

import json
import math
import numbers
import os
from pathlib import Path

import numpy as np

from humanoid.errors import FileFormatError, SkeletonError
from humanoid.files import read_json, remembering_duplicates
from humanoid.skeleton import Site, Skeleton

__all__ = [
    "FORMAT",
    "VERSION",
    "HEIGHT_RANGE",
    "MASS_RANGE",
    "check_body_size",
    "load_file",
    "dumps",
    "to_document",
    "is_path_like",
]

FORMAT = "humanoid-rig"
VERSION = 1

#: Plausible human stature (m) and body mass (kg) for ``rigs.load(height=, mass=)``.
HEIGHT_RANGE = (0.5, 2.5)
MASS_RANGE = (10.0, 300.0)

_HEADER_REQUIRED = ("format", "version", "name", "units", "reference_stature", "reference_mass", "joints")
_HEADER_OPTIONAL = ("sex", "source", "sites")
_JOINT_REQUIRED = ("name", "parent", "translation", "mass", "com", "limits")
_JOINT_OPTIONAL = ("rotation",)
_SITE_REQUIRED = ("name", "joint", "offset", "kind")
_UNITS = {"length": ("m",), "angle": ("deg", "rad"), "mass": ("kg",)}
_AXES = ("x", "y", "z")
# The joint masses must add up to the header's reference_mass to this relative
# tolerance (the files store masses to 1 mg; a real mismatch is a typo).
_MASS_SUM_RTOL = 1e-6


# ---------------------------------------------------------------------- arguments
def check_body_size(height=None, mass=None) -> tuple[float | None, float | None]:
    """Validate the ``height`` (m) and ``mass`` (kg) arguments of :func:`rigs.load`.

    ``None`` passes through. A non-number raises ``TypeError``; a non-finite,
    non-positive or implausible value (outside :data:`HEIGHT_RANGE` /
    :data:`MASS_RANGE`) raises ``ValueError`` naming the argument and the limit.

    >>> check_body_size(1.8, 75)
    (1.8, 75.0)
    >>> check_body_size(height=3.0)
    Traceback (most recent call last):
    ...
    ValueError: height = 3 m is implausible for a human: expected 0.5 to 2.5 m
    """
    return (
        _check_size(height, "height", HEIGHT_RANGE, "m"),
        _check_size(mass, "mass", MASS_RANGE, "kg"),
    )


def _check_size(value, name, limits, unit) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number ({unit}), got {type(value).__name__} {value!r}")
    v = float(value)
    lo, hi = limits
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a finite number > 0 {unit} (plausible: {lo:g} to {hi:g} {unit}), got {value!r}")
    if not lo <= v <= hi:
        raise ValueError(f"{name} = {v:g} {unit} is implausible for a human: expected {lo:g} to {hi:g} {unit}")
    return v


# ---------------------------------------------------------------------- reading
def load_file(path, *, height: float | None = None, mass: float | None = None) -> Skeleton:
    """Load a rig file and scale it to ``height`` (m) and ``mass`` (kg).

    Lengths (translations, centres of mass, site offsets) are multiplied by
    ``height / reference_stature``; the segment masses are rescaled so that they
    sum to ``mass`` (the file's ``reference_mass`` when ``mass`` is None).
    """
    height, mass = check_body_size(height, mass)
    path = Path(path)
    where = str(path)
    doc = read_json(path, object_pairs_hook=remembering_duplicates)  # (a regular file, size and nesting capped)
    header, rows, sites = _validate(doc, where)

    ref_h = header["reference_stature"]
    ref_m = header["reference_mass"]
    meta = {
        "format_version": header["version"],
        "source_file": where,
        "sex": header.get("sex"),
        "reference_stature": ref_h,
        "reference_mass": ref_m,
        "source": tuple(header.get("source", ())),
    }
    try:
        base = Skeleton.from_parent_names(rows, sites=sites, name=header["name"], meta=meta)
    except SkeletonError as e:
        raise SkeletonError(f"{where}: {e}") from e

    total = float(base.mass.sum())
    if not math.isclose(total, ref_m, rel_tol=_MASS_SUM_RTOL):
        raise FileFormatError(
            f"{where}: the joint masses sum to {total:.6f} kg but the header's reference_mass is {ref_m:g} kg"
        )
    target_h = ref_h if height is None else height
    target_m = ref_m if mass is None else mass
    s = target_h / ref_h
    seg_mass = base.mass * (target_m / total)
    # Put the rounding residue on the heaviest segment so the masses add up to the body mass.
    k = int(np.argmax(seg_mass))
    seg_mass[k] += target_m - seg_mass.sum()
    meta.update(stature=target_h, mass=target_m)
    return Skeleton(
        names=base.names,
        parents=base.parents,
        rest_translation=base.rest_translation * s,
        rest_rotation=base.rest_rotation,
        mass=seg_mass,
        com=base.com * s,
        limits=base.limits,
        sites=tuple(Site(x.name, x.joint, x.offset * s, x.kind) for x in base.sites),
        name=base.name,
        meta=meta,
    )


def _is_number(v) -> bool:
    return type(v) in _NUMBER or (isinstance(v, (int, float)) and not isinstance(v, bool))


_NUMBER = (float, int)  # what JSON numbers load as (checked first: the loader's hot path)


def _fail(where: str, field: str, problem: str):
    raise FileFormatError(f"{where}: field {field!r}: {problem}")


def _check_keys(obj, where: str, required, optional):
    dups = getattr(obj, "duplicates", [])
    if dups:
        raise FileFormatError(f"{where}: field {dups[0]!r} given twice")
    for key in obj:
        if key not in required and key not in optional:
            allowed = ", ".join(required + optional)
            raise FileFormatError(f"{where}: unknown field {key!r} (allowed: {allowed})")
    for key in required:
        if key not in obj:
            raise FileFormatError(f"{where}: field {key!r}: missing")


def _vector(obj, key: str, n: int, where: str) -> list[float]:
    v = obj[key]
    if type(v) is list and len(v) == n and all([type(c) in _NUMBER for c in v]):
        try:
            out = [float(c) for c in v]
        except OverflowError:  # an integer beyond floats: not finite either
            _fail(where, key, f"expected {n} finite numbers, got {v}")
        if math.isfinite(sum(out)) or all(math.isfinite(c) for c in out):
            return out
        _fail(where, key, f"expected {n} finite numbers, got {v}")
    if not isinstance(v, list) or len(v) != n or not all(_is_number(c) for c in v):
        _fail(where, key, f"expected a list of {n} numbers, got {json.dumps(v)}")
    if not all(math.isfinite(c) for c in v):
        _fail(where, key, f"expected {n} finite numbers, got {v}")
    return [float(c) for c in v]


def _positive(obj, key: str, where: str) -> float:
    v = obj[key]
    if not _is_number(v) or not math.isfinite(v) or v <= 0:
        _fail(where, key, f"expected a finite number > 0, got {json.dumps(v)}")
    return float(v)


def _validate(doc, where: str):
    """Check the document's structure; return (header, joint rows, site tuples) for Skeleton."""
    if not isinstance(doc, dict):
        raise FileFormatError(f"{where}: expected a JSON object at the top level, got {type(doc).__name__}")
    _check_keys(doc, where, _HEADER_REQUIRED, _HEADER_OPTIONAL)
    if doc["format"] != FORMAT:
        _fail(where, "format", f"expected {FORMAT!r}, got {json.dumps(doc['format'])}")
    if doc["version"] != VERSION or not isinstance(doc["version"], int) or isinstance(doc["version"], bool):
        _fail(where, "version", f"this loader reads version {VERSION}, got {json.dumps(doc['version'])}")
    if not isinstance(doc["name"], str) or not doc["name"]:
        _fail(where, "name", f"expected a non-empty string, got {json.dumps(doc['name'])}")
    if "sex" in doc and doc["sex"] is not None and not isinstance(doc["sex"], str):
        _fail(where, "sex", f"expected a string or null, got {json.dumps(doc['sex'])}")
    if "source" in doc:
        src = doc["source"]
        if isinstance(src, str):
            doc["source"] = [src]
        elif not isinstance(src, list) or not all(isinstance(s, str) for s in src):
            _fail(where, "source", "expected a string or a list of strings")
    units = doc["units"]
    if not isinstance(units, dict):
        _fail(where, "units", f"expected an object like {json.dumps({k: v[0] for k, v in _UNITS.items()})}")
    _check_keys(units, f"{where}: units", tuple(_UNITS), ())
    for key, allowed in _UNITS.items():
        if units[key] not in allowed:
            _fail(f"{where}: units", key, f"expected one of {', '.join(map(repr, allowed))}, got {json.dumps(units[key])}")
    to_rad = math.pi / 180.0 if units["angle"] == "deg" else 1.0
    header = {
        "version": doc["version"],
        "name": doc["name"],
        "reference_stature": _positive(doc, "reference_stature", where),
        "reference_mass": _positive(doc, "reference_mass", where),
    }
    if doc.get("sex") is not None:
        header["sex"] = doc["sex"]
    if "source" in doc:
        header["source"] = doc["source"]

    joints = doc["joints"]
    if not isinstance(joints, list) or not joints:
        _fail(where, "joints", "expected a non-empty list of joint rows")
    rows = []
    for i, row in enumerate(joints):
        at = f"{where}: joints[{i}]"
        if not isinstance(row, dict):
            raise FileFormatError(f"{at}: expected an object, got {json.dumps(row)}")
        name = row.get("name")
        if isinstance(name, str) and name:
            at = f"{at} {name!r}"
        _check_keys(row, at, _JOINT_REQUIRED, _JOINT_OPTIONAL)
        if not isinstance(name, str) or not name:
            _fail(at, "name", f"expected a non-empty string, got {json.dumps(name)}")
        parent = row["parent"]
        if parent is not None and (not isinstance(parent, str) or not parent):
            _fail(at, "parent", f"expected a joint name or null (for the root), got {json.dumps(parent)}")
        out = {
            "name": name,
            "parent": parent,
            "translation": _vector(row, "translation", 3, at),
            "com": _vector(row, "com", 3, at),
        }
        if "rotation" in row:
            out["rotation"] = _vector(row, "rotation", 4, at)
        m = row["mass"]
        if not _is_number(m) or not math.isfinite(m):
            _fail(at, "mass", f"expected a finite number (kg), got {json.dumps(m)}")
        out["mass"] = float(m)
        out["limits"] = _limits(row["limits"], at, to_rad)
        rows.append(out)

    names = {r["name"] for r in rows}
    site_rows = doc.get("sites", [])
    if not isinstance(site_rows, list):
        _fail(where, "sites", "expected a list of site rows")
    sites = []
    for i, row in enumerate(site_rows):
        at = f"{where}: sites[{i}]"
        if not isinstance(row, dict):
            raise FileFormatError(f"{at}: expected an object, got {json.dumps(row)}")
        name = row.get("name")
        if isinstance(name, str) and name:
            at = f"{at} {name!r}"
        _check_keys(row, at, _SITE_REQUIRED, ())
        for key in ("name", "joint", "kind"):
            if not isinstance(row[key], str) or not row[key]:
                _fail(at, key, f"expected a non-empty string, got {json.dumps(row[key])}")
        if row["joint"] not in names:
            _fail(at, "joint", f"no joint named {row['joint']!r} in this file")
        sites.append((row["name"], row["joint"], _vector(row, "offset", 3, at), row["kind"]))
    return header, rows, sites


_UNLIMITED = ((-math.inf, math.inf),) * 3


def _limits(lim, at: str, to_rad: float) -> np.ndarray:
    if lim is None:
        return np.array(_UNLIMITED)
    if not isinstance(lim, dict):
        _fail(at, "limits", f'expected null or an object {{"x": [min, max], "y": ..., "z": ...}}, got {json.dumps(lim)}')
    _check_keys(lim, f"{at}: limits", _AXES, ())
    out = list(_UNLIMITED)
    for a, axis in enumerate(_AXES):
        v = lim[axis]
        if v is None:
            continue
        if not isinstance(v, list) or len(v) != 2 or not (_is_number(v[0]) and _is_number(v[1])):
            _fail(at, f"limits.{axis}", f"expected null or [min, max], got {json.dumps(v)}")
        if not (math.isfinite(v[0]) and math.isfinite(v[1])):
            _fail(at, f"limits.{axis}", f"expected finite numbers (null for unlimited), got {v}")
        out[a] = (v[0] * to_rad, v[1] * to_rad)
    return np.array(out)


# ---------------------------------------------------------------------- writing
def _clean(x) -> float:
    """A float for JSON at full precision, with -0.0 written as 0.0."""
    return float(x) + 0.0


def dumps(doc: dict) -> str:
    """Serialise a rig document: one header field, one joint row or one site row per line.

    >>> print(dumps({"name": "tiny", "joints": [{"name": "root", "parent": None}]}))
    {
      "name": "tiny",
      "joints": [
        {"name": "root", "parent": null}
      ]
    }
    <BLANKLINE>
    """
    lines = ["{"]
    items = list(doc.items())
    for i, (key, value) in enumerate(items):
        comma = "," if i < len(items) - 1 else ""
        if isinstance(value, list) and value:
            lines.append(f"  {json.dumps(key)}: [")
            for j, element in enumerate(value):
                sep = "," if j < len(value) - 1 else ""
                lines.append(f"    {json.dumps(element, ensure_ascii=False, allow_nan=False)}{sep}")
            lines.append(f"  ]{comma}")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value, ensure_ascii=False, allow_nan=False)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _degrees(rad: float):
    d = round(math.degrees(rad), 9) + 0.0
    return int(d) if d.is_integer() else d


def to_document(skeleton: Skeleton) -> dict:
    """The rig document of a skeleton, at its current size (``meta["stature"]`` is its stature).

    Numbers are written at full precision, so reading the document back gives
    the same skeleton (limits to within a degree/radian round trip).
    """
    stature = skeleton.meta.get("stature")
    if stature is None:
        raise ValueError(f"skeleton {skeleton.name!r} has no meta['stature']; cannot write its reference stature")
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "name": skeleton.name,
        "sex": skeleton.meta.get("sex"),
        "units": {"length": "m", "angle": "deg", "mass": "kg"},
        "reference_stature": float(stature),
        "reference_mass": float(skeleton.total_mass),
        "source": list(skeleton.meta.get("source", ())),
        "joints": [],
        "sites": [],
    }
    if not doc["source"]:
        del doc["source"]
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    for j, name in enumerate(skeleton.names):
        p = int(skeleton.parents[j])
        lim = skeleton.limits[j]
        if np.all(np.isinf(lim)):
            limits = None
        else:
            limits = {
                axis: None if np.all(np.isinf(lim[a])) else [_degrees(lim[a, 0]), _degrees(lim[a, 1])]
                for a, axis in enumerate(_AXES)
            }
        row = {
            "name": name,
            "parent": None if p < 0 else skeleton.names[p],
            "translation": [_clean(c) for c in skeleton.rest_translation[j]],
        }
        if not np.array_equal(skeleton.rest_rotation[j], identity):
            row["rotation"] = [_clean(c) for c in skeleton.rest_rotation[j]]
        row["mass"] = _clean(skeleton.mass[j])
        row["com"] = [_clean(c) for c in skeleton.com[j]]
        row["limits"] = limits
        doc["joints"].append(row)
    for s in skeleton.sites:
        doc["sites"].append(
            {"name": s.name, "joint": skeleton.names[s.joint], "offset": [_clean(c) for c in s.offset], "kind": s.kind}
        )
    return doc


def is_path_like(name_or_path) -> bool:
    """Whether ``rigs.load``'s argument names a file rather than a built-in rig."""
    if isinstance(name_or_path, os.PathLike):
        return True
    s = str(name_or_path)
    return s.endswith(".json") or "/" in s or os.sep in s or (os.altsep is not None and os.altsep in s)
