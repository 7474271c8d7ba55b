"""Runs the wvs program on one bad input and checks the contract of issue 22: exit 2, nothing on
standard output, exactly one line on standard error that holds the expected words, within a
second of CPU time (the issue's bound; the refusals read at most ScenarioLimits / RequestLimits
bytes, so even the 95 MB request takes milliseconds). CPU time, user and system, of the child: on
this shared 2-core machine the wall time of a refusal that costs 0.4 s of CPU (most of it loading
the program's 290 shared libraries, ViSP's and OpenCV's among them) was 2.6 to 2.9 s at load 4.7,
time spent waiting for a core, not refusing. A wall-time bound of 30 s still catches a hang.

    refuses.py WVS EXPECTED [--stdin FILE] [--make KIND FILE] -- ARGS...

--make writes the input first (not timed): `million-points` (a `wvs step` request of 10^6 points,
95 MB, the request of issue 22), `points-over-bound` (RequestLimits::kMaxPoints + 1 points, 9.5 MB).
"""

import json
import os
import resource
import pathlib
import subprocess
import sys
import time

# The "refused in under a second", in CPU seconds, for the program as shipped (Release).
# The sanitizer build (ASan + UBSan, -O1, every load and allocation instrumented) sets
# WVS_REFUSAL_CPU_FACTOR=3 (tests/cli/parsers_cli_tests.cmake): there the 9.5 MB points-over-bound
# request, parsed whole before its points are counted, took 1.33 s of CPU at load 6 (CI, 20 Dec
# 2026) against about 0.4 s in Release. That stage checks the refusal itself (exit 2, one line, no
# sanitizer finding); the release stage holds the bound.
LIMIT_S = 1.0 * float(os.environ.get("WVS_REFUSAL_CPU_FACTOR", "1"))
WALL_LIMIT_S = 30.0  # a hang, whatever the load
MAX_POINTS = 100000  # RequestLimits::kMaxPoints (analysis/io/include/wvs/io/step.hpp)


def write_request(path, points):
    source = pathlib.Path(os.environ["WVS_SOURCE_DIR"]) / "examples" / "step-ibvs.json"
    request = json.loads(source.read_text())
    point = request["points"][0]
    with open(path, "w") as out:
        head = json.dumps({k: v for k, v in request.items() if k != "points"})
        out.write(head[:-1] + ', "points": [')
        text = json.dumps(point)
        out.write(", ".join([text] * points))
        out.write("]}\n")


def main(argv):
    program, expected, rest = argv[1], argv[2], argv[3:]
    stdin_path = None
    made = None
    while rest and rest[0] != "--":
        if rest[0] == "--stdin":
            stdin_path, rest = rest[1], rest[2:]
        elif rest[0] == "--make":
            kind, made, rest = rest[1], rest[2], rest[3:]
            write_request(made, {"million-points": 1000000, "points-over-bound": MAX_POINTS + 1}[kind])
        else:
            sys.exit(f"refuses.py: unknown option {rest[0]}")
    args = rest[1:]
    stdin = open(stdin_path, "rb") if stdin_path else subprocess.DEVNULL
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    result = subprocess.run([program, *args], stdin=stdin, capture_output=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    elapsed = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if made:
        os.remove(made)
    err = result.stderr.decode(errors="replace")
    print(f"exit {result.returncode} in {elapsed:.3f} s of CPU ({wall:.3f} s wall); stderr: {err!r}")
    failures = []
    if result.returncode != 2:
        failures.append(f"exit {result.returncode}, expected 2")
    if result.stdout:
        failures.append(f"standard output not empty: {result.stdout[:200]!r}")
    if err.count("\n") != 1 or not err.endswith("\n"):
        failures.append("standard error is not exactly one line")
    if expected not in err:
        failures.append(f"standard error does not hold {expected!r}")
    if elapsed >= LIMIT_S:
        failures.append(f"took {elapsed:.3f} s of CPU, the bound is {LIMIT_S} s")
    if wall >= WALL_LIMIT_S:
        failures.append(f"took {wall:.3f} s wall, the bound for a hang is {WALL_LIMIT_S} s")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
