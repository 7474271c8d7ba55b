find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

# tests/ mirrors the sources file by file: tests/core/foo_test.cpp tests core/.../foo.hpp and
# links wvs::core; tests/estimation/foo_test.cpp links wvs::estimation alone; tests/<concern>/foo_test.cpp
# tests analysis/<concern>/. Each file is one ctest test; the files of a folder are one program
# (wvs_add_test_group: core_tests, estimation_tests, ...), each file's body the suite of its name.
file(GLOB WVS_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
wvs_add_test_group(core SOURCES ${WVS_CORE_TESTS} LIBS wvs::core LABELS core)

# The hot paths allocate nothing once sizes are fixed: the core sources are compiled again, once,
# with EIGEN_RUNTIME_NO_MALLOC so that Eigen asserts on any heap allocation inside them, and
# every no_malloc test links that one copy (in core's unity batches, as wvs_core).
add_library(wvs_core_no_malloc OBJECT ${WVS_CORE_SOURCES})
wvs_unity_options(wvs_core_no_malloc)
target_include_directories(wvs_core_no_malloc PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(wvs_core_no_malloc PUBLIC Eigen3::Eigen)
target_compile_definitions(wvs_core_no_malloc PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(wvs_core_no_malloc PUBLIC -include ${CMAKE_CURRENT_SOURCE_DIR}/no_malloc/eigen_assert_throws.hpp)
wvs_target_options(wvs_core_no_malloc)
file(GLOB WVS_NO_MALLOC_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/no_malloc/*_test.cpp)
wvs_add_test_group(no_malloc SOURCES ${WVS_NO_MALLOC_TESTS} LIBS wvs_core_no_malloc LABELS core;no_malloc)

if(WVS_BUILD_ANALYSIS)
  file(GLOB WVS_ESTIMATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/estimation/*_test.cpp)
  wvs_add_test_group(estimation SOURCES ${WVS_ESTIMATION_TESTS} LIBS wvs::estimation LABELS estimation)
  # tests/<concern>/foo_test.cpp tests analysis/<concern>/.../foo.hpp and links wvs::<concern>.
  # The tests of simulation/, verification/ and tuning/ read the shipped scenarios, so they link the YAML
  # reader (wvs::io) too.
  foreach(concern simulation io verification tuning parallel)
    set(libs wvs::${concern})
    if(concern STREQUAL "simulation" OR concern STREQUAL "verification" OR concern STREQUAL "tuning")
      list(APPEND libs wvs::io)
    endif()
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/*_test.cpp)
    # tests/simulation/vision_refusal_test.cpp is also built, below, against another object of
    # the simulator: a program of its own.
    list(FILTER tests EXCLUDE REGEX "/vision_refusal_test\\.cpp$")
    wvs_add_test_group(${concern} SOURCES ${tests} LIBS ${libs} wvs_source_dir LABELS analysis;${concern})  # WVS_SOURCE_DIR
  endforeach()
  wvs_add_test(vision_refusal_test SOURCES simulation/vision_refusal_test.cpp LIBS wvs::simulation wvs::io wvs_source_dir
               LABELS analysis;simulation)
  # tests/vision/: rendered images and ViSP's trackers (wvs::vision, only where ViSP is found).
  if(TARGET wvs_vision)
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vision/*_test.cpp)
    wvs_add_test_group(vision SOURCES ${tests} LIBS wvs::vision wvs::simulation wvs::io LABELS analysis;vision)
    target_compile_definitions(vision_tests PRIVATE WVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # What a build without ViSP does with a vision: section, in this build: the refusal test linked
    # with the simulator's measurement hook compiled without WVS_HAVE_VISION (its object comes before
    # the library's, so the linker takes it and never extracts the ViSP one).
    wvs_add_test(vision_refusal_without_visp_test
                 SOURCES simulation/vision_refusal_test.cpp ${PROJECT_SOURCE_DIR}/analysis/simulation/src/image_measurement.cpp
                 LIBS wvs::simulation wvs::io LABELS analysis;simulation)
  endif()
  # Tests of the wvs program itself (exit codes, stderr, files written).
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.cmake OPTIONAL)
  if(WVS_FUZZ)
    add_subdirectory(fuzz)
  endif()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/package/package_tests.cmake OPTIONAL)

# The classic law against ViSP's vpServo itself (optional: -DWVS_WITH_VISP=ON, libvisp-dev).
if(WVS_WITH_VISP)
  add_subdirectory(visp)
endif()

# The arena's laws (wvs::arena, with ViSP): tests/arena/foo_test.cpp tests analysis/arena/.../foo.hpp,
# in a folder of its own for the same reason as tests/visp/ (ViSP's config changes the folder's flags).
if(WVS_ARENA_FOUND)
  add_subdirectory(arena)
endif()
