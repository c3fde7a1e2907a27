"""Writing files atomically: to a temporary file beside the target, then a rename; several files
together; and interrupts that clean up.

A failure at any stage leaves no partial file, and an existing target untouched; the renamed
file keeps the target's permissions (or gets the umask's, for a new file). :class:`Outputs`
plans every file a command writes before any work (each path resolved and checked: its
folder exists and is writable, its name fits, it is not a folder or a device, it is none of
the command's inputs and no other output, also through links) and writes them all together:
each to its temporary file, renamed only when all succeeded.
"""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import tempfile
from pathlib import Path
from typing import Iterable, Iterator

from .errors import HumanoidError

__all__ = ["replacing", "Outputs", "OutputError", "Interrupted", "interrupts", "held"]

_TMP_ROOM = len(".tmp-") + 8  # mkstemp's prefix and random part, added to a name for its temporary file


class OutputError(HumanoidError):
    """An output path that cannot or must not be written; the message names it and why."""


class Interrupted(KeyboardInterrupt):
    """The process was told to stop (SIGINT, SIGTERM, SIGHUP): raised where it runs, so that
    every ``finally`` cleans up (temporary files go) before it exits."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
        self.written = False  # (set when it came while the outputs were being renamed: they all were)

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name


@contextlib.contextmanager
def replacing(path, *, suffix: str | None = None) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed over it when the block ends without an error.

    ``suffix`` is the temporary file's ending (the target's by default: some writers choose
    their format by it). On an exception the temporary file is removed and the error re-raised.

    Examples
    --------
    >>> import os, tempfile
    >>> target = os.path.join(tempfile.mkdtemp(), "out.txt")
    >>> with replacing(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> open(target).read()
    'done'
    """
    target = Path(os.fspath(path))
    with held():
        tmp = _temporary(target, suffix)
    try:
        yield tmp
        try:
            with held():
                _install(tmp, target)
        except Interrupted as exc:  # (it came while the file was renamed)
            exc.written = not tmp.exists()
            raise
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


_holding = {"depth": 0, "pending": []}  # (the interrupt handler's state: held signals wait here)


@contextlib.contextmanager
def held() -> Iterator[None]:
    """Inside the block the stop signals wait: a temporary file is made and recorded, or all
    outputs renamed, as one step; a signal that came meanwhile is raised as the block ends.

    (Blocking them with ``pthread_sigmask`` would not do: the process's other threads, numba's
    and the BLAS's, take the signal and Python runs its handler in the main thread anyway.
    :func:`interrupts`' handler keeps it instead while a block holds.)"""
    _holding["depth"] += 1
    try:
        yield
    finally:
        _holding["depth"] -= 1
    if _holding["depth"] == 0 and _holding["pending"]:
        signum = _holding["pending"][0]
        _holding["pending"].clear()
        raise Interrupted(signum)


def _temporary(target: Path, suffix: str | None) -> Path:
    """A new empty temporary file beside ``target`` (call it inside :func:`held`, with what
    records it for removal)."""
    fd, name = tempfile.mkstemp(
        prefix=f".{target.name}.tmp-", suffix=target.suffix if suffix is None else suffix, dir=target.parent
    )
    os.close(fd)
    return Path(name)


def _install(tmp: Path, target: Path) -> None:
    try:
        mode = os.stat(target).st_mode & 0o777
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    os.chmod(tmp, mode)
    os.replace(tmp, target)


def _umask() -> int:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    return 0o022


def _shown(path) -> str:
    s = os.fspath(path)
    return s if len(s) <= 120 else s[:56] + "…" + s[-56:]


