# A downstream project: find_package(wvs) and link wvs::core and wvs::estimation.
cmake_minimum_required(VERSION 3.25)
project(wvs_consumer LANGUAGES CXX)
find_package(wvs CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE wvs::core wvs::estimation)
# The README's 1 kHz loop, as a robot program builds it against the package (wvs::core alone).
add_executable(realtime_loop ${CMAKE_CURRENT_LIST_DIR}/../../../examples/realtime_loop.cpp)
target_link_libraries(realtime_loop PRIVATE wvs::core)
