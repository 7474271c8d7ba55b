# Tests of `wvs verify` (exit codes 0 pass / 1 fail / 2 bad input, summary, JSON, sweep). Included
# from tests/cli/cli_tests.cmake. Every test writes its own files (named after the test): ctest -j.

set(WVS_VERIFY_DIR ${CMAKE_CURRENT_BINARY_DIR}/verify-cli)
set(WVS_SCENARIOS ${PROJECT_SOURCE_DIR}/scenarios)

# A short copy of a shipped scenario (2 s at dt = 0.02 s) so that each test takes well under a second.
function(wvs_verify_test name scenario command)
  set(dir ${WVS_VERIFY_DIR}/${name})
  set(yaml ${dir}/${scenario}.yaml)
  add_test(NAME verify_cli_${name}
           COMMAND sh -c "dir=${dir}; yaml=${yaml}; mkdir -p ${dir} && sed -e 's/^duration: .*/duration: 2/' -e 's/^dt: .*/dt: 0.02/' \
${WVS_SCENARIOS}/${scenario}.yaml > ${yaml} && ${command}")
  set_tests_properties(verify_cli_${name} PROPERTIES LABELS "analysis;cli")
endfunction()

set(wvs $<TARGET_FILE:wvs>)
# In the commands, $dir is the test's own folder and $yaml its copy of the scenario.

# Pass: L-hat is the true L (closed loop = I); the W-dot ratio of the weighted laws reaches ~2
# while P8 leaves (it fails the default 0.1, see docs/verify.md), so the threshold is raised to 10.
wvs_verify_test(updated_L_passes_with_exit_0 paper-updated-L
  "out=$(${wvs} verify $yaml --quiet --no-plots --max-wdot-ratio 10 --out $dir); rc=$?; echo \"$out\"; test $rc -eq 0 && \
echo \"$out\" | grep -q '^overall: PASS' && echo \"$out\" | grep -q '^weighted-ibvs: PASS'")

# Fail: a closed-loop threshold above 1 (the value when L-hat = L) fails every law: exit 1.
wvs_verify_test(threshold_above_one_fails_with_exit_1 paper-updated-L
  "out=$(${wvs} verify $yaml --quiet --no-plots \
--min-eigenvalue 1.5 --out $dir); rc=$?; echo \"$out\"; \
test $rc -eq 1 && echo \"$out\" | grep -q '^overall: FAIL' && echo \"$out\" | grep -q 'ibvs: FAIL (closed-loop lambda_min'")

# Fail: W-dot threshold 0 fails the weighted laws (their weights change while the point leaves).
wvs_verify_test(zero_wdot_threshold_fails_the_weighted_laws paper-updated-L
  "out=$(${wvs} verify $yaml --quiet \
--no-plots --max-wdot-ratio 0 --out $dir); rc=$?; echo \"$out\"; \
test $rc -eq 1 && echo \"$out\" | grep -q '^weighted-ibvs: FAIL (W-dot ratio' && echo \"$out\" | grep -q '^ibvs: PASS'")

# JSON: the verdicts, worst values and the Eq. (8) comparison; plots are written.
wvs_verify_test(json_has_verdicts_worst_values_and_the_exact_law paper-updated-L
  "${wvs} verify $yaml --quiet --json --max-wdot-ratio 10 \
--out $dir > $dir/out.json; \
rc=$?; cat $dir/out.json; test $rc -eq 0 && \
grep -q '\"closed_loop_min_eigenvalue\": {' $dir/out.json && \
grep -q '\"rms_velocity_gap\"' $dir/out.json && \
grep -q '\"max_translation_gap\"' $dir/out.json && grep -q '\"max_rotation_gap\"' $dir/out.json && \
test -s $dir/wdot-ratio.png && \
test -s $dir/exact-law-gap-translation.png && test -s $dir/exact-law-gap-rotation.png && \
test ! -e $dir/exact-law-gap.png")

# Sweep: a table on stdout, the CSV files, exit 0.
wvs_verify_test(sweep_prints_the_table_and_writes_the_csv paper-updated-L
  "out=$(${wvs} verify --sweep $yaml --samples 4 \
--threads 2 --seed 3 --quiet --no-plots --out $dir); rc=$?; \
echo \"$out\"; test $rc -eq 0 && echo \"$out\" | grep -q '^weighted-ibvs' && \
test $(wc -l < $dir/sweep.csv) -eq 17")

# Bad input: exit 2, an empty stdout and one line on stderr giving the reason.
function(wvs_verify_bad_input name regex)
  string(REPLACE ";" " " args "${ARGN}")
  set(err ${CMAKE_CURRENT_BINARY_DIR}/verify-cli-${name}.err)
  add_test(NAME verify_cli_rejects_${name}
           COMMAND sh -c "out=$($<TARGET_FILE:wvs> verify --quiet --no-plots ${args} 2>${err}); rc=$?; \
test $rc -eq 2 && test -z \"$out\" && test $(wc -l < ${err}) -eq 1 && grep -E '${regex}' ${err}")
  set_tests_properties(verify_cli_rejects_${name} PROPERTIES LABELS "analysis;cli")
