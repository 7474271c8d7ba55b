# Tests of the robot section in the wvs program (docs/simulate.md) and of `wvs verify --margins`
# (docs/verify.md). Included from tests/cli/cli_tests.cmake; every test writes its own files.
set(WVS_ROBOT_DIR ${CMAKE_CURRENT_BINARY_DIR}/robot-cli)
set(WVS_SCENARIOS ${PROJECT_SOURCE_DIR}/scenarios)

# wvs_robot_test(name command): $dir is the test's own folder, $yaml a 2 s copy of the robot scenario.
function(wvs_robot_test name command)
  set(dir ${WVS_ROBOT_DIR}/${name})
  add_test(NAME robot_cli_${name}
           COMMAND sh -c "dir=${dir}; yaml=${dir}/robot.yaml; mkdir -p ${dir} && \
sed -e 's/^duration: .*/duration: 2/' ${WVS_SCENARIOS}/paper-robot-constant-L.yaml > $yaml && ${command}")
  set_tests_properties(robot_cli_${name} PROPERTIES LABELS "analysis;cli")
endfunction()

set(wvs $<TARGET_FILE:wvs>)

# simulate: the CSV has the commanded twist, then after the ideal loop's columns the applied twist,
# the latency (two frames of 0.04 s at least once) and the lost points.
wvs_robot_test(simulate_writes_the_applied_twist_and_the_latency
  "${wvs} simulate $yaml --laws ibvs --no-plots --quiet --out $dir > /dev/null && \
head -1 $dir/ibvs.csv | grep -q '^t,vx,vy,vz,wx,wy,wz,.*,vx_applied,vy_applied,vz_applied,wx_applied,wy_applied,wz_applied,latency,dropped$' && \
cut -d, -f53 $dir/ibvs.csv | grep -qx '0.08'")

# simulate: what the run was made with is in what it wrote: the robot's settings and the control
# options in report.md and metrics.json; an ideal-loop scenario with default options has neither.
wvs_robot_test(simulate_records_the_robot_settings
  "${wvs} simulate $yaml --laws ibvs --no-plots --quiet --out $dir > /dev/null && grep -q '^| robot: latency | 2 frames |$' $dir/report.md && grep -q '^| robot: velocity limits (vx..wz) | 0.3000, 0.3000' $dir/report.md && grep -q '\"latency_frames\": 2' $dir/metrics.json && grep -q '\"camera_period\": 0.04' $dir/metrics.json && ${wvs} simulate ${WVS_SCENARIOS}/paper-zoom.yaml --laws ibvs --no-plots --quiet --out $dir/ideal > /dev/null && ! grep -q 'robot' $dir/ideal/report.md $dir/ideal/metrics.json && ! grep -q 'smooth' $dir/ideal/report.md && \
sed -e 's/^  lambda: 1.0/  lambda: {at_zero: 4, at_infinity: 0.4, slope_at_zero: 30}\\n  smooth_start: {mu: 4}/' \
${WVS_SCENARIOS}/paper-zoom.yaml > $dir/control.yaml && \
${wvs} simulate $dir/control.yaml --laws ibvs --no-plots --quiet --out $dir/control > /dev/null && \
grep -q '^| adaptive gain | lambda(0) = 4.0000, lambda(inf) = 0.4000' $dir/control/report.md && \
grep -q '^| smooth start | mu = 4.0000 1/s |$' $dir/control/report.md && grep -q '\"at_infinity\": 0.4' $dir/control/metrics.json")

# margins (on the whole scenario: a 2 s copy ends in the middle of the push, and no run converges):
# the table names each law with its two margins; exit 0; with --no-plots it writes no file and says so.
wvs_robot_test(margins_print_the_table
  "out=$(${wvs} verify --margins ${WVS_SCENARIOS}/paper-robot-constant-L.yaml --quiet --no-plots --threads 2 --out $dir); rc=$?; echo \"$out\"; test $rc -eq 0 && \
echo \"$out\" | grep -q '^margins of paper-robot-constant-L (lambda 1 1/s, latency 2 frames, camera period 0.04 s' && \
echo \"$out\" | grep -Eq '^weighted-invariant +[0-9.]+ \\(unstable at [0-9.]+\\) +[0-9]+ \\(unstable at [0-9]+\\)$' && \
echo \"$out\" | tail -1 | grep -qx 'output: nothing written'")

