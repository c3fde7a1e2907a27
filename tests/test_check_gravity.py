"""The gravity a motion was made under travels with the USD file (the layer's customLayerData),
and ``humanoid check`` measures the balance under it: a Moon walk written by ``humanoid walk
--gravity 1.62`` passes its check, as it passed the generator's; under Earth's gravity the same
motion's ZMP leaves the feet (it is too slow for Earth's balance), so the check would not be
telling the truth without it."""

from __future__ import annotations

import math

import pytest
from pxr import Sdf

import humanoid
from generators import cli
from humanoid.errors import FileFormatError
from humanoid.files import read_clip
from humanoid.survey import survey
from humanoid.usd import GRAVITY_KEY, write_usd


@pytest.fixture(scope="module")
def moon(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("moon")
    r = humanoid.walk(steps=8, gravity=1.62)
    assert r.report().passed
    return r, r.write(tmp / "moon.usda", skin=False)


def test_the_file_says_the_gravity_and_reads_it_back(moon):
    _, path = moon
    assert Sdf.Layer.FindOrOpen(str(path)).customLayerData[GRAVITY_KEY] == pytest.approx(1.62)  # (usd-core's own reading)
    assert read_clip(path).skeleton.meta["gravity"] == pytest.approx(1.62)


def test_check_balances_a_moon_walk_under_the_moons_gravity(moon, tmp_path, capsys):
    _, path = moon
    assert cli.main(["check", str(path), "-q"]) == 0
    assert cli.main(["check", str(path), "-q", "--gravity", "9.81"]) == 1  # (the truth under Earth's)
    bvh = tmp_path / "moon.bvh"  # a BVH file cannot say it: --gravity does
    assert cli.main(["convert", str(path), str(bvh)]) == 0
    assert cli.main(["check", str(bvh), "-q"]) == 1
    assert cli.main(["check", str(bvh), "-q", "--gravity", "1.62"]) == 0
    again = tmp_path / "again.usdc"  # converting between USD files keeps it
    assert cli.main(["convert", str(path), str(again)]) == 0
    assert read_clip(again).skeleton.meta["gravity"] == pytest.approx(1.62)
    assert cli.main(["check", str(again), "-q"]) == 0


def test_the_contacts_speed_limit_scales_with_the_root_of_gravity(moon):
    _, path = moon
    clip = read_clip(path)
    on_moon = survey(clip, g=1.62)
    assert on_moon.report.passed, on_moon.report.failures
    assert any("0.061 m/s" in n for n in on_moon.report.notes)
    earth = survey(read_clip(humanoid.walk(steps=6).write(path.with_name("earth.usda"), skin=False)))
    assert earth.report.passed and any("slower than 0.15 m/s, for" in n for n in earth.report.notes)


def test_keys_only_files_and_earth_walks_say_it_too(moon, tmp_path):
    r, _ = moon
    keys = r.write(tmp_path / "keys.usda", keys_only=True, skin=False)
    assert Sdf.Layer.FindOrOpen(str(keys)).customLayerData[GRAVITY_KEY] == pytest.approx(1.62)
    earth = humanoid.walk(steps=4).write(tmp_path / "e.usda", skin=False)
    assert read_clip(earth).skeleton.meta["gravity"] == pytest.approx(9.81)


@pytest.mark.parametrize("bad", [-1.0, 0.0, math.nan, math.inf, 5000.0, "9.81", True])
def test_a_bad_gravity_is_refused_in_writing(moon, tmp_path, bad):
    r, _ = moon
    with pytest.raises(ValueError, match="gravity"):
        write_usd(tmp_path / "x.usda", r.clip, skin=False, gravity=bad)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("bad", ["-3.0", '"heavy"', "0"])
def test_a_file_that_says_a_bad_gravity_is_refused_naming_it(moon, tmp_path, bad, capsys):
    _, path = moon
    text = path.read_text()
    assert f'double "{GRAVITY_KEY}" = 1.62' in text
    kind = "string" if bad.startswith('"') else "double"
    out = tmp_path / "bad.usda"
    out.write_text(text.replace(f'double "{GRAVITY_KEY}" = 1.62', f'{kind} "{GRAVITY_KEY}" = {bad}'))
    with pytest.raises(FileFormatError, match=r"bad\.usda: customLayerData humanoid:gravity"):
        read_clip(out)
    assert cli.main(["check", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "humanoid:gravity" in err[0], err


def test_the_command_refuses_a_bad_gravity_with_status_2(moon, capsys):
    _, path = moon
    for bad in ("-1", "nan", "x", "1e9"):
        assert cli.main(["check", str(path), "--gravity", bad]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--gravity" in err[0], err


def test_a_motion_without_gravity_is_checked_under_earths(tmp_path):
    r = humanoid.walk(steps=4)
    path = write_usd(tmp_path / "plain.usda", r.clip, skin=False)
    assert "gravity" not in read_clip(path).skeleton.meta
    assert survey(read_clip(path)).report.passed
