# The ported tutorials (examples/visp, against the installed wvs) and ViSP's originals with vpServo
# side by side, and the program that compares their twists (tests/visp/tutorials.cmake runs them).
cmake_minimum_required(VERSION 3.25)
project(wvs_visp_tutorial_tests LANGUAGES CXX)
find_package(VISP REQUIRED COMPONENTS vs visual_features robot)
add_subdirectory(${CMAKE_CURRENT_LIST_DIR}/../../../examples/visp ports)
foreach(tutorial tutorial-ibvs-4pts tutorial-boost-vs tutorial-ibvs-4pts-leaving)
  add_executable(${tutorial}-vpservo ${CMAKE_CURRENT_LIST_DIR}/${tutorial}-vpservo.cpp)
  target_link_libraries(${tutorial}-vpservo PRIVATE ${VISP_LIBRARIES})
  target_include_directories(${tutorial}-vpservo SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
endforeach()
add_executable(compare_twists ${CMAKE_CURRENT_LIST_DIR}/compare_twists.cpp)
