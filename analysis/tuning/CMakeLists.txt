# wvs::tuning: the weight shape (n, m) that meets Eq. (2), exactly and optimised with NLopt
# (tuning.hpp); and the shape and gain that keep the closed loop stable over a sweep's variants
# (basin_tuning.hpp: sweeps of wvs::verification, spread over processes by wvs::parallel).
wvs_analysis_library(tuning PUBLIC wvs::core wvs::verification PRIVATE NLopt::nlopt wvs::simulation)
