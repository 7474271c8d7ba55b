# A downstream project: find_package(wvs) and link wvs::core and wvs::estimation.
cmake_minimum_required(VERSION 3.25)
project(wvs_consumer LANGUAGES CXX)
find_package(wvs CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE wvs::core wvs::estimation)
