"""The ``humanoid`` command: a thin argparse layer over the library.

It holds no logic of its own. Every generator of the installed table (:mod:`humanoid.generator`)
is a sub-command whose options the generator declares; the command calls the same function
the Python API does (``humanoid.walk``, ``humanoid.grasp``), then the shared report and
writers. The other sub-commands read, inspect, convert, check, render and plot files. Bad
input exits with status 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

__all__ = ["main"]


# ---------------------------------------------------------------------- rigs
def _rig_show(args) -> int:
    import numpy as np

    import rigs

    skel = rigs.load(args.rig, height=args.height, mass=args.mass)
    world_rot, world_pos = skel.rest_pose()
    com = skel.center_of_mass(world_rot, world_pos)
    lengths = skel.segment_lengths()
    height = skel.meta.get("stature")
    if args.json:
        out = {
            "name": skel.name,
            "meta": skel.meta,
            "joints": [
                {"name": n, "path": path, "parent": None if p < 0 else skel.names[p], "segment_length_m": float(length),
                 "mass_kg": float(m), "rest_position_m": world_pos[j].tolist()}
                for j, (n, path, p, length, m) in enumerate(zip(skel.names, skel.joint_paths, skel.parents, lengths, skel.mass))
            ],
            "total_mass_kg": skel.total_mass,
            "center_of_mass_m": com.tolist(),
        }
        print(json.dumps(out, indent=2))
        return 0
    depth = np.zeros(skel.num_joints, dtype=int)
    for j in range(1, skel.num_joints):
        depth[j] = depth[skel.parents[j]] + 1
    title = f"rig {skel.name!r}: {skel.num_joints} joints"
    if height:
        title += f", stature {height:.3f} m"
    print(title + f", mass {skel.total_mass:.2f} kg")
    print(f"{'joint':<50} {'segment m':>10} {'mass kg':>9} {'rest position (x, y, z) m':>28}")
    for j, n in enumerate(skel.names):
        pos = "({:+.3f}, {:+.3f}, {:+.3f})".format(*world_pos[j])
        mass = f"{skel.mass[j]:.3f}" if skel.mass[j] > 0 else "-"
        print(f"{'  ' * depth[j] + n:<50} {lengths[j]:>10.3f} {mass:>9} {pos:>28}")
    frac = f" = {com[1] / height:.3f} of stature" if height else ""
    print(f"centre of mass at rest: ({com[0]:+.3f}, {com[1]:+.3f}, {com[2]:+.3f}) m, height {com[1]:.3f} m{frac}")
    return 0


def _rig_list(args) -> int:
    import rigs

    for name in rigs.available():
        print(name)
    return 0


# ---------------------------------------------------------------------- generators
class _Progress:
    """Stage messages on stderr (a bar when stderr is a terminal)."""

    def __init__(self, enabled: bool, stages: int):
        self.enabled, self.stages, self.done = enabled, stages, 0
        self.tty = sys.stderr.isatty()

    def __call__(self, label: str) -> None:
        self.done += 1
        if not self.enabled:
            return
        filled = int(24 * self.done / self.stages)
        end = "\r" if self.tty and self.done < self.stages else "\n"
        print(f"[{'#' * filled}{'-' * (24 - filled)}] {self.done}/{self.stages} {label:<32}", end=end, file=sys.stderr, flush=True)


def _inputs(args, names) -> list:
    """The input files among the parsed options ``names`` (a rig or an object given by name is none)."""
    import os

    return [v for v in (getattr(args, n, None) for n in names) if isinstance(v, str) and os.path.exists(v)]


def _outputs(inputs, *planned):
    """Check every output path before any work (humanoid.atomic.Outputs): ``(option, path)`` pairs."""
    from humanoid.atomic import Outputs

    outs = Outputs(inputs)
    for what, path in planned:
        if path is not None:
            outs.add(path, what)
    return outs


def _report_path(path, what: str = "--report"):
    if path is not None and not path.lower().endswith(".json"):
        raise ValueError(f"{what} {path!r}: a report is JSON; its name must end in .json")
    return path


def _generate(gen, kwargs_of, args) -> int:
    out = args.output or gen.default_output
    if not out.lower().endswith(gen.formats):
        raise ValueError(f"-o {out!r}: the extension must be {', '.join(gen.formats)}")
    if out.lower().endswith(".bvh") and (args.keys_only or args.debug):
        raise ValueError(f"-o {out!r}: a BVH file holds frames only; --keys-only and --debug write USD")
    outs = _outputs(_inputs(args, gen.input_options), ("-o", out), ("--report", _report_path(args.report)))
    progress = _Progress(not args.quiet, 3)
    result = gen.run(**kwargs_of(args))
    progress(f"{gen.name} generated")
    t0 = time.perf_counter()
    report = result.report()
    result.release()  # (the checks' posed clip is not written: its memory goes before the writer's)
    progress("checked")
    t1 = time.perf_counter()
    failed = not report.passed
    if not failed or args.keep_failed:
        options = {} if out.lower().endswith(".bvh") else {"skin": not args.no_skin}
        with outs.writing() as tmp:  # every output, or none
            result.write(tmp[out], keys_only=args.keys_only, debug=args.debug, **options)
            if args.report:
                tmp[args.report].write_text(report.to_json() + "\n")
    progress(f"written {out}" if not failed or args.keep_failed else "nothing written: the motion fails its checks")
    t2 = time.perf_counter()
    if not args.quiet:
        print(report.to_table())
        what = gen.describe(result) + ", " if gen.describe else ""
        where = f"-> {out}" if not failed or args.keep_failed else "(no file written; --keep-failed writes it)"
        print(f"{what}check {t1 - t0:.2f} s, write {t2 - t1:.2f} s {where}")
    if failed:
        print(f"humanoid: {gen.name} fails its checks: {', '.join(report.failures)}"
              + ("" if args.keep_failed else "; nothing written (--keep-failed writes it)"), file=sys.stderr)
        return 1
    return 0


def _output_arguments(p: argparse.ArgumentParser, gen) -> None:
    p.add_argument("-o", "--output", help=f"{' | '.join('OUT' + e for e in gen.formats)} (default {gen.default_output})")
    p.add_argument("--report", metavar="FILE.json", help="write the check report as JSON")
    p.add_argument("--keys-only", action="store_true",
                   help="USD: write only the interpolation keys, for editing in a DCC. USD slerps between samples "
                        "instead of squad, so between the keys the file plays a slightly different motion: planted "
                        "feet may move by a few millimetres")
    p.add_argument("--debug", action="store_true", help="USD: add debug geometry (footprints, CoM and ZMP paths, targets)")
    p.add_argument("--no-skin", action="store_true", help="USD: leave the skinned body mesh out")
    p.add_argument("--keep-failed", action="store_true",
                   help="write the motion and the report even when a check fails (exit status 1 all the same)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")


def _write_text_atomic(path: str, text: str) -> None:
    from humanoid.atomic import replacing

    with replacing(path) as tmp:
        tmp.write_text(text)


# ---------------------------------------------------------------------- files
def _convert(args) -> int:
    from humanoid.files import WRITERS, extension, read_clip, write_clip

    extension(args.output, WRITERS, "write it")
    outs = _outputs([args.input], ("the output", args.output))
    clip = read_clip(args.input, units=args.units)
    g = clip.skeleton.meta.get("gravity")  # (a USD file keeps the gravity its motion was made under)
    with outs.writing() as tmp:
        write_clip(tmp[args.output], clip, **({"gravity": g} if g is not None and extension(args.output) != ".bvh" else {}))
    guess = clip.skeleton.meta.get("bvh_units_guess")
    if guess:  # (after the work: a failure is the one line)
        print(f"humanoid: note: {args.input}: {guess}", file=sys.stderr)
    print(f"{args.input} -> {args.output}: {clip.skeleton.num_joints} joints, {clip.num_frames} frames at {clip.fps:g} fps")
    return 0


def _info(args) -> int:
    from humanoid.files import extension, read_clip

    if extension(args.file) == ".bvh":
        clip = read_clip(args.file, units=args.units)
        info = {"path": args.file, "format": "bvh", "joints": clip.skeleton.num_joints, "frames": clip.num_frames,
                "fps": clip.fps, "duration_s": clip.duration, "up_axis": "Y", "units": clip.skeleton.meta.get("bvh_units")}
        if clip.skeleton.meta.get("bvh_units_guess"):
            info["units_guess"] = clip.skeleton.meta["bvh_units_guess"]
    else:
        from humanoid.usd import usd_info

        info = usd_info(args.file)
    if args.json:
        print(json.dumps(info, indent=2, default=str))
    else:
        for k, v in info.items():
            if isinstance(v, (list, tuple)) and len(v) > 8:
                v = f"{len(v)} items: {', '.join(map(str, v[:6]))}, ..."
            print(f"{k:>16}: {v}")
    return 0


# ---------------------------------------------------------------------- seeing the motion: check, preview, plot
def _gravity_arg(text: str) -> float:
    """``--gravity``: m/s², as a file may say it (humanoid.limits.checked_gravity)."""
    from humanoid.limits import checked_gravity

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected m/s² (9.81 on Earth, 1.62 on the Moon), got {text!r}") from None
    try:
        return checked_gravity(value, "the gravity")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _units_arg(text: str):
    """``--units``: metres per file unit (a number) or cm / m / mm."""
    try:
        value = float(text)
    except ValueError:
        if text.lower() in ("cm", "m", "mm"):
            return text.lower()
        raise argparse.ArgumentTypeError(f"expected metres per file unit (e.g. 0.056444) or cm, m, mm; got {text!r}")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return value


def _frames_arg(text: str) -> slice:
    """``--frames A:B``: a Python slice of frame indices (either end may be left out)."""
    a, sep, b = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return slice(int(a) if a.strip() else None, int(b) if b.strip() else None)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected A:B (e.g. 1: to drop frame 0), got {text!r}") from None


def _size_arg(text: str) -> tuple[int, int]:
    w, sep, h = text.lower().partition("x")
    try:
        if not sep:
            raise ValueError
        return int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels (e.g. 640x480), got {text!r}") from None


def _surveyed(args, *, strict: bool = True, check=None):
    """Read the file with --names / --units / --frames and measure it (humanoid.survey); ``check``
    sees the clip first (what depends on it is checked before the work)."""
    from humanoid.balance import G
    from humanoid.files import read_clip
    from humanoid.survey import read_name_map, survey

    names, units = read_name_map(args.names) if args.names else ({}, None)
    if args.units is not None:
        units = args.units
    clip = read_clip(args.file, units=units)
    if args.frames is not None:
        try:
            clip = clip[args.frames]
        except IndexError:
            raise ValueError(f"--frames: no frames selected from the {clip.num_frames} frames of {args.file}") from None
    if check is not None:
        check(clip)
    g = args.gravity if args.gravity is not None else clip.skeleton.meta.get("gravity", G)
    return clip, survey(clip, names or None, body_mass=args.mass, strict=strict, g=g)


class _FrameBar:
    """A progress bar on stderr: redrawn in place on a terminal, a line per tenth otherwise."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.shown = -1

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 1:
            return
        tenth = 10 * done // total
        if not self.tty and tenth == self.shown:
            return
        self.shown = tenth
        filled = 24 * done // total
        end = "\n" if done == total or not self.tty else "\r"
        print(f"[{'#' * filled}{'-' * (24 - filled)}] {done}/{total} frames", end=end, file=sys.stderr, flush=True)


