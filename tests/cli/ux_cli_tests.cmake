# What a new user meets (issue 29): output folders that never mix two runs, replays under their
# sweep's folder with hints that run as printed, console tables padded to their widest cell,
# progress lines only on a terminal, and reports that say only what the measure can say.
# Included from tests/cli/cli_tests.cmake; every test works in its own folder (ctest -j).
set(WVS_UX_DIR ${CMAKE_CURRENT_BINARY_DIR}/ux-cli)
set(WVS_SCENARIOS ${PROJECT_SOURCE_DIR}/scenarios)

# wvs_ux_test(name scenario command): $dir is the test's own (emptied) folder, $yaml a 2 s copy of
# the scenario at dt = 0.02 s, $wvs the program.
function(wvs_ux_test name scenario command)
  set(dir ${WVS_UX_DIR}/${name})
  add_test(NAME ux_cli_${name}
           COMMAND sh -c "dir=${dir}; yaml=${dir}/${scenario}.yaml; wvs=$<TARGET_FILE:wvs>; rm -rf ${dir} && mkdir -p ${dir} && \
sed -e 's/^duration: .*/duration: 2/' -e 's/^dt: .*/dt: 0.02/' ${WVS_SCENARIOS}/${scenario}.yaml > $yaml && ${command}")
  set_tests_properties(ux_cli_${name} PROPERTIES LABELS "analysis;cli")
endfunction()

# Another command into a folder holding a run is refused (exit 2, one line naming --out and that
# run), nothing of it written; --force replaces that run: its files are gone (negative control: they
# were there), the user's file stays; the same command again replaces its own run and says so.
wvs_ux_test(a_folder_holding_another_run_is_refused_and_force_replaces_it paper-constant-L
  "$wvs simulate $yaml --laws ibvs --no-plots --quiet --out $dir/out > /dev/null && test -s $dir/out/ibvs.csv && \
echo mine > $dir/out/notes.txt && \
! $wvs simulate $yaml --laws weighted-ibvs --no-plots --quiet --out $dir/out > $dir/stdout.txt 2> $dir/err.txt && \
cat $dir/err.txt && test $(wc -l < $dir/err.txt) -eq 1 && test ! -s $dir/stdout.txt && \
grep -qF -- \"--out: expected a new or empty folder\" $dir/err.txt && grep -qF -- '--laws ibvs ' $dir/err.txt && \
test ! -e $dir/out/weighted-ibvs.csv && \
$wvs simulate $yaml --laws weighted-ibvs --no-plots --quiet --out $dir/out --force > $dir/forced.txt && cat $dir/forced.txt && \
test ! -e $dir/out/ibvs.csv && test -s $dir/out/weighted-ibvs.csv && grep -qx mine $dir/out/notes.txt && \
grep -q 'replaced (--force) the run of' $dir/forced.txt && ! grep -q '\"ibvs\"' $dir/out/metrics.json && \
$wvs simulate $yaml --laws weighted-ibvs --no-plots --quiet --out $dir/out > $dir/again.txt && \
grep -q 'replaced the earlier run of this command' $dir/again.txt && test -s $dir/out/weighted-ibvs.csv")

# A replay lands under its sweep's folder, and the hint the sweep prints and every row of
# sweep-failed-runs.csv run as printed: they start with the program as it was typed and carry the
# sweep's --out. The first failed run's command is run from the CSV itself.
wvs_ux_test(replays_land_under_the_sweep_folder_and_their_printed_commands_run paper-zoom
  "cd $dir && $wvs verify --sweep paper-zoom.yaml --samples 6 --threads 2 --laws ibvs,weighted-ibvs --quiet --no-plots \
--out my-sweep > sweep.txt && cat sweep.txt && grep -qF \"replay a variant K as a full run, into my-sweep/replay-K\" sweep.txt && \
grep -qF \"$wvs verify --sweep paper-zoom.yaml --samples 6 --seed 1 --out my-sweep --replay K --laws LAW\" sweep.txt && \
test $(wc -l < my-sweep/sweep-failed-runs.csv) -ge 2 && \
replay=$(sed -n '2p' my-sweep/sweep-failed-runs.csv | sed 's/.*,\"\\(.*\\)\"$/\\1/') && echo \"replay: $replay\" && \
case \"$replay\" in \"$wvs verify --sweep\"*) ;; *) exit 1;; esac && \
sh -c \"$replay --quiet --no-plots\" > replay.txt && cat replay.txt && \
k=$(echo \"$replay\" | sed 's/.*--replay \\([0-9]*\\).*/\\1/') && test -s my-sweep/replay-$k/report.md && \
grep -q \"^output: my-sweep/replay-$k\" replay.txt && test ! -e wvs-output")

