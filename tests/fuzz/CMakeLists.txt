# Fuzz targets (libFuzzer, clang only; -DWVS_FUZZ=ON, which also instruments every object for
# coverage). Each target has a seed corpus in corpus/<target>/ and the inputs of past findings in
# regressions/<target>/: ctest runs each target once over both (label fuzz), so a finding fixed
# once stays fixed; scripts/fuzz.sh fuzzes for a bounded time.
find_package(CLI11 REQUIRED)

# wvs_add_fuzz_target(name SOURCES ... LIBS ...)
function(wvs_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name}_fuzz ${ARG_SOURCES})
  target_link_libraries(${name}_fuzz PRIVATE ${ARG_LIBS})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  wvs_target_options(${name}_fuzz)
  file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*
       ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
  list(FILTER inputs EXCLUDE REGEX "/\\.keep$")
  add_test(NAME ${name}_fuzz_corpus COMMAND ${name}_fuzz ${inputs})
  set_tests_properties(${name}_fuzz_corpus PROPERTIES LABELS fuzz)
endfunction()

wvs_add_fuzz_target(step SOURCES step_fuzz.cpp LIBS wvs::io)
wvs_add_fuzz_target(scenario SOURCES scenario_fuzz.cpp LIBS wvs::io)
wvs_add_fuzz_target(tune_arguments SOURCES tune_arguments_fuzz.cpp ${PROJECT_SOURCE_DIR}/analysis/cli/tune.cpp
                    ${PROJECT_SOURCE_DIR}/analysis/cli/tune_basin.cpp
                    LIBS wvs::tuning wvs::io wvs::parallel CLI11::CLI11)
target_include_directories(tune_arguments_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/analysis/cli)
target_compile_definitions(tune_arguments_fuzz PRIVATE WVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
