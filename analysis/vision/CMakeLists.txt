# wvs::vision_model: the `vision:` section of a scenario and the ImageTracker interface (plain data,
# no ViSP), so that every build can read such a scenario and refuse it without ViSP.
# wvs::vision: rendered images (vpImageSimulator) and vpDot2 trackers behind that interface; built
# only where ViSP is found (WVS_WITH_VISION, default ON). The simulation library links it then and
# defines WVS_HAVE_VISION (analysis/simulation/src/image_measurement.cpp).
add_library(wvs_vision_model INTERFACE)
add_library(wvs::vision_model ALIAS wvs_vision_model)
target_include_directories(wvs_vision_model INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(wvs_vision_model INTERFACE wvs::core)

option(WVS_WITH_VISION "Render images and track dots with ViSP for scenarios with a vision: section" ON)
set(WVS_VISION_FOUND OFF)
if(WVS_WITH_VISION)
  wvs_find_visp(QUIET COMPONENTS core robot blob io)
  if(VISP_FOUND)
    set(WVS_VISION_FOUND ON)
  else()
    message(STATUS "wvs: ViSP not found; scenarios with a vision: section are refused")
  endif()
endif()
set(WVS_VISION_FOUND ${WVS_VISION_FOUND} PARENT_SCOPE)

if(WVS_VISION_FOUND)
  add_library(wvs_vision ${CMAKE_CURRENT_SOURCE_DIR}/src/dot_tracker.cpp)
  add_library(wvs::vision ALIAS wvs_vision)
  set_target_properties(wvs_vision PROPERTIES EXPORT_NAME vision OUTPUT_NAME wvs_vision POSITION_INDEPENDENT_CODE ON
                        # ViSP 3.5's headers do not compile as C++20 (template-ids as constructor names).
                        CXX_STANDARD 17)
  target_link_libraries(wvs_vision PUBLIC wvs::vision_model PRIVATE ${VISP_LIBRARIES})
  target_include_directories(wvs_vision SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  wvs_target_options(wvs_vision)
  message(STATUS "wvs: rendered images and vpDot2 tracking with ViSP ${VISP_VERSION}")
endif()
