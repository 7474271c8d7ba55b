"""Issue 22 from Python: every entry that reads a scenario or a request refuses what no scenario
needs (anchors and aliases, a recursive one above all), beyond the stated bounds, with
wvs.InvalidInput naming the place; nothing ends the interpreter."""

import json
import math
import time

import numpy as np
import pytest

import wvs
from conftest import EXAMPLES, SCENARIOS, SOURCE_DIR, law_from_request, load_json

REGRESSIONS = SOURCE_DIR / "tests" / "fuzz" / "regressions" / "scenario"
# The "refused in under a second", in CPU seconds of this process (time.process_time): on
# the shared 2-core machine the wall time also counts the time spent waiting for a core (the CLI's
# refusals took 2.6-2.9 s wall for 0.4 s of CPU at load 4.7; tests/cli/refuses.py).
LIMIT_S = 1.0
MAX_POINTS = 100000  # RequestLimits::kMaxPoints (analysis/io/include/wvs/io/step.hpp)


def refused(call, *words):
    start = time.process_time()
    with pytest.raises(wvs.InvalidInput) as error:
        call()
    elapsed = time.process_time() - start
    for w in words:
        assert w in str(error.value)
    assert elapsed < LIMIT_S, f"refused in {elapsed:.3f} s of CPU"
    return error.value


def test_a_recursive_alias_is_refused_by_parse_scenario_with_its_line():
    error = refused(lambda: wvs.parse_scenario("a: &x {b: *x}\n"), "an anchor (&x) at line 1")
    assert error.field == "scenario"


def test_a_recursive_alias_appended_to_a_shipped_scenario_is_refused_by_load_scenario(tmp_path):
    text = SCENARIOS[0].read_text()
    wvs.parse_scenario(text)  # negative control: the shipped scenario alone is read
    path = tmp_path / "appended.yaml"
    path.write_text(text + "x: &a [*a]\n")
    error = refused(lambda: wvs.load_scenario(str(path)), "an anchor (&a)")
    assert error.field == str(path)
    for regression in sorted(REGRESSIONS.glob("*.yaml")):
        refused(lambda: wvs.load_scenario(str(regression)))


def test_a_scenario_dict_that_json_cannot_write_is_refused():
    base = {"dt": 0.01, "duration": 1}
    cycle = dict(base)
    cycle["object"] = cycle  # a dict that holds itself: the dict's own recursive alias
    refused(lambda: wvs.scenario(cycle), "scenario")
    deep = dict(base)
    inner = deep
    for _ in range(100000):
        inner["x"] = {}
        inner = inner["x"]
    refused(lambda: wvs.scenario(deep), "scenario")
    points = 0
    for _ in range(18):  # lists 18 deep under object.points: past the bound of 16
        points = [points]
    nested = dict(base, object={"points": points})
    refused(lambda: wvs.scenario(nested), "nested at most 16 deep")


def test_step_refuses_a_request_over_the_point_bound_in_under_a_second():
    request = load_json(EXAMPLES[0])
    request["points"] = [request["points"][0]] * (MAX_POINTS + 1)
    error = refused(lambda: wvs.step(request), "points: expected at most 100000 points, got 100001 points")
    assert error.field == "points"


def test_step_refuses_a_request_that_holds_itself_or_nests_too_deep():
    request = load_json(EXAMPLES[0])
    request["weighting"] = request
    refused(lambda: wvs.step(request), "request")
    deep = load_json(EXAMPLES[0])
    inner = deep
    for _ in range(100000):
        inner["x"] = {}
        inner = inner["x"]
    refused(lambda: wvs.step(deep), "request")
    nested = load_json(EXAMPLES[0])
    nested["s_star_dot"] = [[[[[[[[[[[[[[[[[0]]]]]]]]]]]]]]]]]
    refused(lambda: wvs.step(nested), "input: expected objects and arrays nested at most 16 deep")


def test_the_bad_depth_message_of_step_is_the_laws():
    request = load_json(EXAMPLES[0])
    request["points"][3]["Z"] = -1.0
    by_step = refused(lambda: wvs.step(request))
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    arguments["depths"] = np.array(arguments["depths"], dtype=float)
    arguments["depths"][3] = -1.0
    with pytest.raises(wvs.InvalidInput) as by_law:
        law.compute(**arguments)
    assert str(by_step) == str(by_law.value) == "points[3].Z: expected a finite depth > 0, got -1"


def test_numbers_in_messages_are_written_in_their_shortest_form():
    # 17 significant digits wrote 0.7 as 0.69999999999999996; std::to_string wrote -1 as -1.000000.
    scenario = {"dt": 0.7, "duration": 0.5, "camera": {"fx": 500, "width": 500, "height": 500},
                "object": {"points": [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0.05]]},
                "reference_pose": {"translation": [0, 0, 1]}}
    error = refused(lambda: wvs.scenario(scenario))
    assert str(error) == "dt: expected at most the duration (0.5 s), got 0.7"
    scenario["dt"] = -1
    assert str(refused(lambda: wvs.scenario(scenario))) == "dt: expected a finite number > 0, got -1"


def test_bytes_of_a_file_that_are_not_utf8_reach_python_as_invalid_input(tmp_path):
    # The unknown key is quoted in the message; its bytes are not UTF-8.
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"dt: 0.01\nduration: 1\nd\xe9lai: 2\n")
    error = refused(lambda: wvs.load_scenario(str(path)), "unknown key", "\ufffd")
    assert error.field == "d\ufffdlai"
