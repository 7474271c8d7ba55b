#pragma once
/// @file predictive_law.hpp
/// Visual predictive control with visibility constraints, after Allibert, Courtial and Chaumette,
/// "Predictive control for constrained image-based visual servoing" (IEEE T-RO 2010): the points
/// are predicted over Np periods T with the local model of their interaction matrices, and the
/// twists of the control horizon minimise the predicted image error:
///
///   min over V = (v_0 .. v_{Nc-1})   sum_{j=1..Np} ||s_j - s*||^2 + r sum_{k=0..Nc-1} ||v_k||^2
///   s_{j+1} = s_j + T L-hat(s_j, Z_j) v_j,  v_j = v_{Nc-1} for j >= Nc (held after the control horizon)
///   subject to every predicted pixel p_ij = K m_ij at least `margin` inside the image, and
///   |v_k| <= max_velocity componentwise (bounds of the solver).
///
/// With law.weighting (the law "weighted-mpc-visibility"), the paper's weights in the cost, the W
/// of Eq. (4) on each predicted error: point i's term is gamma_uv(p_i)^2 ||s_ij - s*_i||^2,
/// gamma_uv of its current pixel (Section III-A), held over the horizon (the law does not predict
/// its weights). A point that approaches a border fades out of the cost before it leaves, so the
/// twist stays continuous when it does (the unweighted cost drops its term at once); the
/// visibility constraints are not weighted.
///
/// s stacks the normalized coordinates of the measured points (a point not measured is neither
/// predicted nor constrained). L-hat: with InteractionEstimate::kCurrent, L(m_j, Z_j) re-evaluated
/// along the prediction, the depths propagated by the same model, Z_{j+1} = Z_j + T Z-dot_j with
/// Z-dot = -v_z - y Z w_x + x Z w_y (a point fixed in the object frame, explicit Euler as the
/// points); with kDesired, L(s*, Z*) constant (no depth is read). The current K is held over the
/// horizon (the law does not know a zoom's future). A point already closer than `margin` to a
/// border is held at its current distance instead (min of the two), so that v = 0 is always
/// feasible.
///
/// Solved with NLopt's SLSQP (analytic gradients: the sensitivities of the prediction, checked
/// against finite differences by the tests), warm-started from the last solution shifted by one
/// period. The law's gain is its horizon: LawOptions::lambda is not read (the unconstrained
/// one-step law below has lambda = 1 / T).
///
/// One-step reduction: with Np = Nc = 1, r = 0 and no active constraint the cost is
/// ||W (s + T L v - s*)||^2, minimised by v = -(1/T) (W L)^+ W (s - s*): the classic law (ibvs)
/// with lambda = 1 / T, or with the weights the weighted one (weighted-ibvs). The law holds that
/// law (`one_step_law`, core's ImageBasedLaw, weighted as the cost, graceful degradation on) for
/// its checks, its diagnostics, its weights and its first initial guess.
///
/// Defaults, the orders of magnitude of Allibert et al.'s experiments as this file's author
/// recalls them (the paper was not at hand to check): a prediction horizon of about ten periods,
/// a control horizon of one to a few twists, a 25 Hz camera; here Np = 10, Nc = 2, T = 0.04 s
/// (a 0.4 s horizon), r = 1e-4.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wvs/camera.hpp"
#include "wvs/features.hpp"
#include "wvs/arena/options.hpp"
#include "wvs/image_based_law.hpp"

namespace wvs {

/// What the solver says.
struct PredictiveDiagnostics {
  int status = 0;            ///< nlopt::result (> 0: converged; < 0: stopped, see `message`)
  std::string message;       ///< empty when the solver converged
  int evaluations = 0;       ///< cost evaluations of this call
  double cost = 0.0;         ///< at the answer
  double max_violation = 0.0;  ///< pixels: largest violation of a visibility constraint
  int active_constraints = 0;  ///< visibility constraints within 1e-6 px of their bound
  bool feasible = true;        ///< max_violation <= constraint_tolerance
};

class PredictiveLaw {
 public:
  struct Problem;  // the solver's data and NLopt's object (pimpl: no NLopt header in this one)
  struct Workspace {
    ImageBasedLaw::Workspace one_step;
    std::shared_ptr<Problem> problem;  ///< copies share it: one workspace per stream of calls
    std::vector<double> V;             ///< the last solution (6 Nc), the next call's warm start
    bool has_solution = false;
    PredictiveDiagnostics predictive;
    LawOutput output;
  };

  /// @throws wvs::InvalidInput as ImageBasedLaw's constructor or an option refused above.
  PredictiveLaw(const PredictiveLawOptions& options, ReferenceFeatures reference);

  int size() const { return one_step_.size(); }
  const PredictiveLawOptions& options() const { return options_; }
  const ImageBasedLaw& one_step_law() const { return one_step_; }
  Workspace make_workspace() const;

  /// One iteration: the one-step law (checks, weights, diagnostics), then SLSQP over the horizon;
  /// output.v_c = v_0. The diagnostics are the one-step law's, with gain NaN (no gain).
  /// @throws wvs::InvalidInput, wvs::InsufficientFeatures as ImageBasedLaw::compute.
  const LawOutput& compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot = std::nullopt) const;

  /// The cost of the horizon at V (6 Nc) and its gradient (if `gradient` is not empty), for the
  /// state the last `compute` set up in `ws`: exposed for the finite-difference test.
  double cost(const std::vector<double>& V, std::vector<double>& gradient, Workspace& ws) const;
  /// The visibility constraints c(V) <= 0 (pixels) and their Jacobian (row-major, m x 6 Nc, if
  /// `jacobian` is not empty); m = 4 n Np.
  void constraints(const std::vector<double>& V, std::vector<double>& c, std::vector<double>& jacobian,
                   Workspace& ws) const;
  int constraint_count() const { return 4 * size() * options_.prediction_horizon; }

 private:
  PredictiveLawOptions options_;
  ImageBasedLaw one_step_;
  MatrixX6d L_star_;
};

}  // namespace wvs
