# wvs::visp: wvs::visp::Servo, the weighted image-based law in place of ViSP's vpServo
# (header wvs/visp/servo.hpp). Depends on wvs::core and ViSP alone; built and installed when ViSP
# is found (WVS_WITH_VISP), in an export set of its own so that find_package(wvs) asks for ViSP
# only with COMPONENTS visp (cmake/wvsConfig.cmake.in).
wvs_find_visp(QUIET COMPONENTS vs visual_features)
if(NOT VISP_FOUND)
  message(STATUS "wvs: ViSP not found; wvs::visp (wvs::visp::Servo) is not built")
  return()
endif()

add_library(wvs_visp src/servo.cpp)
add_library(wvs::visp ALIAS wvs_visp)
set_target_properties(wvs_visp PROPERTIES EXPORT_NAME visp OUTPUT_NAME wvs_visp POSITION_INDEPENDENT_CODE ON
                      # ViSP 3.5's headers do not compile as C++20 (template-ids as constructor names).
                      CXX_STANDARD 17)
target_include_directories(wvs_visp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# ViSP's types are in the public header: its include directories and libraries are public.
target_include_directories(wvs_visp SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(wvs_visp PUBLIC wvs::core visp_vs visp_visual_features visp_core)
target_compile_features(wvs_visp PUBLIC cxx_std_17)
wvs_target_options(wvs_visp)

install(TARGETS wvs_visp EXPORT wvsVispTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT wvsVispTargets NAMESPACE wvs:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wvs)
export(EXPORT wvsVispTargets NAMESPACE wvs:: FILE ${PROJECT_BINARY_DIR}/wvsVispTargets.cmake)
set(WVS_VISP_BUILT ON PARENT_SCOPE)
