"""Live previews solved on a worker thread, newest request first, so that a mesh whose preview takes
longer than a mouse move never holds Blender up: the path editor asks for the shape under the cursor at
every move, the thread solves only the newest request still waiting (older waiting ones are dropped),
and Blender's thread writes each finished shape into the preview key when it next polls. The overlay
follows the cursor at Blender's pace and the mesh catches up at the solver's. The thread calls only the
compiled module (which releases the GIL) through the function it is given, never Blender's data."""

import threading
import time


class PreviewResult:
    """A finished request: its tag, its value (what the solve returned) or the error it raised, and its
    seconds."""

    def __init__(self, token, tag, value, error, seconds):
        self.token = token
        self.tag = tag
        self.value = value
        self.error = error
        self.seconds = seconds


class PreviewJob:
    """One worker thread solving the newest of the requests made to it (started with the first one)."""

    def __init__(self):
        self._condition = threading.Condition()
        self._pending = None        # (token, tag, solve) waiting for the thread
        self._running = False       # the thread is solving a request now
        self._finished = None       # PreviewResult of the newest request solved so far
        self._next_token = 1
        self._taken = 0             # token of the last result handed out by take()
        self._valid_from = 1        # results of requests made before invalidate() are dropped
        self._stopped = False
        self._thread = None

    def request(self, solve, tag=None):
        """Asks for solve() (no arguments; any return value) to run on the thread, replacing a request that
        still waits; tag (anything) comes back with its result. Returns the request's token (increasing).
        Raises RuntimeError once stopped."""
        with self._condition:
            if self._stopped:
                raise RuntimeError("the preview job is stopped")
            token = self._next_token
            self._next_token += 1
            self._pending = (token, tag, solve)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="Shape Manifold preview", daemon=True)
                self._thread.start()
            self._condition.notify()
            return token

    def take(self):
        """The newest finished result not handed out yet (None if there is none); older results than one
        handed out, and those of requests made before invalidate(), are never returned."""
        with self._condition:
            result = self._finished
            if result is None or result.token <= self._taken or result.token < self._valid_from:
                return None
            self._taken = result.token
            return result

    @property
    def busy(self):
        """A request waits or is being solved."""
        with self._condition:
            return self._pending is not None or self._running

    def invalidate(self):
        """Drops the waiting request; what the requests made so far return is never handed out (the
        manifold they ran on was replaced)."""
        with self._condition:
            self._pending = None
            self._valid_from = self._next_token

    def wait(self, timeout=None):
        """Waits until no request waits or runs; returns whether that happened within timeout seconds."""
        with self._condition:
            return self._condition.wait_for(lambda: self._pending is None and not self._running, timeout)

    def stop(self):
        """Drops the waiting request and waits for the one being solved (its result is dropped too)."""
        with self._condition:
            self._stopped = True
            self._pending = None
            self._valid_from = self._next_token
            self._condition.notify_all()
            thread = self._thread
        if thread is not None:
            thread.join()

    def _run(self):
        while True:
            with self._condition:
                self._condition.wait_for(lambda: self._pending is not None or self._stopped)
                if self._stopped:
                    return
                token, tag, solve = self._pending
                self._pending = None
                self._running = True
            started = time.perf_counter()
            outcome = None   # (value, error) once solve() returned or raised an Exception
            try:
                try:
                    outcome = (solve(), None)
                except Exception as raised:   # handed to Blender's thread with the result, reported there
                    outcome = (None, raised)
            finally:
                with self._condition:
                    self._running = False
                    if outcome is not None:
                        self._finished = PreviewResult(token, tag, *outcome, time.perf_counter() - started)
                    self._condition.notify_all()
