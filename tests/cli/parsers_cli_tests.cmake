# Issue 22: inputs that once crashed every tool (a recursive YAML alias: exit 139) or ended in an
# unnamed error (a 10^6-point `wvs step` request: std::bad_alloc after 10 s and 1.5 GB) are
# refused with exit 2 and one line, in under a second (tests/cli/refuses.py checks all four).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  set(WVS_REFUSES ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/refuses.py $<TARGET_FILE:wvs>)
  set(WVS_YAML_REGRESSIONS ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/scenario)
  # wvs_cli_refuses(name expected-words [--stdin FILE] [--make KIND FILE] -- wvs arguments...)
  function(wvs_cli_refuses name expected)
    add_test(NAME cli_refuses_${name} COMMAND ${WVS_REFUSES} "${expected}" ${ARGN})
    # Under the sanitizers the CPU bound is 3 s, the instrumentation's cost (refuses.py says why).
    set(factor 1)
    if(WVS_SANITIZE)
      set(factor 3)
    endif()
    set_tests_properties(cli_refuses_${name} PROPERTIES LABELS cli
                         ENVIRONMENT "WVS_SOURCE_DIR=${PROJECT_SOURCE_DIR};WVS_REFUSAL_CPU_FACTOR=${factor}")
  endfunction()
  set(alias_words "expected a scenario in plain YAML (docs/simulate.md), got an anchor (&x) at line 1")
  wvs_cli_refuses(a_recursive_alias_in_simulate "${alias_words}" -- simulate ${WVS_YAML_REGRESSIONS}/recursive-alias-map.yaml --no-plots --out cli-refuses-out)
  wvs_cli_refuses(a_recursive_alias_in_verify "${alias_words}" -- verify ${WVS_YAML_REGRESSIONS}/recursive-alias-map.yaml)
  wvs_cli_refuses(a_recursive_alias_in_tune "${alias_words}" -- tune --objective basin --scenario ${WVS_YAML_REGRESSIONS}/recursive-alias-map.yaml --no-plots)
  wvs_cli_refuses(a_recursive_alias_on_standard_input "${alias_words}"
                  --stdin ${WVS_YAML_REGRESSIONS}/recursive-alias-map.yaml -- simulate /dev/stdin --no-plots --out cli-refuses-out)
  wvs_cli_refuses(a_recursive_alias_appended_to_a_shipped_scenario "got an anchor (&a) at line"
                  -- verify ${WVS_YAML_REGRESSIONS}/recursive-alias-list-after-a-scenario.yaml)
  wvs_cli_refuses(a_billion_laughs "got an anchor (&l0) at line 1" -- simulate ${WVS_YAML_REGRESSIONS}/billion-laughs.yaml --no-plots --out cli-refuses-out)
  wvs_cli_refuses(a_deep_yaml_nesting "nested at most 16 deep" -- simulate ${WVS_YAML_REGRESSIONS}/deep-flow-nesting.yaml --no-plots --out cli-refuses-out)
  wvs_cli_refuses(a_million_point_request_on_standard_input
                  "wvs step: error: input: expected a request of at most 16777216 bytes, got 16777217 bytes"
                  --make million-points million-points.json --stdin million-points.json -- step)
  wvs_cli_refuses(a_request_over_the_point_bound "wvs step: error: points: expected at most 100000 points, got 100001 points"
                  --make points-over-bound points-over-bound.json -- step --input points-over-bound.json)
  wvs_cli_refuses(a_deep_json_nesting "input: expected objects and arrays nested at most 16 deep, got deeper"
                  -- step --input ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/step/deep-nesting.json)
  wvs_cli_refuses(a_non_finite_tune_range "--range: expected X_MIN,X_MAX (two finite numbers), got 'nan,500'"
                  -- tune --range nan,500 --no-plots)
endif()
# A key with a newline: the message escapes it and stays one line.
if(Python3_Interpreter_FOUND)
  wvs_cli_refuses(a_newline_in_a_key "unknown key 'dt\\nduration'" -- simulate ${WVS_YAML_REGRESSIONS}/newline-in-a-key.yaml --no-plots --out cli-refuses-out)
endif()
