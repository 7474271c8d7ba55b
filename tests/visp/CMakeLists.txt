# The classic law against ViSP's vpServo itself (optional: -DWVS_WITH_VISP=ON, libvisp-dev).
# In a folder of its own: ViSP's package config appends -fopenmp and -fPIC to CMAKE_CXX_FLAGS, which
# in tests/ would reach every test there (Eigen then runs its products on OpenMP threads) and make
# their objects differ with WVS_WITH_VISP.
wvs_find_visp(REQUIRED COMPONENTS vs visual_features robot)
wvs_add_test(visp_agreement_test SOURCES visp_agreement_test.cpp LIBS wvs::core ${VISP_LIBRARIES} LABELS core;visp)
target_include_directories(visp_agreement_test SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
# ViSP 3.5's headers do not compile as C++20 (template-ids as constructor names).
set_target_properties(visp_agreement_test PROPERTIES CXX_STANDARD 17)
# wvs::visp::Servo and the ViSP tutorials ported to it.
include(${CMAKE_CURRENT_SOURCE_DIR}/visp_servo_tests.cmake)
