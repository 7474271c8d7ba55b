# wvs::visp::Servo (analysis/visp/) and ViSP's tutorials ported to it (examples/visp/). Included by
# tests/visp/CMakeLists.txt, after find_package(VISP).
if(NOT TARGET wvs_visp)
  return()
endif()

wvs_add_test(servo_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/servo_test.cpp LIBS wvs::visp ${VISP_LIBRARIES} LABELS visp)
set_target_properties(servo_test PROPERTIES CXX_STANDARD 17)  # ViSP 3.5's headers are not C++20

# The adapter's own source against the core compiled with EIGEN_RUNTIME_NO_MALLOC (tests/CMakeLists.txt),
# and its own malloc, which a sanitizer's allocator would conflict with.
if(NOT WVS_SANITIZE)
  wvs_add_test(servo_no_malloc_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/servo_no_malloc_test.cpp
               ${PROJECT_SOURCE_DIR}/analysis/visp/src/servo.cpp LIBS wvs_core_no_malloc ${VISP_LIBRARIES}
               LABELS visp;no_malloc)
  target_include_directories(servo_no_malloc_test PRIVATE ${PROJECT_SOURCE_DIR}/analysis/visp/include)
  target_include_directories(servo_no_malloc_test SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  set_target_properties(servo_no_malloc_test PROPERTIES CXX_STANDARD 17)
endif()

# The tutorials, built against the INSTALLED package (as tests/package/ does): install into a
# prefix of its own, configure tests/visp/tutorials (examples/visp and ViSP's originals) against it.
set(WVS_TUTORIALS_WORK ${CMAKE_BINARY_DIR}/package-test/visp-tutorials)
set(WVS_TUTORIALS ${WVS_TUTORIALS_WORK}/build)
add_test(NAME visp_tutorials_build_against_installed_package
         COMMAND sh -c "rm -rf '${WVS_TUTORIALS_WORK}' && \
${CMAKE_COMMAND} --install '${CMAKE_BINARY_DIR}' --prefix '${WVS_TUTORIALS_WORK}/prefix' --component Unspecified > /dev/null && \
${CMAKE_COMMAND} -S '${CMAKE_CURRENT_LIST_DIR}/tutorials' -B '${WVS_TUTORIALS}' -DCMAKE_PREFIX_PATH='${WVS_TUTORIALS_WORK}/prefix' \
-DCMAKE_CXX_COMPILER='${CMAKE_CXX_COMPILER}' -DCMAKE_BUILD_TYPE=Release > /dev/null && \
${CMAKE_COMMAND} --build '${WVS_TUTORIALS}' -j2 > /dev/null")
set_tests_properties(visp_tutorials_build_against_installed_package PROPERTIES
                     FIXTURES_SETUP visp_tutorials LABELS "visp;package" TIMEOUT 600)

set(compare ${WVS_TUTORIALS}/compare_twists)
set(ports ${WVS_TUTORIALS}/ports)
# ibvs-4pts and boost-vs, weighting off: vpServo's twists to 1e-12 at every iteration (normal
# equations against ViSP's SVD: cond(L)^2 eps per step with cond(L) ~ 30, over poses that drift
# apart by as much).
foreach(tutorial tutorial-ibvs-4pts tutorial-boost-vs)
  string(REPLACE "-" "_" name ${tutorial})
  add_test(NAME visp_${name}_port_gives_vpservo_twists
           COMMAND sh -c "cd '${WVS_TUTORIALS}' && '${ports}/${tutorial}' > ${tutorial}.txt && \
'./${tutorial}-vpservo' > ${tutorial}-vpservo.txt && '${compare}' agree ${tutorial}.txt ${tutorial}-vpservo.txt 1e-12")
  set_tests_properties(visp_${name}_port_gives_vpservo_twists PROPERTIES FIXTURES_REQUIRED visp_tutorials LABELS visp)
endforeach()
# Negative control: the comparison fails (exit 1, not 2) on two different laws (adaptive gain and
# smooth start against a constant gain), over the iterations both run.
add_test(NAME visp_tutorial_comparison_can_fail
         COMMAND sh -c "cd '${WVS_TUTORIALS}' && '${ports}/tutorial-boost-vs' > boost.txt && \
'./tutorial-ibvs-4pts-vpservo' > ibvs-vpservo.txt && head -n 90 boost.txt > boost-90.txt && \
head -n 90 ibvs-vpservo.txt > ibvs-vpservo-90.txt; '${compare}' agree boost-90.txt ibvs-vpservo-90.txt 1e-12; test $? -eq 1")
set_tests_properties(visp_tutorial_comparison_can_fail PROPERTIES FIXTURES_REQUIRED visp_tutorials LABELS visp)

# A point leaves the image: the largest twist step at 40 ms over the same at 4 ms, ~10 for a
# continuous twist and ~1 for a jump. The weighted port must be at least 5 (halfway), vpServo at most 2.
add_test(NAME visp_tutorial_leaving_point_weighted_twist_is_continuous
         COMMAND sh -c "cd '${WVS_TUTORIALS}' && '${ports}/tutorial-ibvs-4pts-leaving' 0.04 > leaving-40.txt && \
'${ports}/tutorial-ibvs-4pts-leaving' 0.004 > leaving-4.txt && '${compare}' continuity leaving-40.txt leaving-4.txt 5 20")
add_test(NAME visp_tutorial_leaving_point_vpservo_twist_jumps
         COMMAND sh -c "cd '${WVS_TUTORIALS}' && ./tutorial-ibvs-4pts-leaving-vpservo 0.04 > leaving-vpservo-40.txt && \
./tutorial-ibvs-4pts-leaving-vpservo 0.004 > leaving-vpservo-4.txt && '${compare}' continuity leaving-vpservo-40.txt leaving-vpservo-4.txt 0 2")
set_tests_properties(visp_tutorial_leaving_point_weighted_twist_is_continuous visp_tutorial_leaving_point_vpservo_twist_jumps
                     PROPERTIES FIXTURES_REQUIRED visp_tutorials LABELS visp)

# The ports differ from ViSP's tutorials in the lines marked "wvs:" only: two (the include, the
# class), three with the weights (setWeighting).
foreach(pair "tutorial-ibvs-4pts;2" "tutorial-boost-vs;2" "tutorial-ibvs-4pts-leaving;3")
  list(GET pair 0 tutorial)
  list(GET pair 1 lines)
  string(REPLACE "-" "_" name ${tutorial})
  add_test(NAME visp_${name}_port_changes_${lines}_lines
           COMMAND sh -c "d=$(diff '${CMAKE_CURRENT_LIST_DIR}/tutorials/${tutorial}-vpservo.cpp' '${PROJECT_SOURCE_DIR}/examples/visp/${tutorial}.cpp'); \
echo \"$d\"; test $(echo \"$d\" | grep -c '^> .*// wvs: ') -eq ${lines} && test $(echo \"$d\" | grep -c '^>') -eq ${lines} && \
test $(echo \"$d\" | grep -c '^<') -le ${lines}")
  set_tests_properties(visp_${name}_port_changes_${lines}_lines PROPERTIES LABELS visp)
endforeach()
