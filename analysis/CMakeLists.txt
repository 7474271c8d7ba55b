# wvs::analysis: tools around the control law (tuning with NLopt, verification, simulation,
# reports and plots), and the wvs program. Depth estimation is its own library, wvs::estimation.
add_subdirectory(estimation)
find_package(NLopt 2.7 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams filesystem system)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)

# One source per concept; the pairing header/source/test is by name.
file(GLOB WVS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wvs_analysis ${WVS_ANALYSIS_SOURCES})
add_library(wvs::analysis ALIAS wvs_analysis)
set_target_properties(wvs_analysis PROPERTIES EXPORT_NAME analysis OUTPUT_NAME wvs_analysis)
target_include_directories(wvs_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wvs_analysis
  PUBLIC wvs::core wvs::estimation nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt yaml-cpp Boost::iostreams Boost::filesystem Boost::system Threads::Threads)
target_compile_definitions(wvs_analysis PRIVATE WVS_GNUPLOT="${GNUPLOT_EXECUTABLE}"
                           WVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wvs_target_options(wvs_analysis)

# The wvs program: each analysis/cli/<command>.cpp registers one subcommand.
file(GLOB WVS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(wvs ${WVS_CLI_SOURCES})
target_link_libraries(wvs PRIVATE wvs::analysis CLI11::CLI11 yaml-cpp Threads::Threads)
target_compile_definitions(wvs PRIVATE WVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wvs_target_options(wvs)
