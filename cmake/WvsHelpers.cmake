# Warnings (as errors) and sanitizers for wvs's own targets only.
function(wvs_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC PR 105329).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(WVS_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# In the flags (not per target) so that every object, and the downstream package test, agree.
if(WVS_SANITIZE)
  string(APPEND CMAKE_CXX_FLAGS " -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " -fsanitize=address,undefined")
  string(APPEND CMAKE_SHARED_LINKER_FLAGS " -fsanitize=address,undefined")
endif()

# Fuzzing (libFuzzer, clang): every object gets the coverage instrumentation that guides the
# fuzzer; only the fuzz targets link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(WVS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WVS_FUZZ=ON needs clang (libFuzzer): configure with CXX=clang++-14")
  endif()
  string(APPEND CMAKE_CXX_FLAGS " -fsanitize=fuzzer-no-link")
endif()

# wvs_find_visp(<arguments of find_package after VISP>): find_package(VISP ...) that keeps wvs's
# C++ standard. VISPConfig.cmake sets CMAKE_CXX_STANDARD to ViSP's own (17) in its caller's scope;
# the targets that include ViSP 3.5's headers (which do not compile as C++20) ask for 17 themselves.
# A macro, so that VISP_FOUND, VISP_INCLUDE_DIRS and VISP_LIBRARIES land in the caller's scope.
macro(wvs_find_visp)
  set(wvs_cxx_standard_before_visp ${CMAKE_CXX_STANDARD})
  find_package(VISP ${ARGN})
  set(CMAKE_CXX_STANDARD ${wvs_cxx_standard_before_visp})
endmacro()

# wvs_add_test(name SOURCES a.cpp [LIBS ...] [LABELS ...]): a Boost.Test program run by ctest.
function(wvs_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} Boost::unit_test_framework)
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK BOOST_TEST_MODULE=${name})
  wvs_target_options(${name})
  add_test(NAME ${name} COMMAND ${name} --log_level=test_suite --report_level=short)
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# wvs_add_test_group(group SOURCES a_test.cpp b_test.cpp ... [LIBS ...] [LABELS ...]): the test
# files of one folder in one Boost.Test program, `<group>_tests`, still one ctest test per file:
# ctest's `a_test` runs `<group>_tests --run_test=a_test`, the suite that wraps the whole of
# a_test.cpp (each file's body is BOOST_AUTO_TEST_SUITE(<its name>), so that the files' helpers live
# in namespaces of their own). The program is a unity build (WVS_UNITY_BUILD): the files of a folder
# share Eigen's, the laws' and Boost.Test's templates, which each instantiated again as a program of
# its own, and one link replaces one per file (README, "Set-up times").
function(wvs_add_test_group group)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  set(target ${group}_tests)
  # The one source that defines BOOST_TEST_MODULE (Boost.Test's main), outside the unity batches.
  set(main ${CMAKE_CURRENT_BINARY_DIR}/${target}_main.cpp)
  file(CONFIGURE OUTPUT ${main} CONTENT "#define BOOST_TEST_MODULE ${group}\n#include <boost/test/unit_test.hpp>\n")
  set_source_files_properties(${main} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  add_executable(${target} ${main} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} Boost::unit_test_framework)
  target_compile_definitions(${target} PRIVATE BOOST_TEST_DYN_LINK)
  wvs_target_options(${target})
  if(WVS_UNITY_BUILD)
    # Two batches at most, so that the 2 cores of the machines this is built on both have one.
    list(LENGTH ARG_SOURCES count)
    math(EXPR batch "(${count} + 1) / 2")
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
    # A batch #includes the test files, so GCC takes them for headers and warns that a fixture test
    # case (in the file's suite) derives from a fixture in the file's anonymous namespace: true of
    # a header shared by several files, not of a file included once.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
    endif()
  endif()
  foreach(source ${ARG_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_test(NAME ${name} COMMAND ${target} --run_test=${name} --log_level=test_suite --report_level=short)
    if(ARG_LABELS)
      set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
    endif()
  endforeach()
endfunction()
