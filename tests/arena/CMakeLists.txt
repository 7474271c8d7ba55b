# The arena's laws (wvs::arena, with ViSP). In a folder of its own, as tests/visp/: ViSP's package
# config appends -fopenmp -fPIC to CMAKE_CXX_FLAGS in its caller's scope.
wvs_find_visp(REQUIRED COMPONENTS core)
file(GLOB WVS_ARENA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${WVS_ARENA_TESTS})
  get_filename_component(name ${source} NAME_WE)
  wvs_add_test(${name} SOURCES ${source} LIBS wvs::arena LABELS analysis;arena)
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
# replay now ends as the run of a law whose features carry no weight: all points lost, exit 0.
if(TARGET wvs)
  add_test(NAME arena_cli_a_faded_weighted_qp_ends_its_run_instead_of_aborting
           COMMAND sh -c "out=${CMAKE_CURRENT_BINARY_DIR}/faded-qp; rm -rf $out && \
$<TARGET_FILE:wvs> verify --sweep ${PROJECT_SOURCE_DIR}/scenarios/paper-updated-L.yaml --samples 200 --seed 1 \
--fixed shape --replay 145 --laws weighted-qp-visibility --no-plots --out $out > $out.txt 2>&1; rc=$?; cat $out.txt; \
test $rc -eq 0 && grep -q '^weighted-qp-visibility: all-points-lost' $out.txt && grep -q 'no feature carries weight' $out.txt")
  set_tests_properties(arena_cli_a_faded_weighted_qp_ends_its_run_instead_of_aborting PROPERTIES LABELS "analysis;arena;cli" TIMEOUT 120)
endif()
