# A downstream CMake project finds wvs with find_package(wvs CONFIG REQUIRED) and links
# wvs::core and wvs::estimation (which brings Ceres), from the build tree and from an install prefix;
# it builds and runs the README's real-time loop, examples/realtime_loop.cpp, the same way.
set(WVS_CONSUMER_SOURCE ${CMAKE_CURRENT_LIST_DIR}/consumer)
set(WVS_CONSUMER_WORK ${CMAKE_BINARY_DIR}/package-test)

add_test(NAME package_consumer_from_build_tree
         COMMAND sh -c "rm -rf '${WVS_CONSUMER_WORK}/from-build' && \
${CMAKE_COMMAND} -S '${WVS_CONSUMER_SOURCE}' -B '${WVS_CONSUMER_WORK}/from-build' -Dwvs_DIR='${CMAKE_BINARY_DIR}' \
-DCMAKE_CXX_COMPILER='${CMAKE_CXX_COMPILER}' -DCMAKE_CXX_FLAGS='${CMAKE_CXX_FLAGS}' -DCMAKE_EXE_LINKER_FLAGS='${CMAKE_EXE_LINKER_FLAGS}' && \
${CMAKE_COMMAND} --build '${WVS_CONSUMER_WORK}/from-build' && '${WVS_CONSUMER_WORK}/from-build/consumer' && \
'${WVS_CONSUMER_WORK}/from-build/realtime_loop'")

add_test(NAME package_consumer_from_install_prefix
         COMMAND sh -c "rm -rf '${WVS_CONSUMER_WORK}/prefix' '${WVS_CONSUMER_WORK}/from-install' && \
${CMAKE_COMMAND} --install '${CMAKE_BINARY_DIR}' --prefix '${WVS_CONSUMER_WORK}/prefix' --component Unspecified > /dev/null && \
${CMAKE_COMMAND} -S '${WVS_CONSUMER_SOURCE}' -B '${WVS_CONSUMER_WORK}/from-install' -DCMAKE_PREFIX_PATH='${WVS_CONSUMER_WORK}/prefix' \
-DCMAKE_CXX_COMPILER='${CMAKE_CXX_COMPILER}' -DCMAKE_CXX_FLAGS='${CMAKE_CXX_FLAGS}' -DCMAKE_EXE_LINKER_FLAGS='${CMAKE_EXE_LINKER_FLAGS}' && \
${CMAKE_COMMAND} --build '${WVS_CONSUMER_WORK}/from-install' && '${WVS_CONSUMER_WORK}/from-install/consumer' && \
'${WVS_CONSUMER_WORK}/from-install/realtime_loop'")
set_tests_properties(package_consumer_from_build_tree package_consumer_from_install_prefix PROPERTIES
                     LABELS package TIMEOUT 300)
