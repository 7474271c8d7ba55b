# wvs::simulation: scenario types, the law factory (servo_law), the closed loop (simulator), the
# estimated depth sources and the depth study. No gnuplot, no YAML: figures and file formats are io's.
wvs_analysis_library(simulation PUBLIC wvs::core wvs::estimation wvs::vision_model)
# The vision: section renders and tracks through wvs::vision where ViSP is found (image_measurement.cpp).
if(WVS_VISION_FOUND)
  target_link_libraries(wvs_simulation PRIVATE wvs::vision)
  target_compile_definitions(wvs_simulation PRIVATE WVS_HAVE_VISION)
endif()
