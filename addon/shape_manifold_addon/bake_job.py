"""A bake's solving on a worker thread, so that Blender stays responsive: the thread only calls the
compiled module (which releases the GIL), never Blender's data; the modal operator polls it on a timer
and writes the frames, in Blender's thread, only when all are solved. Cancelling drops everything: the
solve stops within a frame or an accurate iteration (a Cancellation)."""

import atexit
import os
import threading

import numpy as np

from . import native
from .session import session

FRAMES_PER_STEP = 1   # frames solved between progress updates
BACKGROUND_NICENESS = 10   # the solving threads yield the cores to Blender's own (drawing, events)


class BakeJob:
    """Solves a core.BakePlan's frames in the background: done frames so far, finished, error, frames."""

    def __init__(self, plan, solve):
        self.plan = plan
        self.total = len(plan.frames)
        self.done = 0
        self.error = None
        self.frames = None
        self._solve = solve
        self._cancellation = native.module().Cancellation()
        self._thread = threading.Thread(target=self._run, name="Shape Manifold bake", daemon=True)
        session.bake_jobs.add(self)
        self._thread.start()

    @property
    def finished(self):
        return not self._thread.is_alive()

    def cancel(self):
        """Stops the solve within a frame or an accurate iteration, dropping what it had solved, and returns at
        once: nothing waits for the thread to end."""
        self._cancellation.request()

    def stop(self):
        """Cancels and waits for the thread to end."""
        self.cancel()
        self._thread.join()

    def _run(self):
        _lower_priority()
        parts = []
        try:
            for first in range(0, self.total, FRAMES_PER_STEP):
                parts.append(self._solve(self.plan, first, first + FRAMES_PER_STEP, self._cancellation))
                self.done = min(first + FRAMES_PER_STEP, self.total)
            self.frames = np.concatenate(parts)
        except Exception as error:  # reported by the operator in Blender's thread, unless it is the cancel's
            if not self._cancellation.requested:
                self.error = error


def running_jobs():
    """The bakes being solved now."""
    return [job for job in list(session.bake_jobs) if not job.finished]


@atexit.register
def _cancel_running():
    """Blender is quitting: stop every bake's thread before the interpreter goes."""
    for job in list(session.bake_jobs):
        job.stop()


def _lower_priority():
    """Lowers this thread's scheduling priority (Linux: per thread, inherited by the threads it starts)."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), BACKGROUND_NICENESS)
    except (AttributeError, OSError):   # not on every platform; the bake then just competes for the cores
        pass