endfunction()
wvs_verify_bad_input(a_negative_wdot_threshold "error: max_wdot_ratio: expected a ratio >= 0" --max-wdot-ratio -1)
wvs_verify_bad_input(a_nan_eigenvalue_threshold "error: min_eigenvalue: expected a finite number" --min-eigenvalue nan)
wvs_verify_bad_input(a_missing_scenario "error: .*nonexistent" /nonexistent/scenario.yaml)
wvs_verify_bad_input(a_run_over_max_steps "error: dt: expected at most 100 steps" --max-steps 100)
wvs_verify_bad_input(a_sweep_over_max_steps "error: dt: expected at most 100 steps" --sweep --max-steps 100)
wvs_verify_bad_input(zero_samples "error: samples: expected at least 1" --sweep --samples 0)
add_test(NAME verify_cli_rejects_a_malformed_number
         COMMAND sh -c "$<TARGET_FILE:wvs> verify --sweep --samples many > /dev/null 2>&1; test $? -eq 2")
set_tests_properties(verify_cli_rejects_a_malformed_number PROPERTIES LABELS "analysis;cli")

# Replay: sample K of a sweep run again alone (--replay K, the sweep's own options) is the sweep's
# run: the failure class, final error and steps that sweep.csv records for (K, law) are those the
# replay prints, and its <law>.csv holds one row per step (plus the header); sweep-failed-runs.csv
# gives the command. Negative control: another sample prints another final error.
wvs_verify_test(replay_reproduces_the_outcome_the_sweep_recorded paper-zoom
  "sweep=\"verify --sweep $yaml --samples 6 --seed 1 --fixed shape\"; \
${wvs} $sweep --laws ibvs,weighted-ibvs-graceful --threads 2 --quiet --no-plots --out $dir/sweep > /dev/null && \
row=$(grep '^3,weighted-ibvs-graceful,' $dir/sweep/sweep.csv) && echo \"recorded: $row\" && \
err=$(echo \"$row\" | cut -d, -f13) && steps=$(echo \"$row\" | cut -d, -f14) && failure=$(echo \"$row\" | cut -d, -f15) && \
out=$(${wvs} $sweep --replay 3 --laws weighted-ibvs-graceful --quiet --no-plots --out $dir/sweep) && echo \"$out\" && \
echo \"$out\" | grep -qF \"weighted-ibvs-graceful: $failure (\" && echo \"$out\" | grep -qF \"final error $err, $steps steps\" && \
test $(wc -l < $dir/sweep/replay-3/weighted-ibvs-graceful.csv) -eq $((steps + 1)) && \
test $(wc -l < $dir/sweep/replay-3/replay-weighted-ibvs-graceful.csv) -eq $((steps + 1)) && \
test -s $dir/sweep/replay-3/report.md && test -s $dir/sweep/replay-3/metrics.json && \
other=$(${wvs} $sweep --replay 4 --laws weighted-ibvs-graceful --quiet --no-plots --out $dir/sweep) && \
! echo \"$other\" | grep -qF \"final error $err,\" && \
head -1 $dir/sweep/sweep-failed-runs.csv | grep -q ',replay$'")
wvs_verify_bad_input(a_replay_index_past_the_samples "error: --replay: expected a sample of the sweep, in \\[0, 4\\)" --sweep --samples 4 --replay 4)
wvs_verify_bad_input(a_negative_replay_index "error: --replay: expected a sample of the sweep, in \\[0, 100\\)" --sweep --replay -1)
wvs_verify_bad_input(a_replay_of_an_unknown_law "error: --laws: expected names among" --sweep --replay 0 --laws ibvs,no-such-law)
wvs_verify_bad_input(a_replay_without_its_sweep "error: --replay: expected with --sweep" --replay 0)
add_test(NAME verify_cli_rejects_a_malformed_replay_index
         COMMAND sh -c "$<TARGET_FILE:wvs> verify --sweep --replay three > /dev/null 2>&1; test $? -eq 2")
set_tests_properties(verify_cli_rejects_a_malformed_replay_index PROPERTIES LABELS "analysis;cli")

# docs/arena.md, "The table": paper-zoom seed 1 sample 67, the replay that showed the weights' basin
# cost to be numerical. Its last point in view (u = 475 of 500) had a weight of 1.5e-152, whose
# square underflowed, and weighted-ibvs-graceful stopped at t = 3.62 s ("W L-hat is zero: no feature
# carries weight") while ibvs-graceful servoed that point and recovered. Since faded weights are
# rescaled (3a4a8de) the weighted law does what the unweighted graceful law does on this variant:
# the same outcome, and never that stop (fails on 2b9802a). The outcome itself is not pinned: the
# variant sits at the edge of the basin, and the sanitizer build's clang -O1 rounding sends both laws
# out of view at 3.33 s where GCC's Release build keeps both stable.
add_test(NAME verify_cli_a_point_whose_weight_underflows_is_still_servoed
         COMMAND sh -c "out=${WVS_VERIFY_DIR}/faded-weight; rm -rf $out && \
$<TARGET_FILE:wvs> verify --sweep ${WVS_SCENARIOS}/paper-zoom.yaml --samples 200 --seed 1 --fixed shape --replay 67 \
--laws ibvs-graceful,weighted-ibvs-graceful --no-plots --out $out > $out.txt 2>&1; rc=$?; cat $out.txt; \
unweighted=$(sed -n 's/^ibvs-graceful: \\([a-z-]*\\) .*/\\1/p' $out.txt); \
weighted=$(sed -n 's/^weighted-ibvs-graceful: \\([a-z-]*\\) .*/\\1/p' $out.txt); echo \"outcomes: $unweighted $weighted\"; \
test $rc -eq 0 && test -n \"$unweighted\" && test \"$unweighted\" = \"$weighted\" && ! grep -q 'no feature carries weight' $out.txt")
set_tests_properties(verify_cli_a_point_whose_weight_underflows_is_still_servoed PROPERTIES LABELS "analysis;cli" TIMEOUT 120)
