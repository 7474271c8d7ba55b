#pragma once
/// @file law_options.hpp
/// The options every control law shares (the image-based law of Section III and the invariant law
/// of Section IV), and the choices of Eq. (4)-(9) they select: which interaction matrix L-hat the
/// law uses and how the combination matrix C is chosen.

#include "wvs/control.hpp"
#include "wvs/task.hpp"
#include "wvs/weight.hpp"

namespace wvs {

/// Which interaction matrix the law uses (ViSP's vpServo::vpServoIteractionMatrixType).
enum class InteractionEstimate {
  kCurrent,  ///< L(s, Z): current features and depth estimates, updated each iteration.
  kDesired,  ///< L(s*, Z*): computed once at the reference (Section VI-A-1).
  kMean,     ///< 0.5 (L + L*).
  /// LawOptions::user_interaction, constant (vpServo's USER_DEFINED): the law reads no depth and
  /// no current intrinsics for it; the weights still multiply its rows.
  kUserDefined,
};

/// How the combination matrix C of Eq. (4) is chosen.
enum class GainMatrix {
  kRecomputed,        ///< C = (W L-hat)^+ at every iteration (default).
  kFixedAtReference,  ///< C = (W* L*)^+, computed once with the reference weights (the paper).
};

/// Options of a law; defaults as in the paper (n = m = 3, C recomputed). The invariant law uses
/// them as they are (InvariantLawOptions); the image-based law adds Eq. (8)'s exact weight rate
/// (ImageBasedLawOptions).
struct LawOptions {
  double lambda = 0.5;  ///< gain of Eq. (7), 1/s
  bool weighting = true;
  BellShape shape;
  /// kCurrent needs the current K and depths; kDesired needs neither (the invariant law then
  /// reads no current intrinsics at all).
  InteractionEstimate interaction = InteractionEstimate::kCurrent;
  GainMatrix gain_matrix = GainMatrix::kRecomputed;
  /// What the diagnostics cost (LawDiagnostics): the counts, the rank (exact: the real-time
  /// solve's pivots decide it only where they provably agree with the singular values, task.cpp),
  /// the gain and the saturation scale cost nothing beyond the solve; true adds the singular
  /// values, the condition numbers of W L-hat and (invariant law) of S_p, through a 6 x 6
  /// eigendecomposition of about 1.2 us per iteration, which is also the solve then. False by
  /// default: the defaults are the real-time path (NaN in those three fields).
  bool full_diagnostics = false;

  // The control options of ViSP's vpServo and Corke's toolbox (control.hpp), applied after Eq. (9)
  // by both laws in the one place, apply_control.
  ControlOptions control;
  /// L-hat of InteractionEstimate::kUserDefined, unweighted: 2n x 6 (image-based law, rows of
  /// point i: 2i, 2i + 1) or 3n x 6 (invariant law, in the rows of q_i); empty otherwise.
  MatrixX6d user_interaction;

  /// @throws wvs::InvalidInput naming the bad field (lambda, weighting.n, weighting.m, the
  ///   control options, user_interaction not finite, given without kUserDefined or missing with it).
  void validate() const;
  /// @throws wvs::InvalidInput("user_interaction") unless it has `rows` rows (kUserDefined only).
  void validate_user_interaction(int rows) const;
};

}  // namespace wvs
