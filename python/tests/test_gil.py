"""Long runs release the GIL: a Python thread keeps running while simulate, verify, sweep and
tune run in another. The count of a Python loop in the main thread during the run is compared
with the same count during a call that holds the GIL (wvs.bell on a large array): the negative
control, without which a test of a released GIL could not fail."""

import threading
import time

import numpy as np
import pytest

import wvs
from conftest import SCENARIOS


def python_progress_during(call):
    """Iterations of a pure-Python loop in this thread while `call` runs in another, per second."""
    done = threading.Event()
    worker = threading.Thread(target=lambda: (call(), done.set()))
    count = 0
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        count += 1
    worker.join()
    return count / (time.perf_counter() - start)


X = np.linspace(0.0, 500.0, 20_000_000)  # made here: numpy releases the GIL while it fills it
HOLDS_THE_GIL = lambda: wvs.bell(X, 0.0, 500.0)  # noqa: E731 (wvs.bell loops with the GIL held)


@pytest.mark.parametrize("name, call", [
    ("simulate", lambda: wvs.simulate(SCENARIOS[-1])),
    ("verify", lambda: wvs.verify(SCENARIOS[-1])),
    ("sweep", lambda: wvs.sweep(SCENARIOS[-1], samples=4, threads=1)),
    ("tune", lambda: [wvs.tune(wvs.TuningProblem(), wvs.TuningOptions(integer=True)) for _ in range(20)]),
])
def test_long_runs_let_python_threads_run(name, call):
    held = python_progress_during(HOLDS_THE_GIL)
    released = python_progress_during(call)
    # With the GIL held the loop runs only around the call (thread start and end); released, it
    # runs all along. A factor of 10 separates the two (measured: 40, on 2 shared cores).
    assert released > 10 * held, f"{name}: {released:.0f} iterations/s against {held:.0f} with the GIL held"
