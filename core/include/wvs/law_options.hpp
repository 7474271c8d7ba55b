#pragma once
/// @file law_options.hpp
/// The options every control law shares (the image-based law of Section III and the invariant law
/// of Section IV), and the choices of Eq. (4)-(9) they select: which interaction matrix L-hat the
/// law uses and how the combination matrix C is chosen.

#include "wvs/control.hpp"
#include "wvs/point_kernel.hpp"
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

/// Which inverse of the weighted task the law takes (with C recomputed).
enum class TaskInverse {
  kPseudo,      ///< (W L-hat)^+ W of Eq. (9): jumps when W L-hat loses rank (a weight reaching 0)
  kContinuous,  ///< L-hat^(+W) of Mansard et al. (2009), continuous in the weights (continuous_inverse.hpp)
};

/// What the invariant law does as S (Eq. 11) degenerates (fewer than three non-collinear weighted points).
enum class InvariantFallback {
  kNone,               ///< throw (InsufficientFeatures, DegenerateConfiguration): the law of Section IV only
  kBlendToImageBased,  ///< blend continuously towards the weighted image-based law as S loses rank
};

/// Options of a law, one default each, stated here and chosen for a robot user (the weight's n = m = 4,
/// which meets Eq. (2), BellShape; C recomputed; the real-time diagnostics). The invariant law uses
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

  // Graceful degradation and the continuous inverse. The defaults are those a robot wants: keep
  // servoing, continuously, whatever the remaining features still fix (the minimum-norm solution
  // of the rank-deficient task, as ViSP's vpServo with its pseudo-inverse), and stop only when no
  // point carries weight at all. `set_degradation_off` below restores the laws of the paper, which
  // stop (throw) below three weighted points or with a singular S.
  /// Below this many weighted points `compute` throws InsufficientFeatures; >= 1 (no point, no
  /// task). 3 is the paper's laws (the six dof need three points).
  int minimum_weighted_points = 1;
  /// The invariant law only: what it does as S degenerates (see InvariantLaw).
  InvariantFallback invariant_fallback = InvariantFallback::kBlendToImageBased;
  /// The blend of kBlendToImageBased, driven by the reciprocal condition number r of S (Eq. 11,
  /// image-normalized pixels): beta = smoothstep of log r between these two, invariant law at
  /// beta = 1 (r >= blend_rcond_high), weighted image-based law at beta = 0 (r <= blend_rcond_low).
  /// r scales as the square of the target's extent in the image (a target spanning a tenth of the
  /// image has r ~ 1e-2 to 1e-3), and falls to 0 as the square of the weight of the third-to-last
  /// weighted point. The band sits far below any target the invariant law serves well, so that it
  /// blends only on the way to a singular S, and far above kMaxSConditionNumber (r = 1e-12).
  double blend_rcond_low = 1e-7;
  double blend_rcond_high = 1e-5;
  /// The blend's second factor, driven by the rank of the invariant task: L_q of k weighted points
  /// has rank at most 2k - 5, so the six dof need six of them (a target of n < 6 points: all n).
  /// With w_k the weight gamma_uv of the k-th strongest point, k = min(6, n), the invariant law's
  /// share is also scaled by smoothstep((w_k - blend_weight_low) / (blend_weight_high -
  /// blend_weight_low)): invariant law in full while k points keep weight >= blend_weight_high, the
  /// weighted image-based law alone once the k-th has faded below blend_weight_low, before the
  /// invariant task loses rank (and not back to an invariant law of fewer points, whose S may be
  /// well conditioned while its task fixes one dof). 0 <= low < high <= 1, or both 0: the factor
  /// off (the blend on S alone). The band sits far above the weights at which the task loses rank
  /// (sigma_6 below kRankThreshold = 1e-6 of sigma_1); it blends the shipped invariant example of
  /// `wvs step` (sixth weight 0.0066, its invariant task of condition number 1.5e3).
  double blend_weight_low = 0.01;
  double blend_weight_high = 0.1;
  /// (W L-hat)^+ W (Eq. 9) or Mansard's continuous inverse; kContinuous needs C recomputed and
  /// Eq. (9) (no exact_weight_rate).
  TaskInverse inverse = TaskInverse::kPseudo;
  /// kContinuous: at most this many points in transition (0 < weight < 1) branch the sum (2^k
  /// terms); beyond, those closest to 0 or 1 are rounded and the diagnostics say so. In [0, 16].
  int max_transition_points = 12;
  /// kContinuous: threshold of the selective damping (ContinuousInverse): a subset whose singular
  /// values are all above inverse_damping times its largest gets its pseudo-inverse exactly, one
  /// below it is damped (Chiaverini 1997), continuously in its smallest singular value. 0 is
  /// Mansard's inverse exactly, whose subsets of few points can pass near singular
  /// configurations and make the twist spike (tests/core/graceful_degradation_test.cpp); in [0, 1).
  /// 1e-2, not 1e-3: on scenarios/paper-zoom.yaml, weighted-invariant-continuous at 1e-3 (and
  /// undamped) jumps where a subset passes near a singular configuration: dt : dt/10 ratio 2.56
  /// (undamped 2.77), peak deviation 108 mm (undamped 146 mm), against 10.39 and 33 mm at 1e-2
  /// (tests/simulation/simulator_test.cpp holds both). The nominal cost at 1e-2: the twist of
  /// examples/step-ibvs.json is within 8.5e-5 of Mansard's (relative), step-invariant.json's
  /// within 0.66 %. A scenario sets it as control.inverse_damping.
  double inverse_damping = 1e-2;

  /// The implementation of the per-point pass (point_kernel.hpp): the widest this CPU runs by
  /// default; the others for comparisons. Not a result-changing choice beyond the bounds that
  /// header states.
  PointKernel point_kernel = PointKernel::kAuto;

  /// @throws wvs::InvalidInput naming the bad field (lambda, weighting.n, weighting.m, the
  ///   control options, user_interaction not finite, given without kUserDefined or missing with it,
  ///   minimum_weighted_points, blend_rcond_low, blend_rcond_high, blend_weight_low,
  ///   blend_weight_high, inverse, max_transition_points, point_kernel kAvx2 on a CPU without it).
  void validate() const;
  /// @throws wvs::InvalidInput("user_interaction") unless it has `rows` rows (kUserDefined only).
  void validate_user_interaction(int rows) const;
};

