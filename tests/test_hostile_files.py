"""Hostile input to the file commands (check, info, convert, preview, plot), through ``main``.

Every case is bad input, so each must end the same way (:func:`refused`): exit status 2, one
line on stderr, ``humanoid: error: ...`` naming the culprit (the file, the joint, the field)
and, where a limit is the reason, the limit; no file written, and the input as it was. The
files are built here, each as small as the case allows.
"""

from __future__ import annotations

import math
import os
import re
import stat
import tracemalloc
from pathlib import Path

import pytest

from generators.cli import main
from humanoid import limits
from humanoid.limits import Limit
from synthetic import synthetic_walk

CMDS = ("check", "info", "convert", "preview", "plot")


@pytest.fixture(autouse=True)
def _here(tmp_path, monkeypatch):
    """Every case in its own folder, its messages with short names; numpy's kernels (numba's
    one-line compile notice is about the machine's cache, not the input, and would be a
    second line on a cold machine)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("HUMANOID_KERNELS", "numpy")


def argv(cmd: str, path: str) -> list[str]:
    """The command reading ``path`` and writing (where it writes) into the folder."""
    return {"check": ["check", path, "-q", "--json", "out.json"], "info": ["info", path],
            "convert": ["convert", path, "out.usda"], "preview": ["preview", path, "-o", "out.png", "-q"],
            "plot": ["plot", path, "-o", "out.png", "-q"]}[cmd]


def _tree(folder: Path) -> dict:
    """Every entry under ``folder`` and its content (a file's bytes, else its kind)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st = os.lstat(p)
        out[str(p.relative_to(folder))] = p.read_bytes() if stat.S_ISREG(st.st_mode) else stat.S_IFMT(st.st_mode)
    return out


def refused(capfd, args, *names) -> str:
    """Run the command; assert it refuses the input as the rules say, and that its one line
    contains every one of ``names``. Returns the line."""
    folder = Path.cwd()
    capfd.readouterr()
    before = _tree(folder)
    try:
        status = main(list(args))
    except SystemExit as exc:  # (argparse's: the command exits with it)
        status = exc.code
    out, err = capfd.readouterr()
    lines = err.splitlines()
    assert status == 2, (status, err)
    assert len(lines) == 1, err
    assert lines[0].startswith("humanoid: error: "), lines[0]
    for n in names:
        assert n in lines[0], (n, lines[0])
    assert _tree(folder) == before  # nothing written, nothing changed (temporaries gone too)
    return lines[0]


# ---------------------------------------------------------------------- the files
def bvh(joints=2, *, chain=True, frames=2, frame_time="0.0333333", rows=None, head=None) -> str:
    """A BVH file: ``joints`` joints in a chain (or all children of the root), a 1 file unit
    offset each; ``frames`` rows of zeros unless ``rows`` are given; ``head`` the Frames count."""
    lines = ["HIERARCHY", "ROOT j0", "{", "OFFSET 0 0 0", "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]
    site = ["End Site", "{", "OFFSET 0 1 0", "}"]
    if chain:
        for k in range(1, joints):
            lines += [f"JOINT j{k}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
        lines += site + ["}"] * joints
    else:
        for k in range(1, joints):
            lines += [f"JOINT j{k}", "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation", *site, "}"]
        lines += ["}"]
    channels = 6 + 3 * (joints - 1)
    rows = [" ".join(["0"] * channels)] * frames if rows is None else rows
    lines += ["MOTION", f"Frames: {frames if head is None else head}", f"Frame Time: {frame_time}", *rows]
    return "\n".join(lines) + "\n"


def usda(joints=("r", "r/a"), *, codes=(0, 1), header="", root_t="(0, 1, 0)", anim=True, samples=True,
         skel_extra="", body="", rest=None) -> str:
    """A UsdSkel file: a SkelRoot, a Skeleton of ``joints`` and, with ``anim``, its bound
    SkelAnimation with every channel at ``codes`` (or as default values, ``samples=False``)."""
    n = len(joints)
    ident = rest or "( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0.1, 0, 1) )"
    toks = ", ".join(f'"{j}"' for j in joints)

    def channel(kind, name, first, other):
        value = "[" + ", ".join([first] + [other] * (n - 1)) + "]"
        if not samples:
            return f"            {kind}[] {name} = {value}\n"
        rows = "".join(f"                {c}: {value},\n" for c in codes)
        return f"            {kind}[] {name}.timeSamples = {{\n{rows}            }}\n"

    animation = ("        def SkelAnimation \"Anim\"\n        {\n"
                 f"            uniform token[] joints = [{toks}]\n"
                 + channel("float3", "translations", root_t, "(0, 0.1, 0)")
                 + channel("quatf", "rotations", "(1, 0, 0, 0)", "(1, 0, 0, 0)")
                 + channel("half3", "scales", "(1, 1, 1)", "(1, 1, 1)") + "        }\n") if anim else ""
    source = "        rel skel:animationSource = </Root/Skel/Anim>\n" if anim else ""
    return (f"#usda 1.0\n(\n    metersPerUnit = 1\n    timeCodesPerSecond = 24\n    upAxis = \"Y\"\n{header})\n\n"
            "def SkelRoot \"Root\" (\n    prepend apiSchemas = [\"SkelBindingAPI\"]\n)\n{\n"
            "    rel skel:skeleton = </Root/Skel>\n"
            "    def Skeleton \"Skel\" (\n        prepend apiSchemas = [\"SkelBindingAPI\"]\n    )\n    {\n"
            f"        uniform token[] joints = [{toks}]\n"
            f"        uniform matrix4d[] restTransforms = [{', '.join([ident] * n)}]\n"
            f"        uniform matrix4d[] bindTransforms = [{', '.join([ident] * n)}]\n"
            f"{source}{skel_extra}{animation}    }}\n{body}}}\n")


def with_header(text: str, key: str, value: str) -> str:
    return re.sub(rf"^    {key} = .*$", f"    {key} = {value}", text, count=1, flags=re.M)


def line_of(text: str, start: str) -> str:
    """``"line N"``: the first line of ``text`` that starts with ``start``."""
    return f"line {next(i + 1 for i, ln in enumerate(text.splitlines()) if ln.startswith(start))}"


def chain_paths(n: int) -> list[str]:
    return ["/".join(f"j{k}" for k in range(i + 1)) for i in range(n)]


@pytest.fixture(scope="module")
def walk_files(tmp_path_factory):
    """The synthetic walk (tests/synthetic.py: a biped whose feet and steps check finds) as
    UsdSkel and BVH text: (usda, bvh)."""
    from humanoid.bvh import write_bvh
    from humanoid.usd import write_usd

    folder = tmp_path_factory.mktemp("walk")
    _, clip, _, _ = synthetic_walk(cycles=2)
    write_usd(folder / "walk.usda", clip, skin=False)
    write_bvh(folder / "walk.bvh", clip, units="cm")
    return (folder / "walk.usda").read_text(), (folder / "walk.bvh").read_text()


# ---------------------------------------------------------------------- 1. BVH hierarchies, frames, rates
@pytest.mark.parametrize("cmd", CMDS)
def test_bvh_3000_joint_chain_stops_at_the_depth_limit(capfd, cmd):
    Path("chain.bvh").write_text(bvh(3000))
    line = refused(capfd, argv(cmd, "chain.bvh"), "chain.bvh, line", "the depth of joint 'j128' is 129",
                   f"the limit is {int(limits.MAX_DEPTH)}")
    # checked while parsing: the line named is the joint's own, not the end of the file
    assert int(line.split("line ")[1].split(":")[0]) == bvh(3000).splitlines().index("JOINT j128") + 1


@pytest.mark.parametrize("cmd", CMDS)
def test_bvh_3000_joint_wide_hierarchy_stops_at_the_joint_limit(capfd, cmd):
    Path("wide.bvh").write_text(bvh(3000, chain=False))
    line = refused(capfd, argv(cmd, "wide.bvh"), "wide.bvh, line", "the number of joints is 1025",
                   f"the limit is {int(limits.MAX_JOINTS)}")
    assert int(line.split("line ")[1].split(":")[0]) == bvh(3000, chain=False).splitlines().index("JOINT j1024") + 1


def test_bvh_depth_and_width_at_the_limits_are_read(tmp_path):
    from humanoid.bvh import read_bvh

    Path("deep.bvh").write_text(bvh(int(limits.MAX_DEPTH)))
    Path("wide.bvh").write_text(bvh(int(limits.MAX_JOINTS), chain=False))
    assert read_bvh("deep.bvh", units="m").skeleton.num_joints == int(limits.MAX_DEPTH)
    assert read_bvh("wide.bvh", units="m").skeleton.num_joints == int(limits.MAX_JOINTS)


@pytest.mark.parametrize("cmd", ("check", "convert"))
def test_bvh_frames_times_joints_beyond_the_cap_before_any_frame_is_read(capfd, cmd):
    Path("f.bvh").write_text(bvh(3, head=1_000_000_000))
    refused(capfd, argv(cmd, "f.bvh"), "f.bvh, line", "'Frames: 1000000000' × 3 joints",
            f"the limit is {int(limits.MAX_CLIP_SAMPLES)}")


def test_a_frames_count_the_lines_do_not_have_is_not_allocated(capfd):
    """Within the cap, a claim of 5 million frames with 2 lines: an error naming both counts,
    and memory for what the file holds (the claim would be 5e6 × 9 × 8 bytes = 360 MB)."""
    Path("f.bvh").write_text(bvh(2, head=5_000_000))
    tracemalloc.start()
    try:
        line = refused(capfd, argv("convert", "f.bvh"), "'Frames: 5000000' but the file has only 2 frame lines")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "f.bvh, line" in line
    assert peak < 5_000_000 * 9 * 8 / 10


@pytest.mark.parametrize("head,message", [(1, "more frame lines than 'Frames: 1'"),
                                          (3, "'Frames: 3' but the file has only 2 frame lines")])
def test_a_frames_count_that_disagrees_with_the_lines(capfd, head, message):
    Path("f.bvh").write_text(bvh(2, head=head))
    refused(capfd, argv("info", "f.bvh"), "f.bvh, line", message)


@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("frame_time,names", [
    ("1e-300", ("the frame rate (1 / Frame Time 1e-300) is 1e+300", f"the limit is {int(limits.MAX_FPS)}")),
    ("1e300", ("the Frame Time (seconds) is 1e+300", "the limit is 1 ")),
    ("0.00001", ("the frame rate (1 / Frame Time 0.00001) is 100000", f"the limit is {int(limits.MAX_FPS)}")),
    ("0", ("frame time must be a positive number of seconds, got '0'",)),
    ("-0.01", ("frame time must be a positive number of seconds, got '-0.01'",)),
    ("nan", ("frame time must be a positive number of seconds, got 'nan'",)),
    ("inf", ("frame time must be a positive number of seconds, got 'inf'",)),
])
def test_bvh_frame_time_gives_a_sane_frame_rate(capfd, cmd, frame_time, names):
    """1e-300 and 1e300 s per frame once converted to USD at 1e300 and 1e-300 fps."""
    Path("f.bvh").write_text(text := bvh(2, frame_time=frame_time))
    refused(capfd, argv(cmd, "f.bvh"), f"f.bvh, {line_of(text, 'Frame Time')}: ", *names)


def test_the_frame_rate_envelope_holds_real_captures():
    from humanoid.bvh import read_bvh

    for fps in (1, 24, 30, 120, 480, 10_000):
        Path("f.bvh").write_text(bvh(2, frame_time=repr(1.0 / fps)))
        assert read_bvh("f.bvh", units="m").fps == pytest.approx(fps)


@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "NaN"])
def test_bvh_non_finite_channel_names_the_frame_and_channel(capfd, cmd, value):
    rows = ["0 0 0 0 0 0 0 0 0", f"0 0 0 0 0 0 0 {value} 0", "0 0 0 0 0 0 0 0 0"]
    Path("f.bvh").write_text(text := bvh(2, frames=3, rows=rows))
    refused(capfd, argv(cmd, "f.bvh"), f"f.bvh, {line_of(text, rows[1])}: ", f"non-finite value '{value}' in frame 1, channel 7 (j1 Xrotation)")


@pytest.mark.parametrize("row,names", [
    ("1e30 0 0 0 0 0 0 0 0", ("frame 1, channel 0 (j0 Xposition", "(metres", "is 1e+30", "the limit is 1000000")),
    ("0 0 0 0 0 0 0 1e300 0", ("frame 1, channel 7 (j1 Xrotation, degrees)", "is 1e+300", "the limit is 1000000000")),
])
def test_bvh_absurd_channel_values_name_the_frame_and_channel(capfd, row, names):
    Path("f.bvh").write_text(text := bvh(2, frames=3, rows=["0 0 0 0 0 0 0 0 0", row, "0 0 0 0 0 0 0 0 0"]))
    refused(capfd, argv("check", "f.bvh") + ["--units", "m"], f"f.bvh, {line_of(text, row)}: ", *names)


def test_bvh_absurd_offset_names_the_joint(capfd):
    Path("f.bvh").write_text(text := bvh(2).replace("JOINT j1\n{\nOFFSET 0 1 0", "JOINT j1\n{\nOFFSET 0 1e30 0"))
    refused(capfd, argv("convert", "f.bvh") + ["--units", "m"], f"f.bvh, {line_of(text, 'JOINT j1')}: ", "the OFFSET of joint 'j1'", "is 1e+30",
            "the limit is 1000000")


# ---------------------------------------------------------------------- 2. USD read by the file commands
@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("value,names", [
    ("0", ("metersPerUnit is 0; it must be a positive number of metres",)),
    ("-1", ("metersPerUnit is -1; it must be a positive number of metres",)),
    ("nan", ("metersPerUnit is nan; it must be a positive number of metres",)),
    ("inf", ("metersPerUnit is inf; it must be a positive number of metres",)),
    ("1e300", ("metersPerUnit is 1e+300; the limit is 1000",)),
    ("1e-300", ("1 / metersPerUnit 1e-300 (units per metre) is 1e+300; the limit is 1000000",)),
])
def test_usd_meters_per_unit_must_be_a_length(capfd, cmd, value, names):
    Path("m.usda").write_text(with_header(usda(), "metersPerUnit", value))
    refused(capfd, argv(cmd, "m.usda"), "m.usda: ", *names)


@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("value,names", [
    ("0", ("timeCodesPerSecond is 0; it must be a positive number",)),
    ("-24", ("timeCodesPerSecond is -24; it must be a positive number",)),
    ("nan", ("timeCodesPerSecond is nan; it must be a positive number",)),
    ("1e300", ("timeCodesPerSecond is 1e+300; the limit is 10000",)),
    ("1e-300", ("1 / timeCodesPerSecond 1e-300, seconds) is 1e+300; the limit is 1 ",)),
])
def test_usd_time_codes_per_second_must_be_a_frame_rate(capfd, cmd, value, names):
    Path("m.usda").write_text(with_header(usda(), "timeCodesPerSecond", value))
    refused(capfd, argv(cmd, "m.usda"), "m.usda: ", *names)


@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("codes,names", [
    ((0, 1e300), ("its duration (time codes 0 to 1e+300, seconds) is 4.16667e+298", "the limit is 10800")),
    ((1e15, 1e15 + 1), ("the time of its first sample (time code 1e+15, seconds) is 4.16667e+13", "the limit is 10800")),
])
def test_usd_absurd_time_codes(capfd, cmd, codes, names):
    Path("t.usda").write_text(usda(codes=codes))
    refused(capfd, argv(cmd, "t.usda"), "t.usda: animation /Root/Skel/Anim: ", *names)


@pytest.mark.parametrize("cmd", ("check", "convert", "preview", "plot"))
def test_usd_without_an_animation_is_refused(capfd, cmd):
    """Not read as frames of the rest pose (check read 216 of them where info said 1): there is no motion."""
    Path("s.usda").write_text(usda(anim=False, header="    startTimeCode = 0\n    endTimeCode = 1e12\n"))
    refused(capfd, argv(cmd, "s.usda"), "s.usda: Skeleton /Root/Skel has no animation (no SkelAnimation bound to /Root/Skel")


def test_info_says_a_file_has_no_animation(capfd):
    Path("s.usda").write_text(usda(anim=False, header="    startTimeCode = 0\n    endTimeCode = 215\n"))
    assert main(["info", "s.usda"]) == 0
    out, err = capfd.readouterr()
    assert err == ""
    fields = dict(re.match(r"\s*(\S+): (.*)", ln).groups() for ln in out.splitlines())
    assert fields["animation"] == "None" and fields["frames"] == "0" and fields["duration"] == "0.0"
    assert "no animation" in fields["note"]


def test_a_bound_source_that_is_no_animation_is_named(capfd):
    Path("s.usda").write_text(usda(anim=False, skel_extra="        rel skel:animationSource = </Root>\n"))
    # (usd-core warns about the relationship too: its warning must not be a second line)
    refused(capfd, argv("check", "s.usda"), "s.usda: Skeleton /Root/Skel has no animation: its skel:animationSource "
            "</Root> is a SkelRoot, not a SkelAnimation")


@pytest.mark.parametrize("samples", [True, False])
def test_info_and_the_reader_agree_on_the_frames(samples):
    from humanoid.usd import read_usd, usd_info

    Path("s.usda").write_text(usda(codes=(3, 4, 5, 9), samples=samples, header="    startTimeCode = 0\n    endTimeCode = 215\n"))
    clip, info = read_usd("s.usda"), usd_info("s.usda")
    assert clip.num_frames == info["frames"] == (4 if samples else 1)
    assert clip.times[0] * 24 == info["start_time_code"] and clip.times[-1] * 24 == info["end_time_code"]
    assert clip.duration == pytest.approx(info["duration"])


def test_usd_frames_times_joints_cap_is_checked_before_the_frames_are_read(capfd, monkeypatch):
    """(With a cap of 7 samples: a file beyond the real one is gigabytes.)"""
    from humanoid import usd

    monkeypatch.setattr(usd, "MAX_CLIP_SAMPLES", Limit(7, "a test's"))
    calls = []
    monkeypatch.setattr(usd, "_read_animation", lambda *a: calls.append(a))
    Path("s.usda").write_text(usda(codes=(0, 1, 2, 3)))
    refused(capfd, argv("check", "s.usda"), "s.usda: animation /Root/Skel/Anim: 4 frames × 2 joints is 8; the limit is 7")
    assert not calls


@pytest.mark.parametrize("cmd", ("check", "convert", "preview"))
@pytest.mark.parametrize("joints,names", [
    (chain_paths(3000), ("the number of joints is 3000", "the limit is 1024")),
    (chain_paths(200), ("the depth of joint 'j199' is 200", "the limit is 128")),
    (["r"] + [f"r/j{k}" for k in range(1, 3000)], ("the number of joints is 3000", "the limit is 1024")),
])
def test_usd_joint_count_and_depth(capfd, cmd, joints, names):
    Path("j.usda").write_text(usda(joints))
    refused(capfd, argv(cmd, "j.usda"), "j.usda: Skeleton /Root/Skel: ", *names)


# ---------------------------------------------------------------------- 3. absurd and non-finite values in USD
def test_a_translation_of_1e30_names_the_joint_and_time_code(capfd, walk_files):
    """The walk is measured (exit 0 or 1: its checks); one root translation of 1e30 m made check
    die in the gait figures (ZeroDivisionError): now the reader refuses it."""
    text = walk_files[0]
    Path("walk.usda").write_text(text)
    assert main(["check", "walk.usda", "-q"]) in (0, 1)
    assert capfd.readouterr().err == ""
    Path("walk.usda").write_text(_set_root_translation(text, 30, "1e30"))
    refused(capfd, argv("check", "walk.usda"), "walk.usda: animation /Humanoid/Skeleton/Animation: the translation of "
            "joint 'humanoid_root' at time code 30 (metres) is 1e+30; the limit is 1000000")


def test_a_far_but_finite_translation_is_measured_without_nan(capfd, walk_files):
    """Within the limit a teleporting frame is a motion the checks measure, and fail (exit 1:
    the feet leave their contacts at that frame), with no NaN in the report."""
    import json

    Path("walk.usda").write_text(_set_root_translation(walk_files[0], 30, "1e5"))
    assert main(["check", "walk.usda", "-q", "--json", "r.json"]) == 1
    assert capfd.readouterr().err == ""
    report = json.loads(Path("r.json").read_text(), parse_constant=lambda c: pytest.fail(f"{c} in the report"))
    assert report["passed"] is False and any(f.startswith("contact.drift") for f in report["failures"])


def _set_root_translation(text: str, code: int, x: str) -> str:
    head, sep, rest = text.partition("float3[] translations.timeSamples = {")
    rest = re.sub(rf"(\n\s*{code}: \[\()[^,]+,", lambda m: m.group(1) + x + ",", rest, count=1)
    assert x in rest
    return head + sep + rest


@pytest.mark.parametrize("cmd", ("check", "convert", "preview", "plot"))
@pytest.mark.parametrize("attr,value,names", [
    ("translations", "nan", ("translations at time code 1: joint 'r' is not finite",)),
    ("translations", "inf", ("translations at time code 1: joint 'r' is not finite",)),
    ("translations", "-inf", ("translations at time code 1: joint 'r' is not finite",)),
    ("rotations", "nan", ("rotations at time code 1: joint 'r' is not finite",)),
    ("translations", "1e30", ("the translation of joint 'r' at time code 1 (metres) is 1e+30; the limit is 1000000",)),
    ("translations", "2e6", ("the translation of joint 'r' at time code 1 (metres) is 2e+06; the limit is 1000000",)),
])
def test_usd_non_finite_and_absurd_arrays_name_the_attribute(capfd, cmd, attr, value, names):
    text = usda(codes=(0, 1, 2))
    head, sep, rest = text.partition(f"[] {attr}.timeSamples = {{")
    rest = re.sub(r"(\n\s*1: \[\()[^,]+,", lambda m: m.group(1) + value + ",", rest, count=1)
    Path("v.usda").write_text(head + sep + rest)
    refused(capfd, argv(cmd, "v.usda"), "v.usda: animation /Root/Skel/Anim: ", *names)


def test_a_zero_rotation_is_named(capfd):
    text = usda(codes=(0, 1, 2))
    head, sep, rest = text.partition("quatf[] rotations.timeSamples = {")
    rest = rest.replace("1: [(1, 0, 0, 0), (1, 0, 0, 0)]", "1: [(1, 0, 0, 0), (0, 0, 0, 0)]", 1)
    Path("q.usda").write_text(head + sep + rest)
    refused(capfd, argv("convert", "q.usda"), "q.usda: animation /Root/Skel/Anim: rotations at time code 1: joint 'r/a' "
            "is a zero quaternion")


@pytest.mark.parametrize("attr", ["restTransforms", "bindTransforms"])
def test_non_finite_rest_and_bind_transforms_name_the_joint(capfd, attr):
    bad = "( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, nan, 0, 1) )"
    text = usda()
    lines = [ln if attr not in ln else ln.split("= [")[0] + f"= [{bad}, {bad}]" for ln in text.splitlines()]
    if attr == "bindTransforms":  # (read only without rest transforms)
        lines = [ln for ln in lines if "restTransforms" not in ln]
    Path("b.usda").write_text("\n".join(lines) + "\n")
    refused(capfd, argv("check", "b.usda"), f"b.usda: Skeleton /Root/Skel: the {attr} of joint 'r' are not finite")


# ---------------------------------------------------------------------- 4. preview's own arguments
@pytest.mark.parametrize("extra,names", [
    (["--fps", "1e9"], ("fps is 1e+09; the limit is 10000",)),
    (["--fps", "0"], ("fps must be a positive number, got 0.0",)),
    (["--fps", "-5"], ("fps must be a positive number, got -5.0",)),
    (["--fps", "nan"], ("fps must be a positive number, got nan",)),
    (["--fps", "inf"], ("fps must be a positive number, got inf",)),
    (["--size", "100000x100000"], ("size must be between 16 and 8192 pixels each way, got 100000x100000",)),
    (["--size", "99999999999999999999x480"], ("size must be between 16 and 8192 pixels each way, got 1e+20x480",)),
    (["--size", "8193x480"], ("size must be between 16 and 8192 pixels each way, got 8193x480",)),
    (["--size", "0x0"], ("size must be between 16 and 8192 pixels each way, got 0x0",)),
    (["--size=-5x10"], ("size must be between 16 and 8192 pixels each way, got -5x10",)),
    (["--size", "axb"], ("argument --size: expected WIDTHxHEIGHT in pixels",)),
    (["--fps", "10000"], ("the frames of 3 s at 10000 fps is 30001; the limit is 20000",)),
    (["--frame", "1000000000"], ("frame 1000000000 is out of range: the clip has frames 0..3",)),
    (["--frames", "3:1"], ("--frames: no frames selected from the 4 frames of f.bvh",)),
])
@pytest.mark.parametrize("out", ["out.gif", "out.mp4"])
def test_preview_arguments_fail_before_any_work(capfd, monkeypatch, extra, names, out):
    from humanoid import survey

    monkeypatch.setattr(survey, "survey", lambda *a, **k: pytest.fail("surveyed before the arguments were checked"))
    Path("f.bvh").write_text(bvh(2, frames=4, frame_time="1"))
    refused(capfd, ["preview", "f.bvh", "-o", out, "-q", "--units", "m", *extra], *names)


def test_preview_of_a_clip_longer_than_the_frame_limit(capfd):
    """A 1,200 s capture at 25 fps is 30,000 preview frames."""
    Path("long.bvh").write_text(bvh(2, frames=30_000, frame_time="0.04"))
    refused(capfd, ["preview", "long.bvh", "-o", "out.gif", "-q", "--units", "m"],
            "the frames of 1199.96 s at 25 fps is 30000; the limit is 20000 (13 minutes at 25 fps)")


# ---------------------------------------------------------------------- 5. the sweep: what a hostile user tries
GARBAGE = bytes(range(256)) * 12


def _files(kind: str, ext: str, good_usd: str, good_bvh: str) -> dict:
    """The case's files: name -> bytes (None: a folder, a str starting with '->': a link)."""
    good = good_bvh if ext == ".bvh" else good_usd
    return {"empty": {f"x{ext}": b""},
            "garbage": {f"x{ext}": GARBAGE},
            "truncated": {f"x{ext}": good.encode()[: len(good) // 2]},
            "folder": {f"x{ext}": None},
            "link to /dev/zero": {f"x{ext}": "->/dev/zero"},
            "link loop": {f"x{ext}": f"->x{ext}"},
            "not UTF-8": {f"x{ext}": good.encode().replace(b"Root", b"R\xffoot", 1).replace(b"j0", b"j\xff", 1)},
            "UTF-16": {f"x{ext}": good.encode("utf-16")}}[kind]


SWEEP = [
    # (kind, extension, what the line must say)
    ("empty", ".usda", "x.usda: is empty (0 bytes), not a USD file"),
    ("empty", ".usdc", "x.usdc: is empty (0 bytes), not a USD file"),
    ("empty", ".bvh", "x.bvh: unexpected end of file, expected HIERARCHY"),
    ("garbage", ".usda", "x.usda: not a readable USD file (not a valid usda layer)"),
    ("garbage", ".usdc", "x.usdc: not a readable USD file"),
    ("garbage", ".usdz", "x.usdz: not a readable USD file"),
    ("garbage", ".usd", "x.usd: not a readable USD file"),
    ("garbage", ".bvh", "x.bvh: not UTF-8 text (byte 128: b'\\x80')"),
    ("truncated", ".usda", "x.usda: not a readable USD file (line "),
    ("truncated", ".bvh", "x.bvh: missing MOTION section (the file ends inside HIERARCHY)"),
    ("folder", ".usda", "x.usda: is a directory, not a file"),
    ("folder", ".bvh", "x.bvh: is a directory, not a file"),
    ("link to /dev/zero", ".usda", "x.usda: is not a regular file (a device or a pipe)"),
    ("link to /dev/zero", ".bvh", "x.bvh: is not a regular file (a device or a pipe)"),
    ("link loop", ".usda", "x.usda: cannot be read (Too many levels of symbolic links)"),
    ("not UTF-8", ".bvh", "x.bvh: not UTF-8 text (byte "),
    ("not UTF-8", ".usda", "x.usda: not a readable USD file"),
    ("UTF-16", ".bvh", "x.bvh: not UTF-8 text (byte 0: b'\\xff')"),
]


@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("kind,ext,message", SWEEP, ids=[f"{k} {e}" for k, e, _ in SWEEP])
def test_sweep_of_broken_inputs(capfd, cmd, kind, ext, message):
    for name, data in _files(kind, ext, usda(), bvh(3)).items():
        if data is None:
            os.mkdir(name)
        elif isinstance(data, str):
            os.symlink(data[2:], name)
        else:
            Path(name).write_bytes(data)
    refused(capfd, argv(cmd, f"x{ext}"), message)


@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("path,message", [
    ("/dev/zero", "'/dev/zero': the extension must be one of"),
    ("absent.usda", "absent.usda: no such file"),
    ("absent.bvh", "absent.bvh: no such file"),
    ("x" * 300 + ".usda", "(305 characters): cannot be read (File name too long)"),
    ("x.txt", "'x.txt': the extension must be one of .usda, .usdc, .usd, .usdz, .bvh"),
])
def test_sweep_of_paths_that_are_no_file(capfd, cmd, path, message):
    refused(capfd, argv(cmd, path), message)


@pytest.mark.parametrize("cmd", ("check", "convert", "preview", "plot", "info"))
@pytest.mark.parametrize("units,message", [
    ("0", "argument --units: must be positive, got '0'"),
    ("-1", "argument --units: must be positive, got '-1'"),
    ("nan", "argument --units: must be positive, got 'nan'"),
    ("inf", "units (metres per file unit) must be a positive finite number, got inf"),
    ("1e300", "units (metres per file unit) is 1e+300; the limit is 1000"),
    ("1e-300", "1 / units 1e-300 (file units per metre) is 1e+300; the limit is 1000000"),
    ("feet", "argument --units: expected metres per file unit (e.g. 0.056444) or cm, m, mm; got 'feet'"),
])
def test_sweep_of_units(capfd, cmd, units, message):
    Path("s.bvh").write_text(bvh(3))
    refused(capfd, argv(cmd, "s.bvh") + ["--units", units], message)


def test_units_apply_to_bvh_only(capfd):
    Path("s.usda").write_text(usda())
    refused(capfd, argv("convert", "s.usda") + ["--units", "cm"], "s.usda: units apply to BVH files")


@pytest.mark.parametrize("args,message", [
    (["convert", "s.bvh", "out.txt"], "'out.txt': the extension must be one of .usda, .usdc, .bvh to write it"),
    (["convert", "s.bvh", "od.usda"], "the output od.usda: is a directory, not a file"),
    (["convert", "s.bvh", "nodir/x.usda"], "the output nodir/x.usda: the directory nodir does not exist"),
    (["convert", "s.bvh", "x" * 300 + ".usda"], "the file name is 305 bytes"),
    (["convert", "s.bvh", "s.bvh"], "the output s.bvh is the input s.bvh: it would be overwritten"),
    (["check", "s.bvh", "-q", "--json", "od.json"], "--json od.json: is a directory, not a file"),
    (["check", "s.bvh", "-q", "--json", "s.txt"], "--json 's.txt': a report is JSON; its name must end in .json"),
    (["preview", "s.bvh", "-q", "-o", "od.png"], "-o od.png: is a directory, not a file"),
    (["preview", "s.bvh", "-q", "-o", "out.txt"], "output 'out.txt': the extension must be one of .png, .gif, .mp4"),
    (["plot", "s.bvh", "-q", "-o", "od.png"], "-o od.png: is a directory, not a file"),
    (["plot", "s.bvh", "-q", "-o", "out.txt"], "output 'out.txt': the extension must be .png, .pdf or .svg"),
])
def test_sweep_of_outputs(capfd, args, message):
    Path("s.bvh").write_text(bvh(3))
    os.mkdir("od.usda"), os.mkdir("od.json"), os.mkdir("od.png")
    refused(capfd, args, message)


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs /proc (a folder no file can be made in)")
@pytest.mark.parametrize("args,message", [
    (["convert", "s.bvh", "/proc/x.usda"], "the output /proc/x.usda: a file cannot be made in /proc"),
    (["check", "s.bvh", "-q", "--json", "/proc/x.json"], "--json /proc/x.json: a file cannot be made in /proc"),
    (["preview", "s.bvh", "-q", "-o", "/proc/x.png"], "-o /proc/x.png: a file cannot be made in /proc"),
    (["plot", "s.bvh", "-q", "-o", "/proc/x.png"], "-o /proc/x.png: a file cannot be made in /proc"),
])
def test_sweep_of_unwritable_outputs(capfd, args, message):
    Path("s.bvh").write_text(bvh(3))
    refused(capfd, args, message)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
@pytest.mark.parametrize("cmd", CMDS)
@pytest.mark.parametrize("how", ["subLayers", "references"])
@pytest.mark.parametrize("target,message", [
    ("pipe.usda", "s.usda: its layer ", ),
    ("/dev/zero", "s.usda: its layer /dev/zero: is not a regular file (a device or a pipe)"),
    ("dir.usda", "s.usda: its layer "),
    ("garbage.usda", "s.usda: its layer "),
])
def test_layers_a_file_names_are_checked_before_usd_core_opens_them(capfd, cmd, how, target, message):
    """A reference to a named pipe would block usd-core for ever, one to a device read it."""
    os.mkfifo("pipe.usda")
    os.mkdir("dir.usda")
    Path("garbage.usda").write_bytes(GARBAGE)
    if how == "subLayers":
        text = usda(header=f"    subLayers = [@{target}@]\n")
    else:
        text = usda(body=f'    def Xform "Prop" (references = @{target}@) {{}}\n')
    Path("s.usda").write_text(text)
    line = refused(capfd, argv(cmd, "s.usda"), message)
    expect = {"pipe.usda": "is not a regular file", "dir.usda": "is a directory", "garbage.usda": "not a readable USD file",
              "/dev/zero": "is not a regular file"}[target]
    assert expect in line


def test_usd_core_warnings_come_out_as_one_line_each(capfd):
    """A missing sublayer is usd-core's to skip, with a warning: one 'humanoid: warning:' line,
    none of usd-core's own (which go to the process's stderr, so capfd sees them)."""
    Path("s.usda").write_text(usda(header="    subLayers = [@absent.usda@]\n"))
    assert main(["info", "s.usda"]) == 0
    err = capfd.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("humanoid: warning: s.usda: usd-core: Could not load sublayer @absent.usda@")


def test_a_bvh_guess_of_its_unit_is_said_only_when_the_command_succeeds(capfd):
    Path("s.bvh").write_text(bvh(3))
    assert main(["convert", "s.bvh", "s.usda"]) == 0
    assert capfd.readouterr().err.startswith("humanoid: note: s.bvh: assumed metres")
    Path("bad.bvh").write_text(bvh(3, frame_time="1e300"))
    refused(capfd, ["convert", "bad.bvh", "bad.usda"], "bad.bvh, line ", ": the Frame Time (seconds) is 1e+300")


@pytest.mark.parametrize("cmd", ("check", "info", "convert"))
def test_a_file_at_the_limits_still_reads(capfd, cmd):
    """The limits are bounds, not the working range: a 60 fps file 1 km from the origin, 128 joints deep, reads."""
    Path("ok.bvh").write_text(bvh(int(limits.MAX_DEPTH), frames=3, frame_time=repr(1 / 60),
                                  rows=[" ".join(["1000"] * 3 + ["0"] * (3 * int(limits.MAX_DEPTH)))] * 3))
    status = main(argv(cmd, "ok.bvh") + ["--units", "m"])
    err = capfd.readouterr().err
    if cmd == "check":  # (no feet: check says so; the file itself was read)
        assert status == 2 and "cannot find the feet of skeleton 'ok'" in err
    else:
        assert status == 0, err


def test_no_nan_reaches_info(capfd):
    Path("s.usda").write_text(usda(codes=(0, 1, 2)))
    assert main(["info", "s.usda", "--json"]) == 0
    import json

    info = json.loads(capfd.readouterr().out, parse_constant=lambda c: pytest.fail(f"{c} in the info"))
    assert all(not isinstance(v, float) or math.isfinite(v) for v in info.values())
