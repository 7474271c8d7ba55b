#!/usr/bin/env python3
"""The shell commands printed in README.md and docs/*.md run as printed.

Every fenced block marked sh, bash, shell or console is read line by line (a line ending in a
backslash continues on the next), and each command is run with bash, in the order of its page,
from a copy of the checkout's root (a folder of symbolic links to the checkout's entries, `build`
linked to the build tree under test), so that what the commands write lands there and a page's
commands see what its earlier ones wrote, as a reader's would. A command that exits non-zero fails
the test with its output. No `wvs` is on PATH (directories holding one are taken off it): a
printed command must name the build path, as a new user's checkout has no other.

A few commands are not run as printed, each listed in SPECIAL below with the reason: the two
set-up commands (they build everything and run this test), benchmarks, and sweeps whose sample
count the page itself calls a parameter, which are run with 2 samples. An entry of SPECIAL that
matches no printed command fails the test too, so that the list cannot outlive the docs.

    docs_commands_test.py SOURCE_DIR BUILD_DIR WORK_DIR
"""

import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import time

FENCE = re.compile(r"^```(\w*)\s*$")
SHELL_FENCES = {"sh", "bash", "shell", "console"}
TIMEOUT_S = 300  # the slowest command run as printed (a replay: two closed loops) takes seconds

# command (as printed, whitespace collapsed) or a regex of it -> ("skip", reason) or
# ("samples", reason): run with every "--samples N" replaced by "--samples 2".
SPECIAL = {
    "bash scripts/run.sh": ("skip", "the set-up command itself: installs packages and builds (this test runs after it)"),
    "bash scripts/test.sh": ("skip", "the set-up command itself: builds and runs the whole ctest suite, this test included"),
    "PYTHONPATH=build/python /usr/bin/python3 benches/python_overhead.py":
        ("skip", "a benchmark (minutes of timing loops), not a command whose output is checked"),
    r"mpirun .* verify --sweep scenarios/paper-zoom\.yaml --samples 1000 .*":
        ("samples", "1000 variants take minutes on 2 cores; the command line is what is checked"),
    r"mpirun .* tune --objective basin .* --samples 400.*":
        ("samples", "400 variants per evaluation take minutes on 2 cores; the command line is what is checked"),
    r"for s in .*; do build/analysis/wvs verify --sweep scenarios/\$s\.yaml --samples 200 .*":
        ("samples", "3 x 200 variants x 10 laws take minutes; the text gives 200 as the run behind its tables"),
}


def commands_of(page):
    """(line number, command) of every shell line in the fenced shell blocks of a markdown page."""
    commands, shell, pending, start = [], False, "", 0
    in_fence = False
    for number, line in enumerate(page.read_text().splitlines(), 1):
        fence = FENCE.match(line)
        if fence:
            in_fence = not in_fence
            shell = in_fence and fence.group(1) in SHELL_FENCES
            continue
        if not shell or (not pending and not line.strip()):
            continue
        if not pending:
            start = number
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        commands.append((start, pending + line))
        pending = ""
    return commands


def special_of(command):
    # Words as the shell splits them, a trailing comment left out (the reader's, not the shell's).
    try:
        flat = " ".join(shlex.split(command, comments=True))
    except ValueError:
        flat = " ".join(command.split())
    for key, value in SPECIAL.items():
        if flat == key or re.fullmatch(key, flat):
            return key, value
    return None, None


def missing_part(command, build):
    """Why this build cannot run the command (a part left out of it), or None."""
    if "PYTHONPATH=build/python" in command and not list((build / "python" / "wvs").glob("_wvs*.so")):
        return "this build has no Python module (WVS_BUILD_PYTHON=OFF)"
    if re.match(r"\s*mpirun ", command) and (os.environ.get("WVS_DOCS_MPI") != "1" or not shutil.which("mpirun")):
        return "this build has no MPI (WVS_WITH_MPI=OFF or no mpirun)"
    return None


def work_tree(source, build, work):
    """A folder that looks like the checkout's root: links to its entries, `build` to the build tree."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    for entry in source.iterdir():
        if entry.name in {"build", ".git"} or entry.name.startswith("wvs-output"):
            continue
        (work / entry.name).symlink_to(entry)
    (work / "build").symlink_to(build)
    return work


def environment():
    env = dict(os.environ)
    path = [d for d in env.get("PATH", "").split(":") if d and not os.access(os.path.join(d, "wvs"), os.X_OK)]
    env["PATH"] = ":".join(path)
    env.pop("WVS_SOURCE_DIR", None)  # the program finds its scenarios as a user's would
    return env


def main():
    source, build, work_root = (pathlib.Path(a).resolve() for a in sys.argv[1:4])
    pages = [source / "README.md"] + sorted((source / "docs").glob("*.md"))
    env = environment()
    used, failures, ran, skipped = set(), [], 0, []
    for page in pages:
        commands = commands_of(page)
        if not commands:
            continue
        work = work_tree(source, build, work_root / page.stem)
        for number, command in commands:
            where = f"{page.relative_to(source)}:{number}"
            key, special = special_of(command)
            if key is not None:
                used.add(key)
            if re.search(r"scripts/(run|test)\.sh", command) and not (special and special[0] == "skip"):
                # Never run as a side effect: they configure and build the tree this test runs in.
                failures.append(f"{where}: a set-up command not listed as skipped in SPECIAL: {command}")
                continue
            if special and special[0] == "skip":
                skipped.append(f"{where}: skipped ({special[1]}): {command}")
                continue
            missing = missing_part(command, build)
            if missing:
                skipped.append(f"{where}: skipped ({missing}): {command}")
                continue
            run = command
            if special and special[0] == "samples":
                run = re.sub(r"--samples \d+", "--samples 2", command)
            began = time.monotonic()
            try:
                done = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", run], cwd=work, env=env,
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=TIMEOUT_S)
                code, output = done.returncode, done.stdout
            except subprocess.TimeoutExpired as e:
                code, output = "timeout", (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            ran += 1
            note = "" if run == command else f" (run as: {run})"
            print(f"{where}: exit {code} in {time.monotonic() - began:.1f} s: {command}{note}")
            if code != 0:
                failures.append(f"{where}: exit {code}: {command}{note}\n{output[-3000:]}")
    for line in skipped:
        print(line)
    stale = set(SPECIAL) - used
    for key in sorted(stale):
        failures.append(f"SPECIAL entry that matches no printed command (remove it): {key}")
    print(f"{ran} commands run, {len(skipped)} skipped with a reason, {len(failures)} failures")
    for failure in failures:
        print("FAILED " + failure)
    return 1 if failures or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
