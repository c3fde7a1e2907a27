"""Clips in and out of files, the format picked by the extension: UsdSkel and BVH.

>>> sorted(WRITERS), sorted(READERS)
(['.bvh', '.usda', '.usdc'], ['.bvh', '.usd', '.usda', '.usdc', '.usdz'])
"""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path
from types import MappingProxyType

from .errors import FileFormatError
from .limits import MAX_BVH_BYTES, MAX_JSON_BYTES, MAX_JSON_DEPTH, MAX_USD_BYTES, Limit, shown

__all__ = ["READERS", "WRITERS", "extension", "check_input", "read_bytes", "read_text", "read_json", "JsonObject", "remembering_duplicates", "read_clip", "write_clip"]

#: Extensions read, and what.
READERS = MappingProxyType({".usda": "UsdSkel", ".usdc": "UsdSkel", ".usd": "UsdSkel", ".usdz": "UsdSkel", ".bvh": "BVH"})
#: Extensions written, and what.
WRITERS = MappingProxyType({".usda": "UsdSkel, text", ".usdc": "UsdSkel, binary", ".bvh": "BVH"})


def extension(path, table=READERS, what: str = "read it") -> str:
    """The path's extension (lower case), which must be one of ``table``'s (:data:`READERS`,
    :data:`WRITERS`): ``ValueError`` naming the path and the choices otherwise."""
    ext = Path(os.fspath(path)).suffix.lower()
    if ext not in table:
        raise ValueError(f"{shown(os.fspath(path))!r}: the extension must be one of {', '.join(table)} to {what}")
    return ext


_ext = extension


