# Tests of `wvs simulate`: the default scenario runs and prints its output folder; the files of the
# report are written; bad input exits non-zero with one line naming the field.
set(WVS_SCENARIOS ${PROJECT_SOURCE_DIR}/scenarios)

add_test(NAME cli_simulate_runs_the_default_scenario_and_prints_the_output_folder
         COMMAND sh -c "$<TARGET_FILE:wvs> simulate --no-plots --quiet --out sim-default > out-sim-default.txt && \
grep -q 'output: sim-default' out-sim-default.txt && test -s sim-default/metrics.json && test -s sim-default/report.md && \
grep -q '\"max_step_change_at_dt_over_10\"' sim-default/metrics.json")
set_tests_properties(cli_simulate_runs_the_default_scenario_and_prints_the_output_folder PROPERTIES LABELS cli
                     ENVIRONMENT WVS_SOURCE_DIR=${PROJECT_SOURCE_DIR})

add_test(NAME cli_simulate_writes_csv_plots_and_a_report_that_embeds_them
         COMMAND sh -c "$<TARGET_FILE:wvs> simulate ${WVS_SCENARIOS}/paper-constant-L.yaml --laws ibvs,weighted-ibvs \
--quiet --out sim-plots > /dev/null && test -s sim-plots/ibvs.csv && test -s sim-plots/weighted-ibvs.csv && \
test -s sim-plots/weighted-ibvs-velocity.png && test -s sim-plots/ibvs-image.png && \
grep -q 'weighted-ibvs-velocity.png' sim-plots/report.md")
set_tests_properties(cli_simulate_writes_csv_plots_and_a_report_that_embeds_them PROPERTIES LABELS cli)

# Bad input: non-zero exit, one line on stderr naming the problem.
function(wvs_cli_simulate_rejects name yaml_edit field)
  add_test(NAME cli_simulate_rejects_${name}
           COMMAND sh -c "sed '${yaml_edit}' ${WVS_SCENARIOS}/paper-constant-L.yaml > bad-${name}.yaml && \
! cmp -s bad-${name}.yaml ${WVS_SCENARIOS}/paper-constant-L.yaml && \
! $<TARGET_FILE:wvs> simulate bad-${name}.yaml --no-plots --quiet --out sim-bad-${name} > out-sim-${name}.txt 2> err-sim-${name}.txt && \
test $(wc -l < err-sim-${name}.txt) -eq 1 && grep -F '${field}' err-sim-${name}.txt")
  set_tests_properties(cli_simulate_rejects_${name} PROPERTIES LABELS cli)
endfunction()
wvs_cli_simulate_rejects(an_unknown_key "s/^duration:/durration:/" "durration")
wvs_cli_simulate_rejects(a_zero_dt "s/^dt: 0.01/dt: 0/" "dt")
wvs_cli_simulate_rejects(a_missing_reference_pose "/^reference_pose:/d" "reference_pose")

add_test(NAME cli_simulate_rejects_a_non_positive_dt_override
         COMMAND sh -c "! $<TARGET_FILE:wvs> simulate ${WVS_SCENARIOS}/paper-constant-L.yaml --dt -1 --no-plots --quiet \
--out sim-bad-dt 2> err-sim-bad-dt.txt && grep -F -- '--dt' err-sim-bad-dt.txt")
set_tests_properties(cli_simulate_rejects_a_non_positive_dt_override PROPERTIES LABELS cli)

add_test(NAME cli_simulate_rejects_an_unknown_law
         COMMAND sh -c "! $<TARGET_FILE:wvs> simulate ${WVS_SCENARIOS}/paper-constant-L.yaml --laws ibvs,pbvs --no-plots \
--quiet --out sim-bad-law 2> err-sim-bad-law.txt && grep -F 'pbvs' err-sim-bad-law.txt")
set_tests_properties(cli_simulate_rejects_an_unknown_law PROPERTIES LABELS cli)

# A key given twice (yaml-cpp would silently read the first) is refused with its line.
wvs_cli_simulate_rejects(a_duplicate_key "s/^dt: 0.01/dt: 0.01\\ndt: 0.001/" "again at line")

# A run that could never finish is refused at once, naming the step count; --max-steps raises it.
add_test(NAME cli_simulate_refuses_a_run_of_too_many_steps
         COMMAND sh -c "! $<TARGET_FILE:wvs> simulate ${WVS_SCENARIOS}/paper-constant-L.yaml --dt 1e-9 --no-plots --quiet \
--out sim-too-many 2> err-sim-too-many.txt && test $(wc -l < err-sim-too-many.txt) -eq 1 && \
grep -F 'steps' err-sim-too-many.txt && test ! -e sim-too-many/ibvs.csv")
set_tests_properties(cli_simulate_refuses_a_run_of_too_many_steps PROPERTIES LABELS cli TIMEOUT 20)
add_test(NAME cli_simulate_refuses_the_dt_over_10_run_over_max_steps
         COMMAND sh -c "! $<TARGET_FILE:wvs> simulate ${WVS_SCENARIOS}/paper-constant-L.yaml --max-steps 5000 --no-plots \
--quiet --out sim-max-steps 2> err-sim-max-steps.txt && grep -F 'dt / 10' err-sim-max-steps.txt")
set_tests_properties(cli_simulate_refuses_the_dt_over_10_run_over_max_steps PROPERTIES LABELS cli TIMEOUT 20)
