cmake_minimum_required(VERSION 3.25)
project(wvs VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Visual servoing that stays continuous when image features leave or enter the view")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WVS_BUILD_ANALYSIS "Build wvs::analysis and the wvs program (Ceres, NLopt, gnuplot)" ON)
option(WVS_BUILD_TESTS "Build the Boost.Test suite" ON)
option(WVS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(WVS_BUILD_PROOFS "Build the proofs/ propositions" ON)
option(WVS_WITH_VISP "Time and compare against ViSP's vpServo (needs libvisp-dev)" OFF)
option(WVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WVS_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
option(WVS_WERROR "Treat warnings as errors on wvs's own targets" ON)
option(WVS_CCACHE "Compile through ccache when it is installed" ON)
option(WVS_UNITY_BUILD "Compile the sources of a library and the test files of a folder as unity batches (cmake/WvsHelpers.cmake)" ON)

# ccache (installed by scripts/setup.sh) makes a rebuild of an unchanged tree, and the second stage
# of .ci/run for what it shares with the first, a cache lookup. Hits do not depend on where the
# checkout is, so a new clone compiles nothing a former one did:
# - CCACHE_BASEDIR (set here for every compile) makes the paths on the command lines relative;
# - with debug info on (the sanitizer stage's line tables) the object records the build folder and
#   ccache hashes it too: -ffile-prefix-map maps the checkout to "." in both (ccache applies the map
#   to the folder before hashing it); without debug info neither happens, and the flag is left out;
# - the path of the checkout is compiled into one generated object (wvs_source_dir, below), not into
#   every object that reads WVS_SOURCE_DIR.
# CCACHE_DEPEND (ccache's depend mode): a miss compiles at once and reads the headers from the
# compiler's -MD file (both generators pass -MD), where ccache's default runs the preprocessor first
# to hash its output, a cost every first build pays on every file (docs/build.md).
if(WVS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(WVS_CCACHE_PROGRAM ccache)
  if(WVS_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_DEPEND=1
                                    ${WVS_CCACHE_PROGRAM})
  endif()
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" wvs_build_type)
if(" ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${wvs_build_type}} " MATCHES " -g")
  add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}=.)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(WvsHelpers)
# Before any target: the install interfaces below read CMAKE_INSTALL_INCLUDEDIR when they are declared,
# and on a fresh configure it is only defined once GNUInstallDirs has run.
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# WVS_SOURCE_DIR for the programs that read the shipped scenarios: target_link_libraries(t PRIVATE
# wvs_source_dir) (cmake/wvs_source_dir.hpp, included into each of t's sources).
configure_file(cmake/wvs_source_dir.cpp.in ${PROJECT_BINARY_DIR}/wvs_source_dir.cpp @ONLY)
add_library(wvs_source_dir STATIC ${PROJECT_BINARY_DIR}/wvs_source_dir.cpp)
set_target_properties(wvs_source_dir PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(wvs_source_dir PUBLIC "SHELL:-include ${PROJECT_SOURCE_DIR}/cmake/wvs_source_dir.hpp")

add_subdirectory(core)
if(WVS_BUILD_ANALYSIS)
  add_subdirectory(analysis)
endif()
if(WVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WVS_BUILD_BENCHMARKS AND WVS_BUILD_ANALYSIS)
  add_subdirectory(benches)
endif()
if(WVS_BUILD_PROOFS AND WVS_BUILD_ANALYSIS AND WVS_BUILD_TESTS)
  add_subdirectory(proofs)
endif()
# `import wvs` (pybind11): WVS_BUILD_PYTHON, default ON when pybind11 and an interpreter with numpy
# are found (python/CMakeLists.txt). It binds the analysis libraries, so it needs them.
if(WVS_BUILD_ANALYSIS)
  add_subdirectory(python)
endif()

# Package config: find_package(wvs CONFIG REQUIRED) from the build tree or an install prefix.
include(CMakePackageConfigHelpers)
set(WVS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/wvs)
configure_package_config_file(cmake/wvsConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/wvsConfig.cmake
                              INSTALL_DESTINATION ${WVS_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wvsConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(EXPORT wvsTargets NAMESPACE wvs:: DESTINATION ${WVS_INSTALL_CMAKEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wvsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/wvsConfigVersion.cmake
        DESTINATION ${WVS_INSTALL_CMAKEDIR})
export(EXPORT wvsTargets NAMESPACE wvs:: FILE ${CMAKE_CURRENT_BINARY_DIR}/wvsTargets.cmake)