def _check_file(args) -> int:
    outs = _outputs([args.file, args.names], ("--json", _report_path(args.json, "--json")))
    _, sv = _surveyed(args)
    if args.json:
        with outs.writing() as tmp:
            tmp[args.json].write_text(json.dumps(sv.to_dict(), indent=2, allow_nan=False, ensure_ascii=False) + "\n")
    if not args.quiet:
        print("\n".join(sv.summary()))
        print()
        print(sv.report.to_table())
    return 0 if sv.report.passed else 1


def _preview(args) -> int:
    import math

    from humanoid import render

    render.check_output(args.output)
    _outputs([args.file, args.names], ("-o", args.output))  # (checked; render writes it atomically itself)
    frames = None if args.frame is None else [args.frame]
    # (the frames, size and rate checked before the survey: a bad request fails at once)
    planned = lambda clip: render.plan(clip, args.output, frames=frames, size=args.size, fps=args.fps)  # noqa: E731
    _, sv = _surveyed(args, strict=False, check=planned)  # without feet: the motion alone, no overlays to draw
    body = render.body_for(args.file, sv.clip, "skeleton" if args.skeleton else args.body)
    angle = lambda deg: None if deg is None else math.radians(deg)  # noqa: E731
    out = render.render(sv, args.output, frames=frames, size=args.size, fps=args.fps, body=body,
                        overlays=not args.no_overlays, progress=_FrameBar(not args.quiet), view=args.view,
                        azimuth=angle(args.azimuth), elevation=angle(args.elevation),
                        objects=render.file_objects(args.file, sv.clip))
    if not args.quiet:
        what = body.source if body is not None else "skeleton (tubes and spheres)"
        print(f"{out}: {args.size[0]}x{args.size[1]}, {args.view} view, body: {what}")
    return 0


