# wvs::core: the control laws and their mathematics. Depends on Eigen alone.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# In unity batches (cmake/WvsHelpers.cmake), which tests/ compiles again for wvs_core_no_malloc.
# task.cpp alone: its own SVD, LU and eigendecomposition are most of its cost, which a batch does
# not share, and alone it compiles beside the batches instead of after its batch-mates.
wvs_library_sources(WVS_CORE_SOURCES wvs_core SOURCES ${sources} SEPARATE task.cpp)
set(WVS_CORE_SOURCES ${WVS_CORE_SOURCES} PARENT_SCOPE)
add_library(wvs_core ${WVS_CORE_SOURCES})
add_library(wvs::core ALIAS wvs_core)
set_target_properties(wvs_core PROPERTIES EXPORT_NAME core OUTPUT_NAME wvs_core POSITION_INDEPENDENT_CODE ON)
target_include_directories(wvs_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wvs_core PUBLIC Eigen3::Eigen)
# The project is C++20; the public headers stay C++17 so older consumers (ViSP 3.5 among them) can include them.
target_compile_features(wvs_core PUBLIC cxx_std_17)
wvs_target_options(wvs_core)
wvs_unity_options(wvs_core)

install(TARGETS wvs_core EXPORT wvsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
