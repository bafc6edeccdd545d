"""The path editor's preview thread (addon/shape_manifold_addon/preview_job.py, which needs no Blender):
newest request first, each result handed out once, never from a replaced manifold, errors carried over
to the caller's thread."""

import importlib.util
import threading
import time

import pytest

from conftest import REPOSITORY

WAIT = 10.0   # seconds: generous, the solves below take microseconds once released


def load_preview_job():
    path = REPOSITORY / "addon" / "shape_manifold_addon" / "preview_job.py"
    spec = importlib.util.spec_from_file_location("preview_job", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def job():
    job = load_preview_job().PreviewJob()
    yield job
    job.stop()


def gated(name, ran, gate=None):
    """A solve that records its name, waits for gate (if any) and returns its name."""
    def solve():
        ran.append(name)
        if gate is not None:
            assert gate.wait(WAIT)
        return name
    return solve


def until(condition):
    """Waits for condition() (at most WAIT seconds); fails the test if it never holds."""
    deadline = time.monotonic() + WAIT
    while not condition():
        assert time.monotonic() < deadline, "the preview thread did not get there"
        time.sleep(0.001)


def test_requests_made_while_one_runs_are_dropped_but_the_newest(job):
    ran, gate = [], threading.Event()
    first = job.request(gated("first", ran, gate))
    until(lambda: ran)   # the thread has taken the first request
    tokens = [job.request(gated(name, ran), tag=name.upper()) for name in ("second", "third", "newest")]
    assert job.busy
    assert tokens == sorted(tokens) and tokens[0] > first
    gate.set()
    assert job.wait(WAIT)
    assert not job.busy
    assert ran == ["first", "newest"]
    result = job.take()
    assert result.value == "newest" and result.tag == "NEWEST" and result.error is None and result.token == tokens[-1]
    assert result.seconds >= 0.0


def test_each_result_is_handed_out_once(job):
    ran = []
    job.request(gated("a", ran))
    assert job.wait(WAIT)
    assert job.take().value == "a"
    assert job.take() is None
    job.request(gated("b", ran))
    assert job.wait(WAIT)
    assert job.take().value == "b"
    assert job.take() is None


def test_invalidate_drops_the_running_and_the_waiting_request(job):
    ran, gate = [], threading.Event()
    job.request(gated("old manifold, running", ran, gate))
    until(lambda: ran)
    job.request(gated("old manifold, waiting", ran))
    job.invalidate()
    gate.set()
    assert job.wait(WAIT)
    assert job.take() is None, "the running request's result was handed out"
    assert ran == ["old manifold, running"], "the waiting request ran"
    job.request(gated("new manifold", ran))
    assert job.wait(WAIT)
    assert job.take().value == "new manifold"


def test_an_error_reaches_the_caller_as_a_result(job):
    def fails():
        raise ValueError("weights must sum to 1")
    job.request(fails)
    assert job.wait(WAIT)
    result = job.take()
    assert isinstance(result.error, ValueError) and result.value is None
    assert "sum to 1" in str(result.error)
    job.request(gated("after the error", []))
    assert job.wait(WAIT)
    assert job.take().value == "after the error", "an error does not stop the thread"


def test_stop_waits_for_the_running_solve_and_drops_its_result(job):
    ran, gate = [], threading.Event()
    job.request(gated("running", ran, gate))
    until(lambda: ran)
    stopper = threading.Thread(target=job.stop)
    stopper.start()
    stopper.join(0.05)
    assert stopper.is_alive(), "stop returned while the solve still ran"
    gate.set()
    stopper.join(WAIT)
    assert not stopper.is_alive()
    assert job.take() is None
    with pytest.raises(RuntimeError, match="stopped"):
        job.request(gated("too late", ran))
