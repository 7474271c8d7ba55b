find_package(benchmark REQUIRED)
# benches/foo_benchmark.cpp times foo; one Google Benchmark program each. scripts/bench.sh runs
# them all and tables the results (bench_table). Each links the library of what it times: the
# core benchmarks wvs::core alone; the simulator wvs::simulation (and the YAML reader, wvs::io, for
# the shipped scenario); depth estimation wvs::estimation alone, as a robot program links it.
set(WVS_BENCHMARK_LIBS_simulator_benchmark wvs::simulation wvs::io)
set(WVS_BENCHMARK_LIBS_depth_estimation_benchmark wvs::estimation)
set(WVS_BENCHMARK_LIBS_arena_benchmark wvs::arena wvs::simulation)
file(GLOB WVS_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
# The arena's laws need wvs::arena (ViSP): no arena benchmark without it.
if(NOT TARGET wvs_arena)
  list(FILTER WVS_BENCHMARKS EXCLUDE REGEX "arena_benchmark\\.cpp$")
endif()
foreach(source ${WVS_BENCHMARKS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  if(DEFINED WVS_BENCHMARK_LIBS_${name})
    target_link_libraries(${name} PRIVATE ${WVS_BENCHMARK_LIBS_${name}} benchmark::benchmark)
  else()
    target_link_libraries(${name} PRIVATE wvs::core benchmark::benchmark)
  endif()
  # WVS_SOURCE_DIR, the checkout (the simulator benchmark reads the shipped scenarios).
  target_link_libraries(${name} PRIVATE wvs_source_dir)
  wvs_target_options(${name})
endforeach()

# The peer: ViSP's vpServo timed in the same program as the laws (servo_law_benchmark), on the
# same inputs. Only with -DWVS_WITH_VISP=ON (Debian's libvisp-dev).
if(WVS_WITH_VISP)
  wvs_find_visp(REQUIRED COMPONENTS vs visual_features)
  add_library(wvs_bench_visp OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/visp/vpservo_peer.cpp)
  target_link_libraries(wvs_bench_visp PRIVATE wvs::core benchmark::benchmark)
  target_include_directories(wvs_bench_visp SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  # ViSP 3.5's headers do not compile as C++20 (template-ids as constructor names).
  set_target_properties(wvs_bench_visp PROPERTIES CXX_STANDARD 17)
  wvs_target_options(wvs_bench_visp)
  target_link_libraries(servo_law_benchmark PRIVATE wvs_bench_visp ${VISP_LIBRARIES})
endif()

# JSON of Google Benchmark -> markdown table: ratios to vpServo, exponent of the cost in n.
find_package(nlohmann_json 3.10 REQUIRED)
add_executable(bench_table ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_table.cpp)
target_link_libraries(bench_table PRIVATE nlohmann_json::nlohmann_json)
wvs_target_options(bench_table)

# Rendering and tracking one frame (wvs::vision, only where ViSP is found), beside the analytic
# measurement of the same frame (docs/vision.md).
if(TARGET wvs_vision)
  add_executable(dot_tracker_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/vision/dot_tracker_benchmark.cpp)
  target_link_libraries(dot_tracker_benchmark PRIVATE wvs::vision benchmark::benchmark)
  wvs_target_options(dot_tracker_benchmark)
endif()
