# wvs::simulation: scenario types, the law factory (servo_law), the closed loop (simulator), the
# estimated depth sources and the depth study. No gnuplot, no YAML: figures and file formats are io's.
# The arena's and the vision section's option structs are part of a scenario in every build.
# image_measurement.cpp is an object of its own: tests/CMakeLists.txt links it again, compiled
# without WVS_HAVE_VISION, ahead of this library, which must then never need the library's copy.
wvs_analysis_library(simulation PUBLIC wvs::core wvs::estimation wvs::vision_model wvs::arena_options
                     SEPARATE image_measurement.cpp)
if(WVS_ARENA_FOUND)
  target_link_libraries(wvs_simulation PUBLIC wvs::arena)
  target_compile_definitions(wvs_simulation PUBLIC WVS_WITH_ARENA=1)
endif()
# The vision: section renders and tracks through wvs::vision where ViSP is found (image_measurement.cpp).
if(WVS_VISION_FOUND)
  target_link_libraries(wvs_simulation PRIVATE wvs::vision)
  target_compile_definitions(wvs_simulation PRIVATE WVS_HAVE_VISION)
endif()
