# The shell commands printed in README.md and docs/*.md run as printed, from a copy of the
# checkout's root whose `build` is this build tree (tests/cli/docs_commands_test.py says how, and
# lists the few it does not run as printed, with the reason). Not in the sanitizer build: the
# commands are the release program's, and CI runs this test in its release stage.
find_program(WVS_PYTHON3 NAMES python3)
if(WVS_PYTHON3 AND NOT WVS_SANITIZE)
  set(wvs_docs_mpi 0)
  if(WVS_MPI_FOUND)
    set(wvs_docs_mpi 1)
  endif()
  add_test(NAME cli_docs_commands_run_as_printed
           COMMAND ${CMAKE_COMMAND} -E env WVS_DOCS_MPI=${wvs_docs_mpi}
                   ${WVS_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/docs_commands_test.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/docs-commands)
  # It runs the wvs program and mpirun (2 processes) in turn.
  set_tests_properties(cli_docs_commands_run_as_printed PROPERTIES LABELS "cli;docs" PROCESSORS 2 TIMEOUT 900)
endif()
