# Tests of `wvs tune` (exit codes, summary, JSON, plots). Included from tests/CMakeLists.txt
# inside if(WVS_BUILD_ANALYSIS).

set(WVS_TUNE_OUT ${CMAKE_CURRENT_BINARY_DIR}/tune-cli-out)

# Good input: the paper's case (alpha = 0.1, beta = 0.2, [0, 500]) and its check of n = m = 3.
add_test(NAME tune_cli_paper_case_exits_zero COMMAND $<TARGET_FILE:wvs> tune --no-plots)
add_test(NAME tune_cli_paper_case_reports_the_exact_pair_and_that_3_3_fails
         COMMAND $<TARGET_FILE:wvs> tune --no-plots)
set_tests_properties(tune_cli_paper_case_reports_the_exact_pair_and_that_3_3_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "exact pair[^\n]*n = 2\\.646[0-9]*, m = 2\\.714[0-9]*.*check n = 3, m = 3: does NOT satisfy"
  FAIL_REGULAR_EXPRESSION "error")
add_test(NAME tune_cli_check_of_4_4_passes COMMAND $<TARGET_FILE:wvs> tune --check 4,4 --no-plots)
set_tests_properties(tune_cli_check_of_4_4_passes PROPERTIES
  PASS_REGULAR_EXPRESSION "check n = 4, m = 4: satisfies")
add_test(NAME tune_cli_integer_gives_4_4 COMMAND $<TARGET_FILE:wvs> tune --integer --no-plots)
set_tests_properties(tune_cli_integer_gives_4_4 PROPERTIES
  PASS_REGULAR_EXPRESSION "optimized \\(integer\\): *n = 4, m = 4")
add_test(NAME tune_cli_json_has_exact_optimized_and_check
         COMMAND $<TARGET_FILE:wvs> tune --alpha 0.1 --beta 0.2 --range 0,500 --json --no-plots)
set_tests_properties(tune_cli_json_has_exact_optimized_and_check PROPERTIES
  PASS_REGULAR_EXPRESSION "\"check\": {.*\"gamma_at_beta\": 0\\.83.*\"gamma_at_half_beta\": 0\\.003.*\"satisfies\": false.*\"exact\": {.*\"m\": 2\\.71.*\"n\": 2\\.64.*\"optimized\": {.*\"objective\":.*\"status\": \"XTOL_REACHED\""
  FAIL_REGULAR_EXPRESSION "error")
add_test(NAME tune_cli_writes_both_plots
         COMMAND $<TARGET_FILE:wvs> tune --objective widest_flat_top --integer --out ${WVS_TUNE_OUT})
set_tests_properties(tune_cli_writes_both_plots PROPERTIES
  PASS_REGULAR_EXPRESSION "plot: [^\n]*gamma\\.png\nplot: [^\n]*region\\.png"
  FAIL_REGULAR_EXPRESSION "error")

# Bad input: non-zero exit, an empty stdout and one line on stderr that gives the reason (an
# extended regex, grep -E). Files are named after the test so that ctest -j cannot mix them up.
function(wvs_tune_bad_input name regex)
  string(REPLACE ";" " " args "${ARGN}")
  set(err ${CMAKE_CURRENT_BINARY_DIR}/tune-cli-${name}.err)
  add_test(NAME tune_cli_rejects_${name}
           COMMAND sh -c "out=$($<TARGET_FILE:wvs> tune --no-plots ${args} 2>${err}); rc=$?; \
test $rc -ne 0 && test -z \"$out\" && test $(wc -l < ${err}) -eq 1 && grep -E '${regex}' ${err}")
  set_tests_properties(tune_cli_rejects_${name} PROPERTIES LABELS "analysis;cli")
endfunction()
wvs_tune_bad_input(alpha_at_one_half "error: alpha: expected a number in [(]0, 0[.]5[)], got 0[.]5" --alpha 0.5)
wvs_tune_bad_input(alpha_nan "error: alpha: expected a number in \\(0, 0\\.5\\), got nan" --alpha nan)
wvs_tune_bad_input(beta_zero "error: beta: expected a number in \\(0, 0\\.5\\)" --beta 0)
wvs_tune_bad_input(empty_range "error: x_max: expected a number > x_min" --range 500,500)
wvs_tune_bad_input(inverted_range "error: x_max: expected a number > x_min" --range 500,0)
wvs_tune_bad_input(malformed_range "error: --range: expected X_MIN,X_MAX" --range 0-500)
wvs_tune_bad_input(malformed_check "error: --check: expected N,M" --check 3)
wvs_tune_bad_input(non_positive_check "error: n: expected a positive number" --check 0,3)
wvs_tune_bad_input(infeasible_integer_request "error: integer: expected an integer pair in \\[1, 3\\]\\^2"
                   --integer --max-order 3)
# The list is what --objective accepts, basin included (one table for both).
wvs_tune_bad_input(unknown_objective
                   "error: --objective: expected one of gentlest_transition, widest_flat_top, basin, got .fastest."
                   --objective fastest)

set_tests_properties(
  tune_cli_paper_case_exits_zero tune_cli_paper_case_reports_the_exact_pair_and_that_3_3_fails
  tune_cli_check_of_4_4_passes tune_cli_integer_gives_4_4 tune_cli_json_has_exact_optimized_and_check
  tune_cli_writes_both_plots
  PROPERTIES LABELS "analysis;cli")

# --objective basin: the evaluations CSV, the references, and the unweighted law refused by name.
add_test(NAME cli_tune_basin_writes_the_evaluations_and_the_references
         COMMAND sh -c "rm -rf tune-basin && $<TARGET_FILE:wvs> tune --objective basin \
--scenario ${PROJECT_SOURCE_DIR}/scenarios/paper-zoom.yaml --samples 4 --evaluations 3 --out tune-basin --quiet > basin.txt && \
grep -q '^tuned' basin.txt && grep -q '^n = m = 4' basin.txt && test -s tune-basin/basin.png && \
test $(wc -l < tune-basin/basin-evaluations.csv) -eq 6")
set_tests_properties(cli_tune_basin_writes_the_evaluations_and_the_references PROPERTIES LABELS cli)
# --holdout-seed: the answer against each reference on variants of another seed; the sweep's own
# seed is refused by name (the choice saw those variants).
add_test(NAME cli_tune_basin_compares_on_held_out_variants
         COMMAND sh -c "$<TARGET_FILE:wvs> tune --objective basin --scenario ${PROJECT_SOURCE_DIR}/scenarios/paper-zoom.yaml --samples 4 --evaluations 2 --holdout-seed 2 --no-plots --out tune-holdout --quiet > holdout.txt && grep -q '^held out (seed 2, 4 variants no choice saw)' holdout.txt && test $(grep -c '^  vs .*sign test p = ' holdout.txt) -eq 2 && ! $<TARGET_FILE:wvs> tune --objective basin --samples 4 --evaluations 2 --seed 3 --holdout-seed 3 --quiet 2> err-holdout.txt && grep -q 'holdout_seed' err-holdout.txt")
set_tests_properties(cli_tune_basin_compares_on_held_out_variants PROPERTIES LABELS cli)
add_test(NAME cli_tune_basin_refuses_an_unweighted_law
         COMMAND sh -c "! $<TARGET_FILE:wvs> tune --objective basin --law ibvs --quiet > out-basin.txt 2> err-basin.txt && \
test ! -s out-basin.txt && grep -F 'law: expected a weighted law' err-basin.txt")
set_tests_properties(cli_tune_basin_refuses_an_unweighted_law PROPERTIES LABELS cli)
