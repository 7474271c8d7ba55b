"""A bounded random mutation loop over parse_scenario and step (issue 22): the seed corpora of the
libFuzzer targets (tests/fuzz/corpus, tests/fuzz/regressions) mutated with their dictionaries
(tests/fuzz/*.dict: anchors, aliases, merge keys, tags, documents, the keys). Each case runs in a
forked child, so a crash (a signal) or an exception other than wvs.Error is a failure naming the
input, not the end of the suite. WVS_FUZZ_CASES sets the number of cases per entry (default 100:
a few seconds); the seed is fixed, so a failure is reproduced by running the test again."""

import ast
import json
import os
import random
import signal

import pytest

import wvs
from conftest import SOURCE_DIR

FUZZ = SOURCE_DIR / "tests" / "fuzz"
CASES = int(os.environ.get("WVS_FUZZ_CASES", "100"))
CASE_TIMEOUT_S = 10  # as scripts/fuzz.sh's -timeout: a case that runs this long is a finding


def dictionary(name):
    """The entries of a libFuzzer dictionary (one "quoted" token a line, \\xNN escapes)."""
    tokens = []
    for line in (FUZZ / f"{name}.dict").read_text().splitlines():
        line = line.strip()
        if line.startswith('"'):
            tokens.append(ast.literal_eval(line).encode("latin-1"))
    return tokens


def seeds(name):
    files = sorted((FUZZ / "corpus" / name).iterdir()) + sorted((FUZZ / "regressions" / name).iterdir())
    return [f.read_bytes() for f in files if f.name != ".keep" and f.stat().st_size < 20000]


def mutate(rng, data, tokens, others):
    data = bytearray(data)
    for _ in range(rng.randint(1, 6)):
        at = rng.randint(0, len(data))
        kind = rng.randrange(6)
        if kind == 0 and data:  # flip a byte
            data[min(at, len(data) - 1)] = rng.randrange(256)
        elif kind == 1:  # insert a dictionary token
            data[at:at] = rng.choice(tokens)
        elif kind == 2 and data:  # delete a range
            del data[at:at + rng.randint(1, 32)]
        elif kind == 3 and data:  # repeat a range
            start = rng.randrange(len(data))
            data[at:at] = data[start:start + rng.randint(1, 64)]
        elif kind == 4:  # splice in part of another seed
            other = rng.choice(others)
            start = rng.randrange(max(1, len(other)))
            data[at:at] = other[start:start + rng.randint(1, 256)]
        else:  # an anchor and an alias to it, the shape the CI fuzzing never built
            data[at:at] = b"&a " + bytes(rng.choice([b"{b: *a}", b"[*a]", b"*a"]))
    return bytes(data)


def run_in_child(entry, data):
    """0: answered or raised wvs.Error; 1: another exception; -N: killed by signal N; None: timeout."""
    pid = os.fork()
    if pid == 0:
        code = 0
        try:
            signal.alarm(CASE_TIMEOUT_S)
            entry(data)
        except wvs.Error:
            pass
        except BaseException:  # noqa: B036 (anything else is the finding)
            code = 1
        os._exit(code)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return None if os.WTERMSIG(status) == signal.SIGALRM else -os.WTERMSIG(status)
    return os.WEXITSTATUS(status)


def step_entry(data):
    # wvs.step takes a dict: text that json.loads refuses never reaches wvs.
    try:
        request = json.loads(data.decode("utf-8", errors="replace"))
    except (ValueError, RecursionError):
        return
    wvs.step(request)


def scenario_entry(data):
    wvs.parse_scenario(data.decode("utf-8", errors="replace"))


@pytest.mark.parametrize("name, entry", [("scenario", scenario_entry), ("step", step_entry)])
def test_mutated_inputs_never_crash_the_interpreter(name, entry):
    rng = random.Random(22)
    corpus = seeds(name)
    words = dictionary(name)
    assert corpus and words
    findings = []
    for case in range(CASES):
        data = mutate(rng, rng.choice(corpus), words, corpus)
        outcome = run_in_child(entry, data)
        if outcome != 0:
            findings.append((case, outcome, data[:300]))
    assert not findings, f"{len(findings)} of {CASES} cases failed (case, outcome, input): {findings[:3]}"


def test_a_crash_in_the_child_is_seen_as_a_finding():
    # Negative control of run_in_child: a child killed by a signal, or raising something else
    # than wvs.Error, is reported; one that raises wvs.InvalidInput is not.
    assert run_in_child(lambda _: os.kill(os.getpid(), signal.SIGSEGV), b"") == -signal.SIGSEGV
    assert run_in_child(lambda _: [][1], b"") == 1
    assert run_in_child(lambda _: wvs.parse_scenario("dt: x"), b"") == 0
