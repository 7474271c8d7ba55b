# wvs::arena: the comparator laws of docs/arena.md (visibility QP with ViSP's vpQuadProg, the
# weighted QP, visual predictive control with NLopt's SLSQP). Core's laws and weights are used as
# they are; ViSP stays a private dependency (no ViSP header in wvs/arena/*.hpp).
wvs_analysis_library(arena PUBLIC wvs::core PRIVATE ${VISP_LIBRARIES} NLopt::nlopt)
target_include_directories(wvs_arena SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
# ViSP 3.5's headers are not C++20 (vpArray2D's constructors are declared with template-ids): this
# target alone is C++17, which core's headers support (cxx_std_17), and no ViSP type crosses its API.
set_target_properties(wvs_arena PROPERTIES CXX_STANDARD 17)