def _plot(args) -> int:
    from humanoid.plots import plot_gait

    if args.against is not None:
        return _plot_against(args)
    _outputs([args.file, args.names], ("-o", args.output))  # (checked; plot_gait writes it atomically itself)
    _, sv = _surveyed(args, strict=False)
    out = plot_gait(sv, args.output)
    if not args.quiet:
        print(out)
    return 0


def _read_fitting(path: str, names: dict, units, args_units, frames):
    """A file's clip, and the name map if its joint names are this file's (else None); the map's
    units (or --units) read a BVH file it fits, --units one it does not."""
    from humanoid.files import extension, read_clip

    bvh = extension(path) == ".bvh"
    clip = read_clip(path, units=args_units if bvh else None)
    have = set(clip.skeleton.names) | {s.name for s in clip.skeleton.sites}
    fits = bool(names) and all(v in have for v in names.values())
    if fits and bvh and args_units is None and units is not None:
        clip = read_clip(path, units=units)
    if frames is not None:
        clip = clip[frames]
    return clip, (names if fits else None)


def _plot_against(args) -> int:
    """``plot FILE --against REF``: the mean cycles side by side, the RMS per joint printed."""
    import math

    from humanoid.cycle import clip_cycle, rms_against
    from humanoid.plots import CYCLE_PANELS, plot_cycle
    from humanoid.survey import read_name_map

    _outputs([args.file, args.names, args.against], ("-o", args.output))
    names, units = read_name_map(args.names) if args.names else ({}, None)
    clip, fmap = _read_fitting(args.file, names, units, args.units, args.frames)
    ref_clip, rmap = _read_fitting(args.against, names, units, None, None)
    if names and fmap is None and rmap is None:
        raise ValueError(f"--names {args.names}: its joint names are neither {args.file}'s nor {args.against}'s")
    cyc = clip_cycle(clip, fmap)
    ref = clip_cycle(ref_clip, rmap)
    for who, c, p in ((args.file, cyc, args.file), (args.against, ref, args.against)):
        if not c.count("knee"):
            raise ValueError(f"{p}: no complete gait cycle found ({c.events.method} events)")
    import os

    labels = (os.path.basename(args.file), os.path.basename(args.against))
    out = plot_cycle(cyc, args.output, reference=ref, labels=labels)
    if not args.quiet:
        rms = rms_against(cyc, ref, names=[n for n, _ in CYCLE_PANELS])
        for name, r in rms.items():
            print(f"{name} RMS {math.degrees(r):.2f} deg ({cyc.count(name)} cycles against {ref.count(name)})")
        print(out)
    return 0


