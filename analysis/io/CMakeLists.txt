# wvs::io: figures (gnuplot through gnuplot-iostream), the report of `wvs simulate`, the files of
# `wvs depth`, typed JSON fields, the enum names, the scenario YAML reader and `wvs step`'s JSON.
wvs_analysis_library(io PUBLIC wvs::simulation nlohmann_json::nlohmann_json
                     PRIVATE yaml-cpp Boost::iostreams Boost::filesystem Boost::system)
target_compile_definitions(wvs_io PRIVATE WVS_GNUPLOT="${GNUPLOT_EXECUTABLE}")
