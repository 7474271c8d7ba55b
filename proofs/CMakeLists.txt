# proofs/: one program per claim of the paper, run by ctest under the label "proofs".
#
# The propositions live in a small library (src/pNN_*.cpp, one file per claim, plus the shared
# framework src/proposition.cpp); each proposition_NN program runs one of them, prints it (claim,
# equation, method, inputs, worst margin, verdict) and exits 0 when the verdict is the expected one.
# proofs_test feeds deliberately wrong variants and checks that the propositions then fail.
# `cmake --build build --target wvs_proofs_report` rewrites proofs/REPORT.md.
find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)  # Boost.Interval is header-only

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# In unity batches (cmake/WvsHelpers.cmake) but for p02_bands.cpp, which alone is compiled with
# -frounding-math (below): in a batch, the flag would reach the other propositions' code.
wvs_library_sources(sources wvs_proofs SOURCES ${sources} SEPARATE p02_bands.cpp)
add_library(wvs_proofs STATIC ${sources})
target_include_directories(wvs_proofs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wvs_proofs PUBLIC wvs::analysis Boost::headers)
target_link_libraries(wvs_proofs PRIVATE wvs_source_dir)  # WVS_SOURCE_DIR (top-level CMakeLists.txt)
wvs_target_options(wvs_proofs)
wvs_unity_options(wvs_proofs)
# Boost.Interval switches the FPU rounding mode around each operation: tell GCC not to assume
# round-to-nearest (no constant folding or reordering across the switches).
set_source_files_properties(src/p02_bands.cpp PROPERTIES COMPILE_OPTIONS -frounding-math)

set(WVS_PROPOSITION_COUNT 13)
set(WVS_PROPOSITION_TESTS "")
foreach(id RANGE 1 ${WVS_PROPOSITION_COUNT})
  string(LENGTH "${id}" digits)
  if(digits EQUAL 1)
    set(name proposition_0${id})
  else()
    set(name proposition_${id})
  endif()
  add_executable(${name} proposition_main.cpp)
  target_link_libraries(${name} PRIVATE wvs_proofs)
  target_compile_definitions(${name} PRIVATE WVS_PROPOSITION=${id})
  wvs_target_options(${name})
  add_test(NAME ${name} COMMAND ${name} --json ${CMAKE_CURRENT_BINARY_DIR}/${name}.json)
  set_tests_properties(${name} PROPERTIES LABELS proofs TIMEOUT 120)
endforeach()

# The wrong variants: each proposition can fail.
wvs_add_test(proofs_test SOURCES proofs_test.cpp LIBS wvs_proofs LABELS proofs)
target_link_libraries(proofs_test PRIVATE wvs_source_dir)

# The report: every proposition, collected into a table.
add_executable(wvs_proofs_report_program report_main.cpp)
# In a folder of its own: beside the custom target of the same name, the Ninja generator would have
# two rules for proofs/wvs_proofs_report.
set_target_properties(wvs_proofs_report_program PROPERTIES OUTPUT_NAME wvs_proofs_report
                                                           RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bin)
target_link_libraries(wvs_proofs_report_program PRIVATE wvs_proofs)
wvs_target_options(wvs_proofs_report_program)
add_custom_target(wvs_proofs_report
                  COMMAND wvs_proofs_report_program ${CMAKE_CURRENT_SOURCE_DIR}/REPORT.md
                  COMMENT "Running every proposition of proofs/ into proofs/REPORT.md"
                  VERBATIM)
