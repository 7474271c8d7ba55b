#!/usr/bin/env python3
"""The per-call overhead of law.compute from Python against the same C++ call (docs/python.md).

In benches/, not python/: run from python/, the source package python/wvs (without its compiled
module) would shadow the build tree's.

Both time the scene of benches/bench_scene.hpp (the one benches/servo_law_benchmark times) with
full_diagnostics off (the real-time path of the README's table), in the same process: the C++
loop is wvs._wvs._cpp_seconds_per_call, the Python loop calls law.compute(pixels, depths, camera). Each
time is the best of `repeats` runs of `iterations` calls (n = 4; a twentieth of that at n = 256),
the C++ and Python runs interleaved: the least disturbed by the other processes of a shared machine.

    PYTHONPATH=build/python /usr/bin/python3 benches/python_overhead.py [--iterations N] [--repeats R]
"""

import argparse
import platform
import time

import wvs
from wvs import _wvs

LAWS = {"ibvs": (wvs.ImageBasedLaw, False), "weighted-ibvs": (wvs.ImageBasedLaw, True),
        "weighted-invariant": (wvs.InvariantLaw, True)}


def python_seconds_per_call(law_name, n, iterations):
    scene = _wvs._bench_scene(n)
    law_type, weighting = LAWS[law_name]
    law = law_type(scene["reference"], weighting=weighting, full_diagnostics=False)
    pixels, depths, camera = scene["pixels"], scene["depths"], scene["camera"]
    compute = law.compute
    start = time.perf_counter()
    for _ in range(iterations):
        compute(pixels, depths, camera)  # positional: a keyword costs ~1 us (docs/python.md)
    return (time.perf_counter() - start) / iterations


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args()
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}, best of {args.repeats} x {args.iterations} calls")
    print("| law | n | C++ (us) | Python (us) | overhead (us) | ratio |")
    print("|---|---:|---:|---:|---:|---:|")
    for law_name in LAWS:
        for n in (4, 256):
            iterations = args.iterations if n == 4 else max(1, args.iterations // 20)
            # Interleaved, so that a quiet moment of the machine serves both.
            cpp, py = float("inf"), float("inf")
            for _ in range(args.repeats):
                cpp = min(cpp, _wvs._cpp_seconds_per_call(law_name, n, iterations))
                py = min(py, python_seconds_per_call(law_name, n, iterations))
            print(f"| {law_name} | {n} | {cpp * 1e6:.3f} | {py * 1e6:.3f} | {(py - cpp) * 1e6:.3f} | {py / cpp:.2f} |")


if __name__ == "__main__":
    main()
