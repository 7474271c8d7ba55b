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
