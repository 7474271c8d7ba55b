# `mpirun -np 2 wvs verify --sweep` gives the threaded sweep's files byte for byte (each variant
# seeded by its index, results gathered in index order: analysis/parallel/runs.hpp). Only where
# wvs is built with MPI and mpirun is installed (scripts/setup.sh installs OpenMPI). As root (CI)
# OpenMPI refuses to start without --allow-run-as-root; --oversubscribe lets 2 ranks run on fewer
# cores. Both runs write into a folder of the same relative name (each from its own folder), since
# what they write names it (the replay commands carry --out, the JSON its "output"). The comparison is negative-controlled: a sweep with another seed must differ.
if(WVS_MPI_FOUND)
  find_program(WVS_MPIEXEC NAMES mpirun mpiexec)
endif()
if(WVS_MPI_FOUND AND WVS_MPIEXEC)
  set(yaml ${PROJECT_SOURCE_DIR}/scenarios/paper-zoom.yaml)
  set(sweep "verify --sweep ${yaml} --samples 16 --no-plots --quiet")
  add_test(NAME cli_mpi_sweep_equals_the_threaded_sweep_bit_for_bit
           COMMAND sh -c "rm -rf mpi-threads mpi-ranks mpi-seed && mkdir mpi-threads mpi-ranks && \
(cd mpi-threads && $<TARGET_FILE:wvs> ${sweep} --threads 2 --out sweep > /dev/null) && \
(cd mpi-ranks && ${WVS_MPIEXEC} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:wvs> ${sweep} --threads 1 --out sweep > ../mpi-stdout.txt) && \
$<TARGET_FILE:wvs> ${sweep} --seed 2 --out mpi-seed > /dev/null && \
for f in mpi-threads/sweep/*.csv; do cmp $f mpi-ranks/sweep/$(basename $f) || exit 1; done && \
! cmp -s mpi-threads/sweep/sweep.csv mpi-seed/sweep.csv && test $(grep -c '^csv:' mpi-stdout.txt) -eq $(ls mpi-ranks/sweep/*.csv | wc -l)")
  set_tests_properties(cli_mpi_sweep_equals_the_threaded_sweep_bit_for_bit PROPERTIES LABELS "cli;mpi" PROCESSORS 2)
endif()

# The basin tuning under mpirun: every process runs the same NLopt path on gathered sweeps, so the
# evaluations CSV is the threaded run's, byte for byte.
if(WVS_MPI_FOUND AND WVS_MPIEXEC)
  set(basin "tune --objective basin --scenario ${yaml} --samples 8 --evaluations 4 --no-plots --quiet")
  add_test(NAME cli_mpi_basin_tuning_equals_the_threaded_one_bit_for_bit
           COMMAND sh -c "rm -rf basin-threads basin-ranks && \
$<TARGET_FILE:wvs> ${basin} --threads 2 --out basin-threads > /dev/null && \
${WVS_MPIEXEC} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:wvs> ${basin} --threads 1 --out basin-ranks > /dev/null && \
cmp basin-threads/basin-evaluations.csv basin-ranks/basin-evaluations.csv && \
test $(wc -l < basin-ranks/basin-evaluations.csv) -ge 6")
  set_tests_properties(cli_mpi_basin_tuning_equals_the_threaded_one_bit_for_bit PROPERTIES LABELS "cli;mpi" PROCESSORS 2)
endif()

# The margins under mpirun: the bisections and the map cells are indices of run_indexed, so the
# JSON (margins, map, number of runs) is the threaded run's, byte for byte; negative control: a
# coarser bisection gives other margins.
if(WVS_MPI_FOUND AND WVS_MPIEXEC)
  set(margins "verify --margins ${PROJECT_SOURCE_DIR}/scenarios/paper-robot-constant-L.yaml --json --no-plots --quiet")
  add_test(NAME cli_mpi_margins_equal_the_threaded_margins_bit_for_bit
           COMMAND sh -c "rm -rf margins-threads margins-ranks && mkdir margins-threads margins-ranks && \
(cd margins-threads && $<TARGET_FILE:wvs> ${margins} --threads 2 --out margins > ../margins-threads.json) && \
(cd margins-ranks && ${WVS_MPIEXEC} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:wvs> ${margins} --threads 1 --out margins > ../margins-ranks.json) && \
$<TARGET_FILE:wvs> ${margins} --lambda-resolution 0.3 --out margins-coarse > margins-coarse.json && \
cmp margins-threads.json margins-ranks.json && ! cmp -s margins-threads.json margins-coarse.json && \
grep -q '\"max_lambda\": [0-9]' margins-ranks.json")
  set_tests_properties(cli_mpi_margins_equal_the_threaded_margins_bit_for_bit PROPERTIES LABELS "cli;mpi" PROCESSORS 2)
endif()