def check_input(path, what: str = "", limit: Limit | None = None) -> os.stat_result:
    """The input file's stat, after checking that it is a regular file within ``limit`` bytes:
    a folder, a device (``/dev/zero``), a pipe or an oversized file raises, naming it."""
    p = os.fspath(path)
    at = f"{what} {shown(p)}".strip()
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise FileNotFoundError(f"{at}: no such file") from None
    except OSError as exc:
        raise FileFormatError(f"{at}: cannot be read ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileFormatError(f"{at}: is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise FileFormatError(f"{at}: is not a regular file (a device or a pipe)")
    if limit is not None and st.st_size > float(limit):
        raise FileFormatError(f"{at}: is {st.st_size} bytes; the limit is {int(limit)} ({limit.reason})")
    return st


def read_bytes(path, what: str = "", limit: Limit = MAX_JSON_BYTES) -> bytes:
    """A regular file's bytes, read with a cap (a file that grows while read, or one that
    reports no size, as /proc files do, is still read no further than ``limit``)."""
    st = check_input(path, what, limit)
    at = f"{what} {shown(os.fspath(path))}".strip()
    cap = int(limit) + 1
    chunks, size = [], 0
    try:
        with open(path, "rb") as fh:
            # (in pieces the size the file says it has: read(cap) would hold a buffer of the whole cap)
            while size < cap:
                piece = fh.read(min(cap - size, max(st.st_size + 1, 1 << 16)))
                if not piece:
                    break
                chunks.append(piece)
                size += len(piece)
    except OSError as exc:
        raise FileFormatError(f"{at}: cannot be read ({exc.strerror or exc})") from None
    if size > int(limit):
        raise FileFormatError(f"{at}: is larger than {int(limit)} bytes ({limit.reason})")
    return b"".join(chunks)


def read_text(path, what: str = "", limit: Limit = MAX_JSON_BYTES) -> str:
    """A regular file's text (UTF-8), read with a cap; undecodable bytes name the file and the offset."""
    data = read_bytes(path, what, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        at = f"{what} {shown(os.fspath(path))}".strip()
        raise FileFormatError(f"{at}: not UTF-8 text (byte {exc.start}: {data[exc.start:exc.start + 1]!r})") from None


class JsonObject(dict):
    """A JSON object that remembers the keys given twice in ``duplicates`` (json keeps only the last)."""

    __slots__ = ("duplicates",)


def remembering_duplicates(pairs) -> JsonObject:
    """An ``object_pairs_hook`` for :func:`read_json`: objects as :class:`JsonObject`, so that a reader can
    refuse a key given twice (which of the two was meant is not known)."""
    obj = JsonObject()
    obj.duplicates = []
    for key, value in pairs:
        if key in obj:
            obj.duplicates.append(key)
        obj[key] = value
    return obj


def read_json(path, what: str = "", limit: Limit = MAX_JSON_BYTES, depth: Limit = MAX_JSON_DEPTH, *, object_pairs_hook=None):
    """A JSON file's document, read with a size cap and a nesting cap (checked before parsing:
    Python's parser would recurse into a deeply nested file until the stack runs out)."""
    import json

    text = read_text(path, what, limit)
    if text.startswith("\ufeff"):  # a byte order mark (Windows editors write one): ignored, as RFC 8259 allows
        text = text[1:]
    at = f"{what} {shown(os.fspath(path))}".strip()
    deepest = _json_depth(text)
    if deepest > int(depth):
        raise FileFormatError(f"{at}: nested {deepest} deep; the limit is {int(depth)} ({depth.reason})")
    try:
        return json.loads(text, object_pairs_hook=object_pairs_hook)
    except json.JSONDecodeError as exc:
        raise FileFormatError(f"{at}: not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    except ValueError as exc:  # (Python's cap on an integer's digits, met while parsing: the number is no length)
        if "integer string conversion" not in str(exc):
            raise
        raise FileFormatError(f"{at}: holds an integer of more than {sys.get_int_max_str_digits()} digits; "
                              "no number of the toolkit has that many") from None
    except RecursionError:  # (beyond the depth check: never, but a clear line rather than a traceback)
        raise FileFormatError(f"{at}: nested too deep to read") from None


def _json_depth(text: str) -> int:
    """The deepest nesting of brackets outside strings (an upper bound is enough: in one pass
    of numpy over the characters, strings masked by their unescaped quotes)."""
    import numpy as np

    if "[" not in text and "{" not in text:
        return 0
    b = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    quote = b == ord('"')
    if quote.any():  # a quote escaped by an odd run of backslashes does not count
        back = b == ord("\\")
        run = np.zeros(b.size, dtype=np.int64)
        idx = np.flatnonzero(back)
        if idx.size:
            starts = np.r_[True, np.diff(idx) > 1]
            group = np.cumsum(starts)
            first = idx[starts][group - 1]
            run[idx] = idx - first + 1
        prev = np.r_[0, run[:-1]]
        quote &= prev % 2 == 0
    inside = np.cumsum(quote) % 2 == 1  # (a quote itself counts as inside: it is no bracket)
    step = np.where(inside, 0, (b == ord("[")).astype(np.int64) + (b == ord("{")) - (b == ord("]")) - (b == ord("}")))
    return int(np.max(np.cumsum(step), initial=0))


def read_clip(path, *, units=None):
    """A clip from a UsdSkel (``.usda``, ``.usdc``, ``.usd``, ``.usdz``) or BVH (``.bvh``) file.

    ``units`` (metres per file unit, or ``"cm"``, ``"m"``, ``"mm"``) applies to BVH files,
    whose unit the file does not state (without it, :func:`humanoid.bvh.read_bvh` guesses and
    says so in ``clip.skeleton.meta["bvh_units_guess"]``); a USD file states its own
    (``metersPerUnit``), and passing ``units`` for one raises ``ValueError``.
    """
    p = os.fspath(path)
    ext = _ext(p, READERS, "read it")
    check_input(p, limit=MAX_BVH_BYTES if ext == ".bvh" else MAX_USD_BYTES)
    if ext == ".bvh":
        from .bvh import read_bvh

        return read_bvh(p, units="auto" if units is None else units)
    if units is not None:
        raise ValueError(f"{p}: units apply to BVH files; a USD file states its own unit (metersPerUnit)")
    from .usd import read_usd

    return read_usd(p)


def write_clip(path, clip, *, extras=(), **options) -> Path:
    """Write a clip, its format from the extension (:data:`WRITERS`), atomically.

    ``extras`` (:mod:`humanoid.extras`) go into a USD file; ``options`` are the writer's
    (:func:`humanoid.usd.write_usd`: ``skin``, ``up_axis``, ``meters_per_unit``, ...;
    :func:`humanoid.bvh.write_bvh`: ``order``, ``units``, ``precision``).
    """
    ext = _ext(path, WRITERS, "write it")
    if ext == ".bvh":
        from .bvh import write_bvh

        write_bvh(path, clip, **options)
        return Path(os.fspath(path))
    from .usd import write_usd

    return write_usd(path, clip, extras=extras, **options)
