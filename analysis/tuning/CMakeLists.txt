# wvs::tuning: the weight shape (n, m) that meets Eq. (2), exactly and optimised with NLopt.
wvs_analysis_library(tuning PUBLIC wvs::core PRIVATE NLopt::nlopt)
