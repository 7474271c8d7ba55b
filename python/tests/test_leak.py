"""No leak over 10^5 calls of law.compute: the resident memory of the process (from
/proc/self/statm) grows by less than LEAK_BOUND.

The bound: each call returns a LawOutput holding four new numpy arrays (about 100 bytes of
header each plus their data) and a diagnostics object; leaking any one of them per call would
hold at least 10^5 x 100 bytes = 10 MB. 4 MB is well below that and well above what the
allocators keep for themselves (pymalloc arenas of 1 MiB, glibc's heap trimming threshold of
128 KiB). A second test holds the twists to show that the measurement does see 10 MB."""

import os

import numpy as np
import pytest

import wvs
from conftest import EXAMPLES, law_from_request, load_json

CALLS = 100_000
LEAK_BOUND = 4 * 1024 * 1024  # bytes; see the module docstring


def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def growth(call, calls=CALLS):
    for _ in range(1000):  # warm-up: arenas, caches and the first allocations of every kind
        call()
    before = resident_bytes()
    for _ in range(calls):
        call()
    return resident_bytes() - before


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_compute_does_not_leak_over_1e5_calls(example):
    law, arguments = law_from_request(load_json(example))
    grown = growth(lambda: law.compute(**arguments))
    assert grown < LEAK_BOUND, f"resident memory grew by {grown / 2**20:.1f} MiB over {CALLS} calls"


def test_errors_do_not_leak_over_1e5_calls():
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    depths = arguments["depths"].copy()
    depths[0] = -1.0

    def failing():
        try:
            law.compute(arguments["pixels"], depths, camera=arguments["camera"])
        except wvs.InvalidInput:
            pass

    grown = growth(failing)
    assert grown < LEAK_BOUND, f"resident memory grew by {grown / 2**20:.1f} MiB over {CALLS} failing calls"


def test_the_measurement_sees_a_leak():
    """Negative control: keeping every twist (10^5 arrays of 6 doubles, ~16 MB) exceeds the bound."""
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    kept = []
    grown = growth(lambda: kept.append(law.compute(**arguments).v_c))
    assert grown > LEAK_BOUND, f"only {grown / 2**20:.1f} MiB for {len(kept)} arrays kept"
