# analysis/: the tools around the control law, one library per concern (each folder holds its own
# CMakeLists.txt, headers under <concern>/include/wvs/<concern>/, sources under <concern>/src/):
#   wvs::estimation    depth for the law (Ceres + core only; installed for robot programs)
#   wvs::vision        rendered images and ViSP's dot trackers (only where ViSP is found; vision/)
#   wvs::simulation    scenarios, the law factory, the closed loop, depth sources, the depth study
#   wvs::io            plots (gnuplot), reports, JSON fields, the scenario YAML reader, `wvs step`
#   wvs::verification  positivity along a trajectory, Eq. (8) against Eq. (9), sweeps
#   wvs::tuning        the weight shape (n, m) from Eq. (2), with NLopt
#   wvs::parallel      indexed runs over threads and MPI processes, gathered in index order
#   wvs::arena         the comparator laws (visibility QP, weighted QP, predictive control); with ViSP only
#   wvs::visp          wvs::visp::Servo in place of ViSP's vpServo (core + ViSP only; WVS_WITH_VISP)
#   wvs::analysis      all of them (an INTERFACE target), for the wvs program and downstream users
# Arrows: verification -> io -> simulation -> estimation -> core; simulation -> vision -> core; tuning -> core;
# tuning -> verification (basin tuning); verification -> parallel -> core.
add_subdirectory(estimation)
if(WVS_WITH_VISP)
  add_subdirectory(visp)
endif()
find_package(NLopt 2.7 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams filesystem system)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)

# wvs_analysis_library(name [PUBLIC ...] [PRIVATE ...] [SEPARATE file.cpp ...]): wvs::<name> from
# <name>/src, in unity batches but for the SEPARATE files (wvs_library_sources), with its headers
# in <name>/include.
function(wvs_analysis_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE;SEPARATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  wvs_library_sources(sources wvs_${name} SOURCES ${sources} SEPARATE ${ARG_SEPARATE})
  add_library(wvs_${name} ${sources})
  add_library(wvs::${name} ALIAS wvs_${name})
  # Position independent always, as core and estimation: the Python module links them into a shared
  # object, and a build folder that gains the module (scripts/run.sh, then test.sh) keeps its objects.
  set_target_properties(wvs_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME wvs_${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(wvs_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(wvs_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  wvs_target_options(wvs_${name})
  wvs_unity_options(wvs_${name})
endfunction()

# MPI (OpenMPI, installed by scripts/setup.sh): sweeps and tunings under `mpirun -np P wvs ...`.
option(WVS_WITH_MPI "Spread sweeps over MPI processes when MPI is found" ON)
set(WVS_MPI_FOUND OFF)
if(WVS_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(WVS_MPI_FOUND ON)
  else()
    message(STATUS "wvs: MPI not found; sweeps run on the threads of one process")
  endif()
endif()
set(WVS_MPI_FOUND ${WVS_MPI_FOUND} PARENT_SCOPE)

# The arena: its options always (wvs::arena_options), its laws with ViSP's vpQuadProg only
# (WVS_ARENA_FOUND); without them the names stay in the law list and naming one says why it cannot.
add_subdirectory(arena)
set(WVS_ARENA_FOUND ${WVS_ARENA_FOUND} PARENT_SCOPE)

add_subdirectory(parallel)
add_subdirectory(vision)
add_subdirectory(simulation)
add_subdirectory(io)
add_subdirectory(verification)
add_subdirectory(tuning)

add_library(wvs_analysis INTERFACE)
add_library(wvs::analysis ALIAS wvs_analysis)
set_target_properties(wvs_analysis PROPERTIES EXPORT_NAME analysis)
target_link_libraries(wvs_analysis INTERFACE wvs::simulation wvs::io wvs::verification wvs::tuning
                      wvs::estimation wvs::parallel)

# The wvs program: each analysis/cli/<command>.cpp registers one subcommand.
# In unity batches as the libraries: each of its sources includes CLI11, the heaviest header it reads.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
wvs_library_sources(sources wvs SOURCES ${sources})
add_executable(wvs ${sources})
target_link_libraries(wvs PRIVATE wvs::analysis CLI11::CLI11 yaml-cpp Threads::Threads)
target_link_libraries(wvs PRIVATE wvs_source_dir)  # WVS_SOURCE_DIR (top-level CMakeLists.txt)
wvs_target_options(wvs)
wvs_unity_options(wvs)