# ---------------------------------------------------------------------- the parser
class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (its own prints the usage block first), exit status 2."""

    def error(self, message: str):
        from humanoid.limits import shown

        print(f"humanoid: error: {self.prog}: {shown(message) if len(message) > 200 else message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    from humanoid import generator

    p = _Parser(prog="humanoid", description="Balanced human motion from footprints, as UsdSkel.")
    sub = p.add_subparsers(dest="command", required=True)

    rig = sub.add_parser("rig", help="inspect the built-in skeletons")
    rig_sub = rig.add_subparsers(dest="rig_command", required=True)
    show = rig_sub.add_parser("show", help="print a rig's joint tree, segment lengths, masses and centre of mass")
    show.add_argument("rig", nargs="?", default="default", help="a built-in rig name or a rig file (default: default)")
    show.add_argument("--height", type=float, default=None, help="stature in metres")
    show.add_argument("--mass", type=float, default=None, help="body mass in kg")
    show.add_argument("--json", action="store_true", help="print JSON instead of a table")
    show.set_defaults(func=_rig_show)
    lst = rig_sub.add_parser("list", help="list the built-in rigs")
    lst.set_defaults(func=_rig_list)

    for name in generator.available():  # every generator of the table: its own options, shared outputs
        gen = generator.get(name)
        g = sub.add_parser(name, help=gen.summary, description=gen.summary)
        kwargs_of = gen.add_arguments(g)
        _output_arguments(g, gen)
        g.set_defaults(func=lambda args, gen=gen, kwargs_of=kwargs_of: _generate(gen, kwargs_of, args))

    conv = sub.add_parser("convert", help="convert between .usda, .usdc and .bvh")
    conv.add_argument("input")
    conv.add_argument("output")
    conv.add_argument("--units", type=_units_arg, help="BVH input: metres per file unit (0.056444 for CMU) or cm, m, mm "
                      "(BVH does not say; without this the unit is guessed, and the guess is printed)")
    conv.set_defaults(func=_convert)

    info = sub.add_parser("info", help="joints, frames, frame rate, duration, up axis and units of a file")
    info.add_argument("file")
    info.add_argument("--units", type=_units_arg, help="BVH: metres per file unit or cm, m, mm")
    info.add_argument("--json", action="store_true")
    info.set_defaults(func=_info)

    # any UsdSkel or BVH file: humanoid.survey finds the body by name and measures it
    seen = argparse.ArgumentParser(add_help=False)
    seen.add_argument("file", help="a UsdSkel (.usda, .usdc, .usd, .usdz) or .bvh file, ours or not")
    seen.add_argument("--names", metavar="MAP.json", help='role -> joint name map, e.g. {"l_hip": "LeftUpLeg", ...} '
                      '(see humanoid/survey.py; generators/examples/cmu_names.json)')
    seen.add_argument("--units", type=_units_arg, help="BVH: metres per file unit (0.056444 for CMU) or cm, m, mm")
    seen.add_argument("--frames", type=_frames_arg, metavar="A:B", help="only these frames (a slice, e.g. 1:)")
    seen.add_argument("--mass", type=float, default=70.0, help="body mass in kg for derived segment masses (70)")
    seen.add_argument("--gravity", type=_gravity_arg, metavar="G", help="m/s² the motion was made under (default: what "
                      "the file says, as humanoid writes it in a USD layer, else 9.81)")
    seen.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")

    chk = sub.add_parser("check", parents=[seen], help="the contact, balance and gait report of a file "
                         "(exit 0: all pass, 1: a check fails, 2: bad input)")
    chk.add_argument("--json", metavar="OUT.json", help="also write the report as JSON")
    chk.set_defaults(func=_check_file)

    prev = sub.add_parser("preview", parents=[seen], help="render the motion off screen to .png, .gif or .mp4")
    prev.add_argument("-o", "--output", required=True, help="OUT.png | OUT.gif | OUT.mp4")
    prev.add_argument("--frame", type=int, help="render only this frame (a .png shows the middle one by default)")
    prev.add_argument("--size", type=_size_arg, default=(640, 480), metavar="WxH", help="pixels (640x480)")
    prev.add_argument("--fps", type=float, help="frame rate of a .gif or .mp4 (25)")
    prev.add_argument("--view", choices=("follow", "side", "front", "top"), default="follow",
                      help="the camera, following the character: from its front left (follow, the default), its left "
                           "side, the front, or above")
    prev.add_argument("--azimuth", type=float, metavar="DEG", help="camera azimuth from the walking direction towards "
                      "the character's left (90: its left side), overriding the view's")
    prev.add_argument("--elevation", type=float, metavar="DEG", help="camera elevation above the horizon, overriding the view's")
    prev.add_argument("--body", choices=("auto", "file", "generated", "skeleton"), default="auto",
                      help="the file's skinned mesh, humanoid's generated body, or the skeleton (auto: the file's "
                      "mesh, else the generated body for an H-Anim skeleton, else the skeleton)")
    prev.add_argument("--skeleton", action="store_true", help="draw the skeleton as tubes and spheres")
    prev.add_argument("--no-overlays", action="store_true", help="leave out footprints, CoM, ZMP and support polygon")
    prev.set_defaults(func=_preview)

    plt = sub.add_parser("plot", parents=[seen], help="gait plots: joint angles over the cycle, CoM/ZMP top view")
    plt.add_argument("-o", "--output", required=True, help="OUT.png | OUT.pdf | OUT.svg")
    plt.add_argument("--against", metavar="REF.bvh|REF.usd", help="plot the file's mean gait cycle beside this "
                     "reference capture's and the normal bands, printing the RMS per joint (humanoid/cycle.py); "
                     "--names applies to whichever of the two files has its joint names")
    plt.set_defaults(func=_plot)
    return p


def _one_line(exc: BaseException) -> str:
    """An error as the one line the command prints: the culprit's path and what went wrong."""
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        text = f"{exc.filename}: {exc.strerror}"
    elif isinstance(exc, MemoryError):
        text = "out of memory" + (f" ({exc})" if str(exc) else "")
    elif isinstance(exc, RecursionError):
        text = "the input nests too deeply to read"
    elif isinstance(exc, ArithmeticError) and not isinstance(exc, ValueError):
        text = f"a numeric failure ({type(exc).__name__}: {exc}); the input is probably out of range"
    else:
        text = str(exc) or type(exc).__name__
    text = " ".join(text.split())  # one line
    # (echoed values are cut where a message is made; this bounds what is left: the culprit first)
    return text if len(text) <= 1000 else text[:1000] + f"… ({len(text)} characters)"


