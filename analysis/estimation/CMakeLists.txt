# wvs::estimation: the depth of each image point for the law's interaction matrix, from an object
# model (pose by Ceres' TinySolver) or from the camera's motion (inverse depths by Ceres), and the
# caller-side fallback. Depends on Ceres and wvs::core only, so that a robot program can link it
# without the rest of analysis/ (NLopt, gnuplot, yaml-cpp).
find_package(Ceres 2.1 REQUIRED)

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# pose_initialisation.cpp alone, as core's task.cpp: its own Ceres problem is most of its cost.
wvs_library_sources(sources wvs_estimation SOURCES ${sources} SEPARATE pose_initialisation.cpp)
add_library(wvs_estimation ${sources})
add_library(wvs::estimation ALIAS wvs_estimation)
set_target_properties(wvs_estimation PROPERTIES EXPORT_NAME estimation OUTPUT_NAME wvs_estimation
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(wvs_estimation PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Ceres is PRIVATE to the code but its headers are not in the public ones; a static wvs_estimation
# still needs the library at link time, which the exported target carries as $<LINK_ONLY:...>.
target_link_libraries(wvs_estimation PUBLIC wvs::core PRIVATE Ceres::ceres)
wvs_target_options(wvs_estimation)
wvs_unity_options(wvs_estimation)

install(TARGETS wvs_estimation EXPORT wvsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
