#pragma once
/// @file options.hpp
/// The options of the arena's laws (docs/arena.md), plain data apart from their laws: a scenario's
/// `arena:` section holds them whether or not this build has the laws (wvs::arena_options, header
/// only; the laws and the definitions of validate() are wvs::arena's, built with ViSP).

#include <string>

#include "wvs/image_based_law.hpp"
#include "wvs/law_options.hpp"

namespace wvs {

/// The barrier of the visibility constraints.
struct VisibilityConstraint {
  /// Pixels: the barrier keeps a point at least this far inside each border (>= 0). A point seen
  /// closer than this (first seen, or seen again after it was lost) is held where it is, then at
  /// the deepest distance it reaches, up to the margin, less 0.1 px (VisibilityQpLaw::Workspace::deepest).
  double margin = 10.0;
  /// Pixels: a point closer than this to a border gets that border's barrier (> margin). 60 px is
  /// 12 % of the shipped 500-pixel images, where the paper's bell (n = m = 4) is already 0.03 (0.5 at
  /// 77 px, 0.01 at 57 px, 5e-61 at 30 px: wvs.bell): the weighted QP's barriers act where its
  /// weights have let go.
  double band = 60.0;
  /// 1/s: the barrier's rate; a point may approach the margin at most as fast as
  /// exp(-gain t) (>= 1e-3). 5/s is five times the shipped scenarios' lambda.
  double gain = 5.0;

  /// @throws wvs::InvalidInput ("margin", "band", "gain", after `path`) if a value is not finite,
  ///   margin < 0, band <= margin or gain < 1e-3.
  void validate(const std::string& path = "") const;
};

/// Options of the visibility QP law.
struct VisibilityQpLawOptions {
  /// The unconstrained law, held as it is: weighting on is the weighted QP law. Needs C recomputed
  /// or fixed, TaskInverse::kPseudo, no Eq. (8), no smooth start and all six dof (the QP's cost
  /// is Eq. (9)'s least squares; the other options have no QP form here and are refused).
  ImageBasedLawOptions law;
  VisibilityConstraint visibility;
  /// eps, relative to the task's scale: the cost's ridge is eps * ||A||_F^2 / 6 ||v||^2, A the
  /// cost's matrix (W L-hat, or C* W L-hat with C fixed), i.e. eps times the mean of its squared
  /// singular values. >= 0. 0 is allowed and exact when L-hat has full rank; the default 1e-8 keeps
  /// the QP strictly convex when points are lost (rank < 6) and moves a full-rank twist by a
  /// relative eps ||A||_F^2 / (6 sigma_6^2) (<= 1e-4 for a condition number of A up to 100),
  /// whatever the weights' scale. An absolute eps did not: once every remaining point's weight
  /// faded to 1e-5 it outweighed the task and the law stopped pulling them back (docs/arena.md).
  /// Floored at eps times 1e-100 of the same mean at the reference, unweighted (L*, or C* L*): with
  /// every weight below about 1e-50 the ridge no longer fades, so the QP stays in normal range
  /// (unfloored, a ridge of 1e-317 made vpQuadProg's SVD fail and GSL abort the process).
  double regularization = 1e-8;
  /// rho of the soft constraints, rho (sum sigma + sum sigma^2), sigma in pixels/s: > 0.
  double slack_penalty = 1e2;
  /// A slack above this (pixels/s) counts as used in the diagnostics (the solver's tolerance is 1e-6
  /// on the step; 1e-6 px/s is far below any motion the barrier acts on).
  double slack_tolerance = 1e-6;

  /// @throws wvs::InvalidInput naming the bad field ("regularization", "slack_penalty",
  ///   "visibility.*", or those of the law's options and the refused ones).
  void validate() const;
};

/// Options of visual predictive control (predictive_law.hpp).
struct PredictiveLawOptions {
  int prediction_horizon = 10;  ///< Np >= 1 periods
  int control_horizon = 2;      ///< Nc in [1, Np] twists
  double period = 0.04;         ///< T, s, > 0: the prediction's step (not the simulator's dt)
  /// r of the cost, in (normalized coordinates)^2 per (m/s)^2 (and per (rad/s)^2): >= 0.
  double velocity_weight = 1e-4;
  double margin = 10.0;  ///< pixels, >= 0
  /// |v_k| bounds (m/s, rad/s), each > 0: the solver's box (SLSQP needs one).
  Vector6d max_velocity = (Vector6d() << 0.5, 0.5, 0.5, 1.0, 1.0, 1.0).finished();
  double tolerance = 1e-8;    ///< SLSQP's relative tolerance on the twists
  int max_evaluations = 200;  ///< per call
  /// Constraint violation (pixels) accepted as feasible in the diagnostics.
  double constraint_tolerance = 1e-6;
  /// The predicted points track a reference trajectory instead of s*: at the horizon's step j
  /// (t_j = (j + 1) T) the target is s* + exp(-lambda t_j) (s - s*), s the points measured now and
  /// lambda = law.lambda (a scenario's control.lambda): the exponential reference trajectory of
  /// predictive functional control. With Np = Nc = 1, r = 0 and no active constraint the law is
  /// then the classic one with the gain (1 - exp(-lambda T)) / T (lambda to first order in
  /// lambda T), so that it servos at the pace of the other laws and its basin can be compared at
  /// the same gain. Off (default): the target is s* at every step, and the pace is set by T, Np and
  /// r (the one-step law's gain is 1 / T = 25 1/s at the defaults), not by lambda.
  bool reference_trajectory = false;
  /// The settings the one-step law shares (weighting: the paper's weights in the cost, and their
  /// shape; interaction; bounds check of the features). Refused: gain_matrix fixed, interaction mean or user-defined,
  /// control options (the MPC's bounds are max_velocity), the continuous inverse, Eq. (8).
  LawOptions law;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

}  // namespace wvs