class _Warnings(list):
    """Warnings held until the command ends: printed one line each when it succeeds (or a check
    fails), dropped when it fails with an error, whose one line says what went wrong."""

    def show(self, message, category, filename, lineno, file=None, line=None):
        text = f"humanoid: warning: {' '.join(str(message).split())}"
        if text not in self:  # (a file read twice warns twice)
            self.append(text)

    def flush(self) -> None:
        for text in self:
            print(text, file=sys.stderr)
        self.clear()


def main(argv: list[str] | None = None) -> int:
    import warnings

    import numpy as np

    from humanoid import compiled
    from humanoid.atomic import Interrupted, interrupts
    from humanoid.errors import HumanoidError

    compiled.set_notice(lambda msg: print(f"humanoid: {msg}", file=sys.stderr, flush=True))
    held = _Warnings()
    with interrupts(), warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.showwarning = held.show  # one line each, no source lines
        try:
            try:
                args = _parser().parse_args(argv)
            except SystemExit as exc:  # (--help, --version, or the parser's one-line error: a status, not an exit)
                return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
            status = int(args.func(args) or 0)
            held.flush()
            return status
        except Interrupted as exc:
            done = "; the outputs were written before it" if exc.written else "; nothing was written"
            print(f"humanoid: interrupted ({exc.name}){done}", file=sys.stderr)
            return 128 + exc.signum
        except (HumanoidError, ValueError, TypeError, OSError, MemoryError, RecursionError, ArithmeticError) as exc:
            print(f"humanoid: error: {_one_line(exc)}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    sys.exit(main())