# margins, JSON: the documented shape, and one PNG map per law.
wvs_robot_test(margins_json_has_the_margins_the_map_and_the_plots
  "${wvs} verify --margins ${WVS_SCENARIOS}/paper-robot-constant-L.yaml --quiet --json --threads 2 --out $dir > $dir/out.json; rc=$?; cat $dir/out.json; \
test $rc -eq 0 && grep -q '\"max_lambda\": [0-9]' $dir/out.json && grep -q '\"max_latency_frames\": [0-9]' $dir/out.json && \
grep -q '\"map\": \\[' $dir/out.json && grep -q '\"scenario\": \"paper-robot-constant-L\"' $dir/out.json && \
test -s $dir/margins-ibvs.png && test -s $dir/margins-weighted-invariant.png")

# verify with a robot: the delayed-loop radius is reported for every law.
wvs_robot_test(verify_reports_the_delayed_loop_radius
  "out=$(${wvs} verify $yaml --quiet --no-plots --out $dir); echo \"$out\"; \
test $(echo \"$out\" | grep -c '^  delayed-loop radius  *0\\.[0-9]') -eq 4")

# Nonsense in the robot section: exit 2, one line naming the key, no CSV written.
function(wvs_robot_rejects name yaml_edit field)
  set(dir ${WVS_ROBOT_DIR}/rejects-${name})
  add_test(NAME robot_cli_rejects_${name}
           COMMAND sh -c "mkdir -p ${dir} && sed '${yaml_edit}' ${WVS_SCENARIOS}/paper-robot-constant-L.yaml > ${dir}/bad.yaml && \
! cmp -s ${dir}/bad.yaml ${WVS_SCENARIOS}/paper-robot-constant-L.yaml && \
$<TARGET_FILE:wvs> simulate ${dir}/bad.yaml --no-plots --quiet --out ${dir}/out > ${dir}/stdout.txt 2> ${dir}/err.txt; \
test $? -eq 2 && test $(wc -l < ${dir}/err.txt) -eq 1 && grep -F '${field}' ${dir}/err.txt && test ! -e ${dir}/out/ibvs.csv")
  set_tests_properties(robot_cli_rejects_${name} PROPERTIES LABELS "analysis;cli")
endfunction()
wvs_robot_rejects(a_camera_period_off_the_control_period "s/camera_period: 0.04/camera_period: 0.045/" "robot.camera_period")
wvs_robot_rejects(a_fractional_latency "s/latency_frames: 2 /latency_frames: 2.5 /" "robot.latency_frames")
wvs_robot_rejects(a_zero_velocity_limit "s/max_velocity: \\[0.3,/max_velocity: [0,/" "robot.max_velocity[0]")
wvs_robot_rejects(a_certain_dropout "s/dropout_probability: 0 /dropout_probability: 1 /" "robot.dropout_probability")
wvs_robot_rejects(an_unknown_robot_key "s/time_constant:/time_konstant:/" "robot.time_konstant")

# margins, bad input: exit 2, nothing on stdout, one line naming the option.
function(wvs_margins_rejects name regex)
  string(REPLACE ";" " " args "${ARGN}")
  set(err ${WVS_ROBOT_DIR}/margins-rejects-${name}.err)
  add_test(NAME robot_cli_margins_reject_${name}
           COMMAND sh -c "mkdir -p ${WVS_ROBOT_DIR} && out=$($<TARGET_FILE:wvs> verify --margins --quiet --no-plots ${args} 2>${err}); rc=$?; \
test $rc -eq 2 && test -z \"$out\" && test $(wc -l < ${err}) -eq 1 && grep -E '${regex}' ${err}")
  set_tests_properties(robot_cli_margins_reject_${name} PROPERTIES LABELS "analysis;cli")
endfunction()
wvs_margins_rejects(a_zero_resolution "error: lambda_resolution: expected a relative resolution > 0" --lambda-resolution 0)
wvs_margins_rejects(a_nan_resolution "error: lambda_resolution: expected a finite number" --lambda-resolution nan)
wvs_margins_rejects(margins_and_sweep_together "error: --margins: expected either --sweep or --margins" --sweep)
