#pragma once
/// @file verification.hpp
/// `wvs verify`: checks, along the simulated trajectory of a scenario, the two assumptions the
/// paper's stability argument rests on (Section III-B), and compares Eq. (9) with the exact law
/// of Eq. (8).
///
/// At every control step of each law, with W the law's weights (gamma_uv on the rows of each
/// point; 1 on the measured points of an unweighted law), L-hat the interaction matrix the law
/// uses and L the true one (the same formula with the true depths and the true current K):
///
///  - the paper's condition: lambda_min of the symmetric part of C* W L, C* = (W* L*)^+ (the text
///    after Eq. 9: then e converges if C* W L > 0);
///  - the closed loop: with the law's own C (recomputed or fixed), e-dot = -lambda M e with
///    M = C W L (C W L-hat)^-1, so the law converges locally if M + M^T > 0: lambda_min of the
///    symmetric part of M (this is the verdict's positivity; with L-hat = L it is exactly 1);
///  - the term Eq. (9) drops from Eq. (8): |(C W L-hat)^-1 C W-dot (s - s*)| / |v_c|, with
///    w_i-dot = grad gamma_uv(p_i) . p_i-dot from the analytic gradient (`point_weight`) and the
///    true image motion p_i-dot = K-dot m_i + K_2x2 L_i (v_c + v_perturbation) (zoom included).
///
/// For the invariant laws s = q and L = L_q (Section IV); W-dot (s - s*) is taken as the paper
/// writes it (rows w_i-dot (q_i - q_i*)), not counting that q and q* themselves move with the weights.

#include "wvs/verification/margins.hpp"
#include "wvs/verification/margins_plots.hpp"
#include "wvs/verification/positivity.hpp"
#include "wvs/verification/step_check.hpp"
#include "wvs/verification/sweep.hpp"
#include "wvs/verification/sweep_replay.hpp"
#include "wvs/verification/sweep_writers.hpp"
#include "wvs/verification/verification_plots.hpp"
#include "wvs/verification/verify.hpp"
