"""humanoid.atomic: a stop signal never cuts a step that must be whole (a temporary file made and
recorded, the outputs renamed), even with other threads in the process to take the signal."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

import humanoid.atomic as atomic
from humanoid.atomic import Interrupted, Outputs, held, interrupts, replacing


def _signal_self(signum=signal.SIGINT):
    os.kill(os.getpid(), signum)


def _until_held(limit=5.0):
    """Inside a held step: wait until the handler has taken the signal (another thread may take it
    from the kernel, and Python runs the handler in the main thread a little later)."""
    end = time.monotonic() + limit
    while not atomic._holding["pending"] and time.monotonic() < end:
        time.sleep(0.001)
    assert atomic._holding["pending"], "the signal never reached the handler"


def _until_raised(limit=5.0):
    """Outside a held step: wait for the handler to raise (sleeps return to let it run)."""
    end = time.monotonic() + limit
    while time.monotonic() < end:
        time.sleep(0.001)


def test_a_signal_inside_a_held_step_is_raised_when_it_ends():
    done = []
    with interrupts(), pytest.raises(Interrupted) as caught:
        with held():
            _signal_self(signal.SIGTERM)
            _until_held()
            done.append("the step finished")
    assert done == ["the step finished"]
    assert caught.value.signum == signal.SIGTERM


def test_a_signal_taken_by_another_thread_still_waits_for_the_step():
    # the kernel hands a process signal to any thread that does not block it; Python runs the
    # handler in the main thread all the same: the hold must not rely on the signal mask
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        done = []
        with interrupts(), pytest.raises(Interrupted):
            with held():
                signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])
                try:
                    _signal_self()
                    _until_held()
                finally:
                    signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])
                done.append("whole")
        assert done == ["whole"]
    finally:
        stop.set()
        worker.join()


def test_outside_a_held_step_a_signal_is_raised_at_once(tmp_path):
    with interrupts(), pytest.raises(Interrupted):
        _signal_self()
        _until_raised()
        pytest.fail("not interrupted")


def test_a_signal_while_outputs_are_renamed_says_they_were_written(tmp_path, monkeypatch):
    outs = Outputs([])
    for name in ("a.usda", "b.json"):
        outs.add(tmp_path / name, name)
    real = atomic._install
    calls = []

    def install(tmp, target):  # the signal comes while the first output is being renamed
        calls.append(target.name)
        if len(calls) == 1:
            _signal_self()
            _until_held()
        real(tmp, target)

    monkeypatch.setattr(atomic, "_install", install)
    with interrupts(), pytest.raises(Interrupted) as caught:
        with outs.writing() as tmp:
            tmp[tmp_path / "a.usda"].write_text("a")
            tmp[tmp_path / "b.json"].write_text("b")
    assert calls == ["a.usda", "b.json"]  # (both renamed: the step was not cut between them)
    assert caught.value.written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.usda", "b.json"]


def test_a_signal_while_writing_leaves_nothing(tmp_path):
    outs = Outputs([])
    outs.add(tmp_path / "a.usda", "-o")
    with interrupts(), pytest.raises(Interrupted) as caught:
        with outs.writing() as tmp:
            tmp[tmp_path / "a.usda"].write_text("partial")
            _signal_self()
            _until_raised()
    assert not caught.value.written
    assert list(tmp_path.iterdir()) == []
    with interrupts(), pytest.raises(Interrupted):
        with replacing(tmp_path / "b.txt") as t:
            t.write_text("partial")
            _signal_self()
            _until_raised()
    assert list(tmp_path.iterdir()) == []
