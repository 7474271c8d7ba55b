# wvs::verification: the assumptions of the stability argument checked along a trajectory
# (step_check, verify), the sweep over random variants, and their files (plots through wvs::io).
# positivity.cpp alone, as core's task.cpp: its own eigensolvers (real and complex) are most of its cost.
wvs_analysis_library(verification PUBLIC wvs::simulation PRIVATE wvs::io wvs::parallel SEPARATE positivity.cpp)