# Console tables are padded to their widest cell: the longest law names do not run together.
wvs_ux_test(sweep_tables_keep_long_law_names_apart paper-zoom
  "$wvs verify --sweep $yaml --samples 2 --threads 2 --laws weighted-invariant-continuous,weighted-ibvs-continuous,invariant-graceful \
--quiet --no-plots --out $dir/out > $dir/table.txt && cat $dir/table.txt && \
! grep -Eq 'continuous(weighted|invariant)|graceful(weighted|invariant)' $dir/table.txt && \
grep -Eq '^ *amplitude +weighted-invariant-continuous +weighted-ibvs-continuous +invariant-graceful$' $dir/table.txt && \
grep -Eq '^weighted-invariant-continuous +[0-9]+ +[0-9]+' $dir/table.txt")

# Off a terminal (stderr a file, as in CI) the progress is one summary line, not carriage-return
# updates (a full 10 s scenario, which runs long enough to print progress on a terminal).
add_test(NAME ux_cli_progress_off_a_terminal_is_one_summary_line
         COMMAND sh -c "rm -rf ${WVS_UX_DIR}/progress && $<TARGET_FILE:wvs> simulate ${WVS_SCENARIOS}/paper-constant-L.yaml \
--no-plots --out ${WVS_UX_DIR}/progress > /dev/null 2> ${WVS_UX_DIR}/progress.err && cat ${WVS_UX_DIR}/progress.err && \
test $(wc -l < ${WVS_UX_DIR}/progress.err) -eq 1 && ! grep -q \"$(printf '\\r')\" ${WVS_UX_DIR}/progress.err && \
grep -Eq '^wvs simulate: 8 closed-loop runs of 10 s in [0-9.]+ s$' ${WVS_UX_DIR}/progress.err")
set_tests_properties(ux_cli_progress_off_a_terminal_is_one_summary_line PROPERTIES LABELS "analysis;cli")

# With a robot's camera the dt : dt/10 ratio says nothing about continuity: no verdict, the reason
# given; the ideal loop keeps its verdicts (negative control).
wvs_ux_test(the_robot_report_withholds_the_continuity_verdict paper-robot-constant-L
  "$wvs simulate $yaml --laws invariant,weighted-invariant --no-plots --quiet --out $dir/robot > /dev/null && \
grep -q 'No continuity verdict: the robot.s camera gives an image every 0.0400 s' $dir/robot/report.md && \
! grep -Eq ': a jump|: continuous' $dir/robot/report.md && \
$wvs simulate ${WVS_SCENARIOS}/paper-constant-L.yaml --laws invariant,weighted-invariant --no-plots --quiet \
--out $dir/ideal > /dev/null && grep -q ': a jump' $dir/ideal/report.md && ! grep -q 'No continuity verdict' $dir/ideal/report.md")

# Image captions name the paper's figures of the scenario's experiment (paper-updated-L: Fig. 8 / 9),
# not those of another (Fig. 2 / 4 are paper-zoom's, Fig. 7f paper-constant-L's).
wvs_ux_test(captions_name_the_scenario_s_own_figures paper-updated-L
  "$wvs simulate $yaml --laws invariant,weighted-invariant --quiet --out $dir/out > /dev/null && \
grep -qF 'weighted-invariant weights (as Fig. 9d)' $dir/out/report.md && grep -qF 'invariant velocity (as Fig. 8b-c)' $dir/out/report.md && \
! grep -Eq 'Fig. (2|4|7)' $dir/out/report.md")
