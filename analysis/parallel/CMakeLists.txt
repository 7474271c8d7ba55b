# wvs::parallel: indexed runs (the variants of a sweep, the points of a stability map, the
# candidates of a tuning) spread over the threads of this process and, built with MPI and started
# by mpirun, over its ranks; results gathered in index order so that they do not depend on how the
# work was spread. Depends on wvs::core for its errors only.
wvs_analysis_library(parallel PUBLIC wvs::core Threads::Threads)
if(WVS_MPI_FOUND)
  target_link_libraries(wvs_parallel PRIVATE MPI::MPI_CXX)
  target_compile_definitions(wvs_parallel PRIVATE WVS_HAVE_MPI)
endif()
