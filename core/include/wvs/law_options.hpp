#pragma once
/// @file law_options.hpp
/// The options every control law shares (the image-based law of Section III and the invariant law
/// of Section IV), and the choices of Eq. (4)-(9) they select: which interaction matrix L-hat the
/// law uses and how the combination matrix C is chosen.

#include "wvs/weight.hpp"

namespace wvs {

/// Which interaction matrix the law uses (ViSP's vpServo::vpServoIteractionMatrixType).
enum class InteractionEstimate {
  kCurrent,  ///< L(s, Z): current features and depth estimates, updated each iteration.
  kDesired,  ///< L(s*, Z*): computed once at the reference (Section VI-A-1).
  kMean,     ///< 0.5 (L + L*).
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
  bool full_diagnostics = true;  ///< singular values of W L-hat (an eigendecomposition, ~2 us)

  /// @throws wvs::InvalidInput naming the bad field (lambda, weighting.n, weighting.m).
  void validate() const;
};

}  // namespace wvs
