# wvs::arena_options: the options of the arena's laws (wvs/arena/options.hpp), plain data that a
# scenario holds in every build, so that every build reads an `arena:` section and names the laws.
add_library(wvs_arena_options INTERFACE)
add_library(wvs::arena_options ALIAS wvs_arena_options)
target_include_directories(wvs_arena_options INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(wvs_arena_options INTERFACE wvs::core)

# The laws need ViSP's vpQuadProg: built with -DWVS_WITH_VISP=ON and libvisp-dev found.
set(WVS_ARENA_FOUND OFF)
if(WVS_WITH_VISP)
  wvs_find_visp(COMPONENTS core)
  if(VISP_FOUND)
    set(WVS_ARENA_FOUND ON)
  endif()
endif()
set(WVS_ARENA_FOUND ${WVS_ARENA_FOUND} PARENT_SCOPE)
if(NOT WVS_ARENA_FOUND)
  return()
endif()

# wvs::arena: the comparator laws of docs/arena.md (visibility QP with ViSP's vpQuadProg, the
# weighted QP, visual predictive control with NLopt's SLSQP). Core's laws and weights are used as
# they are; ViSP stays a private dependency (no ViSP header in wvs/arena/*.hpp).
# GSL: ViSP 3.5's SVDs run on it; the QP law turns its abort-on-error handler off (visibility_qp_law.cpp).
find_package(GSL REQUIRED)
wvs_analysis_library(arena PUBLIC wvs::arena_options PRIVATE ${VISP_LIBRARIES} GSL::gsl NLopt::nlopt)
target_include_directories(wvs_arena SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
# ViSP 3.5's headers are not C++20 (vpArray2D's constructors are declared with template-ids): this
# target alone is C++17, which core's headers support (cxx_std_17), and no ViSP type crosses its API.
set_target_properties(wvs_arena PROPERTIES CXX_STANDARD 17)
