# python/: `import wvs`, the extension module wvs._wvs (pybind11) and the package python/wvs/.
#
# The interpreter: Debian's /usr/bin/python3 unless Python_EXECUTABLE is given. scripts/setup.sh
# installs python3-numpy, python3-pytest and python3-matplotlib for that interpreter; a `python3`
# found first on PATH (a pyenv, a venv) usually has none of them, and a module built for it would
# not import in the interpreter the tests run.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the wvs module is built for")
endif()

# FindPython before pybind11, so that pybind11 uses its result (the interpreter above) rather than
# searching again.
set(wvs_python_found OFF)
find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE wvs_numpy_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(wvs_numpy_missing EQUAL 0)
    set(wvs_numpy_found ON)
  else()
    set(wvs_numpy_found OFF)
  endif()
  if(pybind11_FOUND AND wvs_numpy_found)
    set(wvs_python_found ON)
  endif()
endif()
option(WVS_BUILD_PYTHON "Build the Python module (pybind11, numpy)" ${wvs_python_found})
if(NOT WVS_BUILD_PYTHON)
  message(STATUS "wvs: Python module off (interpreter ${Python_EXECUTABLE}, pybind11 found: ${pybind11_FOUND}, "
                 "numpy found: ${wvs_numpy_found})")
  return()
endif()
if(NOT wvs_python_found)
  message(FATAL_ERROR "WVS_BUILD_PYTHON=ON needs pybind11 2.10 and numpy for ${Python_EXECUTABLE} "
                      "(bash scripts/setup.sh installs them)")
endif()
message(STATUS "wvs: Python module for ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")

# The static wvs libraries linked into the extension (a shared object) must be position independent.
# wvs::core and wvs::estimation already are (their own CMakeLists.txt set it); the analysis
# libraries are made so here, only when the module is built, so that nothing else changes otherwise.
set_target_properties(wvs_simulation wvs_io wvs_verification wvs_tuning wvs_parallel
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(TARGET wvs_arena)
  set_target_properties(wvs_arena PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

# The package in the build tree: build/python/wvs/ holds __init__.py and _wvs*.so, so that
# PYTHONPATH=build/python makes `import wvs` work without installing.
set(WVS_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/wvs)
file(GLOB WVS_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (a long link on a shared 2-core machine for calls that
# spend their time in the static libraries, which are not LTO objects anyway).
# The bindings in unity batches (cmake/WvsHelpers.cmake): each of them instantiates pybind11's
# templates for the same Eigen types.
wvs_library_sources(WVS_PYTHON_SOURCES wvs_python SOURCES ${WVS_PYTHON_SOURCES})
pybind11_add_module(wvs_python MODULE NO_EXTRAS ${WVS_PYTHON_SOURCES})
set_target_properties(wvs_python PROPERTIES OUTPUT_NAME _wvs LIBRARY_OUTPUT_DIRECTORY ${WVS_PYTHON_PACKAGE_DIR})
# The timing helper (src/bench.cpp) builds the scene of benches/bench_scene.hpp.
target_include_directories(wvs_python PRIVATE ${PROJECT_SOURCE_DIR}/benches)
target_link_libraries(wvs_python PRIVATE wvs::analysis)
wvs_target_options(wvs_python)
wvs_unity_options(wvs_python)

file(GLOB WVS_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wvs/*.py)
foreach(file ${WVS_PYTHON_FILES})
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${WVS_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# Installed with the C++ package: <prefix>/lib/python3.X/site-packages/wvs (PYTHONPATH to it,
# or -DWVS_PYTHON_INSTALL_DIR=... for another place).
set(WVS_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
    CACHE STRING "Where the wvs Python package is installed, relative to the prefix")
install(TARGETS wvs_python LIBRARY DESTINATION ${WVS_PYTHON_INSTALL_DIR}/wvs)
install(FILES ${WVS_PYTHON_FILES} DESTINATION ${WVS_PYTHON_INSTALL_DIR}/wvs)

# The pytest suite, one ctest test per python/tests/test_*.py, with the package of the build tree
# and the wvs program (the tests compare against its output).
if(WVS_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest" RESULT_VARIABLE wvs_pytest_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT wvs_pytest_missing EQUAL 0)
    message(FATAL_ERROR "the Python tests need pytest for ${Python_EXECUTABLE} (bash scripts/setup.sh installs "
                        "python3-pytest), or -DWVS_BUILD_PYTHON=OFF")
  endif()
  file(GLOB WVS_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${WVS_PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${name} PROPERTIES LABELS python ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;WVS_EXECUTABLE=$<TARGET_FILE:wvs>;WVS_BUILD_DIR=${PROJECT_BINARY_DIR};WVS_CMAKE=${CMAKE_COMMAND};WVS_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  endforeach()
endif()
