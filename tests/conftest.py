"""Fixtures shared by the test modules (helper bodies and motions: tests/synthetic.py)."""

from __future__ import annotations

import pytest

import rigs
from synthetic import CMU


@pytest.fixture(scope="session")
def rig():
    """The default rig (H-Anim, 1.75 m, 70 kg): frozen, so one serves every test."""
    return rigs.load("default")


@pytest.fixture(scope="session")
def cmu_bvh():
    """The captured CMU 07_01 walk in shared/mocap, or skip where it is not beside the repository."""
    if not CMU.exists():
        pytest.skip(f"{CMU} is not available")
    return CMU


@pytest.fixture(scope="session")
def exported_walk(tmp_path_factory):
    """``exported_walk(**walk_keywords)``: a walk (``humanoid.walk``) written to a .usda file and
    read back, as ``dict(r=result, clip=the clip read back, cycle=its gait cycle by the walk's
    contacts, ev={event: value} of humanoid.cycle_events)``; each walk made once per session."""
    import humanoid
    from humanoid import cycle, cycle_events
    from humanoid.files import read_clip

    made = {}

    def get(**kw) -> dict:
        key = tuple(sorted(kw.items()))
        if key not in made:
            r = humanoid.walk(**kw)
            clip = read_clip(r.write(tmp_path_factory.mktemp("walk") / "walk.usda", skin=False))
            c = cycle.clip_cycle(clip, schedule=r.contacts)
            made[key] = dict(r=r, clip=clip, cycle=c, ev={k: v for k, (v, _) in cycle_events.cycle_events(c).items()})
        return made[key]

    return get
