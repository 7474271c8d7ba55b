# The arena's laws (wvs::arena, with ViSP). In a folder of its own, as tests/visp/: ViSP's package
# config appends -fopenmp -fPIC to CMAKE_CXX_FLAGS in its caller's scope.
wvs_find_visp(REQUIRED COMPONENTS core)
file(GLOB WVS_ARENA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
wvs_add_test_group(arena SOURCES ${WVS_ARENA_TESTS} LIBS wvs::arena LABELS analysis;arena)
foreach(source ${WVS_ARENA_TESTS})
  get_filename_component(name ${source} NAME_WE)
  # vpQuadProg's active-set loop has no iteration cap: a cycling solve fails here instead of hanging.
  set_tests_properties(${name} PROPERTIES TIMEOUT 120)
endforeach()
# The QP law's no-malloc test compiles its source again with EIGEN_RUNTIME_NO_MALLOC (as the core's).
add_library(wvs_arena_no_malloc OBJECT ${PROJECT_SOURCE_DIR}/analysis/arena/src/visibility_qp_law.cpp)
target_include_directories(wvs_arena_no_malloc PUBLIC ${PROJECT_SOURCE_DIR}/analysis/arena/include)
target_include_directories(wvs_arena_no_malloc SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
find_package(GSL REQUIRED)
target_link_libraries(wvs_arena_no_malloc PRIVATE GSL::gsl)
target_link_libraries(wvs_arena_no_malloc PUBLIC wvs_core_no_malloc)
set_target_properties(wvs_arena_no_malloc PROPERTIES CXX_STANDARD 17)  # ViSP 3.5's headers
wvs_target_options(wvs_arena_no_malloc)
wvs_add_test(visibility_qp_law_no_malloc_test SOURCES ${PROJECT_SOURCE_DIR}/tests/no_malloc/arena/visibility_qp_law_no_malloc_test.cpp
             LIBS wvs_arena_no_malloc wvs_core_no_malloc ${VISP_LIBRARIES} GSL::gsl LABELS analysis;arena;no_malloc)
# (An object library linked through another brings its usage requirements, not its objects: both.)

# Every weight faded (paper-updated-L, seed 1, sweep variant 145): the weighted QP's relative ridge
# fell to 1e-317 and vpQuadProg's SVD (GSL) aborted the process (docs/arena.md, "A crash"). The
# replay now ends as the run of a law that has lost its points, exit 0: since faded weights are
# rescaled (3a4a8de) it servos the last point in view and stops when that point leaves, at
# t = 2.96 s as ibvs-graceful does (before, at its weights' underflow: "no feature carries weight").
if(TARGET wvs)
  add_test(NAME arena_cli_a_faded_weighted_qp_ends_its_run_instead_of_aborting
           COMMAND sh -c "out=${CMAKE_CURRENT_BINARY_DIR}/faded-qp; rm -rf $out && \
$<TARGET_FILE:wvs> verify --sweep ${PROJECT_SOURCE_DIR}/scenarios/paper-updated-L.yaml --samples 200 --seed 1 \
--fixed shape --replay 145 --laws weighted-qp-visibility --no-plots --out $out > $out.txt 2>&1; rc=$?; cat $out.txt; \
test $rc -eq 0 && grep -q '^weighted-qp-visibility: all-points-lost' $out.txt")
  set_tests_properties(arena_cli_a_faded_weighted_qp_ends_its_run_instead_of_aborting PROPERTIES LABELS "analysis;arena;cli" TIMEOUT 120)
  # docs/arena.md's replay of paper-zoom seed 1 sample 52: point 8 comes back inside the margin at
  # 6.00 s. Held where it entered, its barrier no longer kicks the weighted QP: the twist's step at
  # the re-entry must stay below 1e-3 (0.163 when the barrier held the margin at once, which also
  # left the run not converged). The jump when P8 leaves (3.31 s, its barrier row dropped while it
  # binds) is not fixed: docs/arena.md.
  add_test(NAME arena_cli_a_point_back_inside_the_margin_does_not_kick_the_weighted_qp
           COMMAND sh -c "out=${CMAKE_CURRENT_BINARY_DIR}/reentry-qp; rm -rf $out && \
$<TARGET_FILE:wvs> verify --sweep ${PROJECT_SOURCE_DIR}/scenarios/paper-zoom.yaml --samples 200 --seed 1 \
--fixed shape --replay 52 --laws weighted-qp-visibility --no-plots --out $out > $out.txt 2>&1; rc=$?; cat $out.txt; \
cat $out/replay-52/report.md | grep 'P8 enters'; test $rc -eq 0 && grep -q '^weighted-qp-visibility: stable' $out.txt && \
sed -n 's/.*P8 enters (jump \\([0-9.e+-]*\\)).*/\\1/p' $out/replay-52/report.md | awk '{ found = 1; if ($1 + 0 < 1e-3) ok = 1 } END { exit !(found && ok) }'")
  set_tests_properties(arena_cli_a_point_back_inside_the_margin_does_not_kick_the_weighted_qp PROPERTIES LABELS "analysis;arena;cli" TIMEOUT 120)
endif()
