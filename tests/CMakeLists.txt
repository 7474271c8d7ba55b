find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

# tests/ mirrors the sources file by file: tests/core/foo_test.cpp tests core/.../foo.hpp and
# links wvs::core; tests/estimation/foo_test.cpp links wvs::estimation alone; tests/analysis/foo_test.cpp
# links wvs::analysis. Each file is one ctest test.
file(GLOB WVS_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
foreach(source ${WVS_CORE_TESTS})
  get_filename_component(name ${source} NAME_WE)
  wvs_add_test(${name} SOURCES ${source} LIBS wvs::core LABELS core)
endforeach()

# The hot paths allocate nothing once sizes are fixed: the core sources are compiled again with
# EIGEN_RUNTIME_NO_MALLOC so that Eigen asserts on any heap allocation inside them.
file(GLOB WVS_NO_MALLOC_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/no_malloc/*_test.cpp)
foreach(source ${WVS_NO_MALLOC_TESTS})
  get_filename_component(name ${source} NAME_WE)
  wvs_add_test(${name} SOURCES ${source} ${WVS_CORE_SOURCES} LABELS core;no_malloc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(${name} PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/no_malloc/eigen_assert_throws.hpp)
endforeach()

if(WVS_BUILD_ANALYSIS)
  file(GLOB WVS_ESTIMATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/estimation/*_test.cpp)
  foreach(source ${WVS_ESTIMATION_TESTS})
    get_filename_component(name ${source} NAME_WE)
    wvs_add_test(${name} SOURCES ${source} LIBS wvs::estimation LABELS estimation)
  endforeach()
  file(GLOB WVS_ANALYSIS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*_test.cpp)
  foreach(source ${WVS_ANALYSIS_TESTS})
    get_filename_component(name ${source} NAME_WE)
    wvs_add_test(${name} SOURCES ${source} LIBS wvs::analysis LABELS analysis)
    target_compile_definitions(${name} PRIVATE WVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  # Tests of the wvs program itself (exit codes, stderr, files written).
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.cmake OPTIONAL)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/package/package_tests.cmake OPTIONAL)

# The classic law against ViSP's vpServo itself (optional: -DWVS_WITH_VISP=ON, libvisp-dev).
if(WVS_WITH_VISP)
  find_package(VISP REQUIRED COMPONENTS vs visual_features)
  wvs_add_test(visp_agreement_test SOURCES visp/visp_agreement_test.cpp LIBS wvs::core ${VISP_LIBRARIES} LABELS core;visp)
  target_include_directories(visp_agreement_test SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  # ViSP 3.5's headers do not compile as C++20 (template-ids as constructor names).
  set_target_properties(visp_agreement_test PROPERTIES CXX_STANDARD 17)
endif()
