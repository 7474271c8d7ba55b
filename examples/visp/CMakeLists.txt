# ViSP's tutorials ported to wvs::visp::Servo, built against an installed wvs:
#   cmake -S examples/visp -B build-tutorials -DCMAKE_PREFIX_PATH=<wvs prefix> && cmake --build build-tutorials
#   build-tutorials/tutorial-ibvs-4pts
cmake_minimum_required(VERSION 3.25)
project(wvs_visp_tutorials LANGUAGES CXX)
find_package(wvs CONFIG REQUIRED COMPONENTS visp)
find_package(VISP REQUIRED COMPONENTS vs visual_features robot)
foreach(tutorial tutorial-ibvs-4pts tutorial-boost-vs tutorial-ibvs-4pts-leaving)
  add_executable(${tutorial} ${CMAKE_CURRENT_LIST_DIR}/${tutorial}.cpp)
  target_link_libraries(${tutorial} PRIVATE wvs::visp ${VISP_LIBRARIES})
  target_include_directories(${tutorial} SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
endforeach()