class Outputs:
    """The files one command writes: planned before any work, written together.

    Parameters
    ----------
    inputs : iterable of path-like
        The command's input files: no output may be one of them.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> src = os.path.join(d, "in.json"); _ = open(src, "w").write("{}")
    >>> outs = Outputs([src])
    >>> motion = outs.add(os.path.join(d, "walk.usda"), "-o")
    >>> outs.add(src, "--report")
    Traceback (most recent call last):
    ...
    humanoid.atomic.OutputError: --report ...in.json is the input ...in.json: it would be overwritten
    >>> with outs.writing() as tmp:
    ...     _ = tmp[motion].write_text("#usda 1.0")
    >>> sorted(os.listdir(d))
    ['in.json', 'walk.usda']
    """

    def __init__(self, inputs: Iterable = ()):
        self._inputs = [(Path(os.fspath(p)), _real(p)) for p in inputs if p is not None]
        self._outputs: list[tuple[Path, str, str]] = []

    def add(self, path, what: str) -> Path:
        """Check and plan one output; ``what`` names it in messages (``"-o"``, ``"--report"``).
        Returns the path as given, for :meth:`writing`."""
        target = Path(os.fspath(path))
        shown = _shown(target)
        if not target.name or target.name in (".", ".."):
            raise OutputError(f"{what} {shown!r}: not a file name")
        parent = target.parent
        if not parent.is_dir():
            raise OutputError(f"{what} {shown}: the directory {_shown(parent)} does not exist")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputError(f"{what} {shown}: the directory {_shown(parent)} is not writable")
        name_max = _name_max(parent)
        size = len(os.fsencode(target.name)) + 1 + _TMP_ROOM + len(os.fsencode(target.suffix))
        if size > name_max:
            raise OutputError(f"{what} {shown}: the file name is {len(os.fsencode(target.name))} bytes; "
                              f"{name_max - 1 - _TMP_ROOM - len(os.fsencode(target.suffix))} at most here "
                              f"(the directory takes {name_max}, with room for the temporary file written first)")
        try:
            st = os.stat(target)
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise OutputError(f"{what} {shown}: {exc.strerror}") from None
        if st is not None and stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{what} {shown}: is a directory, not a file")
        if st is not None and not stat.S_ISREG(st.st_mode):
            raise OutputError(f"{what} {shown}: is not a regular file (a device or a pipe); write to a file")
        try:  # (the one sure test that a file can be made there: /proc, a read-only mount, a full quota)
            with held():
                os.unlink(_temporary(target, None))
        except OSError as exc:
            raise OutputError(f"{what} {shown}: a file cannot be made in {_shown(parent)} "
                              f"({exc.strerror or exc})") from None
        real = _real(target)
        for given, r in self._inputs:
            if r == real or (st is not None and _same(given, target)):
                raise OutputError(f"{what} {shown} is the input {_shown(given)}: it would be overwritten")
        for other, r, w in self._outputs:
            if r == real or (st is not None and _same(other, target)):
                raise OutputError(f"{what} {shown} and {w} {_shown(other)} are the same file")
        self._outputs.append((target, real, what))
        return target

    @contextlib.contextmanager
    def writing(self) -> Iterator[dict]:
        """A temporary path beside each planned output (``{output: temporary}``); when the block
        ends without an error they are all renamed over their outputs, else all removed. An
        error's message names the output, not its temporary file."""
        temps: dict[Path, Path] = {}
        try:
            try:
                with held():
                    for target, _, _ in self._outputs:
                        temps[target] = _temporary(target, None)
                yield _Temporaries(temps)
                try:
                    with held():  # (all renamed, or none)
                        for target in list(temps):
                            _install(temps[target], target)
                            del temps[target]
                except Interrupted as exc:  # (it came while they were renamed: they all were)
                    exc.written = not temps
                    raise
            except OSError as exc:  # the user's path in the message, not the hidden temporary one
                raise _named(exc, temps) from None
        finally:
            for tmp in temps.values():
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(tmp)


def _named(exc: OSError, temps: dict) -> OSError:
    """``exc`` with every temporary path in it (its file name, its text) replaced by its output's."""
    names = {str(tmp): str(target) for target, tmp in temps.items()}
    text = exc.strerror or str(exc)
    for tmp, target in names.items():
        text = text.replace(tmp, target)
    filename = names.get(str(exc.filename), exc.filename) if exc.filename is not None else None
    if filename is None and temps:
        filename = str(next(iter(temps)))
    return OSError(exc.errno, text, filename)


class _Temporaries(dict):
    """Temporary paths by output, looked up by any spelling of the output's path (str or Path)."""

    def __getitem__(self, key):
        return super().__getitem__(Path(os.fspath(key)))


def _real(path) -> str:
    return os.path.realpath(os.path.abspath(os.fspath(path)))


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


@contextlib.contextmanager
def interrupts(signals=_SIGNALS) -> Iterator[None]:
    """Inside the block, the given signals raise :class:`Interrupted` where the program runs
    (so temporary files are removed on the way out); the previous handlers come back after."""

    def handler(signum, frame):
        if _holding["depth"]:  # (inside a step that must not be cut: raised when it ends)
            _holding["pending"].append(signum)
            return
        raise Interrupted(signum)

    previous = {}
    for s in signals:
        with contextlib.suppress(ValueError, OSError):  # (not the main thread, or not settable)
            previous[s] = signal.signal(s, handler)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