/// LawDiagnostics::weights_effective, the one rule of both laws: the weights act on the twist only
/// if the weighted rows have more independent directions than the six dof (`independent_rows`: 2k
/// for k image points, at most 2k - 5 for the invariant task of k points), so that W L-hat is not
/// square in effect, where (W L-hat)^+ W = L-hat^-1; always with the continuous inverse, whose
/// subsets all enter; never without weighting.
inline bool weights_effective(const LawOptions& options, int independent_rows) {
  return options.weighting && (options.inverse == TaskInverse::kContinuous || independent_rows > 6);
}

/// Whether a law with these options may rescale weights that fade towards underflow
/// (rescale_faded_weights, weight.hpp): its twist must not change when every weight is multiplied
/// by one factor, which holds with weighting, the pseudo-inverse of Eq. (9) and C recomputed (the
/// image-based law adds: without Eq. 8's exact weight rate). Not with the continuous inverse (the
/// weights are its activations, in [0, 1]) nor with C fixed at the reference (e = C* W (s - s*)).
inline bool rescales_faded_weights(const LawOptions& options) {
  return options.weighting && options.inverse == TaskInverse::kPseudo && options.gain_matrix == GainMatrix::kRecomputed;
}

/// The options with graceful degradation off: the paper's laws, which throw below three weighted
/// points (and, invariant, with a singular S). Today's numbers of every tool use these.
inline void set_degradation_off(LawOptions& options) {
  options.minimum_weighted_points = 3;
  options.invariant_fallback = InvariantFallback::kNone;
}

}  // namespace wvs
