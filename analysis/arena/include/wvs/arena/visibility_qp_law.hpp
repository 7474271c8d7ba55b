#pragma once
/// @file visibility_qp_law.hpp
/// The visibility QP law of the arena: the image-based law of Section III with the image border as
/// a constraint instead of (or as well as) a weight, the approach of Kermorgant and Chaumette,
/// "Dealing with constraints in sensor-based robot control" (IEEE T-RO 2014), solved with ViSP's
/// active-set QP solver (vpQuadProg, the field's own, warm-started from the last active set):
///
///   v = argmin ||Q v - r||^2 + eps ||v||^2
///       Q = W L-hat, r = -lambda W (s - s*) + W s*-dot      (C recomputed: Eq. 9 as least squares)
///       Q = C* W L-hat, r = C* (...)                        (C = (W* L*)^+ fixed, the paper's text)
///   subject to, for each measured point i within `band` pixels of a border, the first-order
///   barrier on its predicted pixel velocity p-dot_i = K_2x2 L_i v (L_i its 2 x 6 interaction
///   matrix, K_2x2 = [fx s; 0 fy]):
///       u-dot_i >= -gain (u_i - (u_min + margin)),   u-dot_i <= gain ((u_max - margin) - u_i),
///   the same in v. With bounds on |v| (the control options' max_velocity) the answer is then
///   scaled as core scales a twist (control.hpp), not bounded by QP rows: vpQuadProg's active-set
///   loop has no iteration cap, and box rows beside the slack rows made it cycle in a test.
///
/// W = diag(gamma_uv) (weighting on: the weighted QP law, which none of the papers ran) or 1 on
/// the measured points (weighting off). Without a constraint that binds this is the image-based
/// law itself: the law first takes the unconstrained twist (core's ImageBasedLaw, the same
/// options; with eps > 0 core's solve of the task augmented by sqrt(eps) I) and calls the QP solver
/// only when that twist violates a barrier, so with eps = 0 and no active constraint the two laws
/// agree to the last bit.
///
/// Soft constraints: every barrier row j has a slack sigma_j >= 0 (pixels/s), G v - sigma <= h, at
/// the cost slack_penalty (sum sigma_j + sum sigma_j^2). The linear part makes the penalty exact:
/// sigma = 0 whenever the hard constraints are feasible and their multipliers stay below
/// slack_penalty (the multipliers of the shipped scenarios are below 1e-3); when they are not
/// (points on opposite borders, a zoom pushing every point out), the slack is used and the
/// diagnostics say so.
///
/// A const law plus a workspace, as the core laws. Where it allocates: nothing on the path where
/// the unconstrained twist satisfies every barrier (a test under EIGEN_RUNTIME_NO_MALLOC); when the
/// QP solver runs, vpQuadProg allocates its vpMatrix temporaries on every call (its interface takes
/// and returns vpMatrix / vpColVector by value internally, and its active set is a std::vector),
/// which this law cannot avoid short of a second QP solver; the workspace keeps the problem's
/// vpMatrix buffers so that only the solver's own temporaries are new.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "wvs/camera.hpp"
#include "wvs/features.hpp"
#include "wvs/arena/options.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/interaction.hpp"

namespace wvs {

/// What the QP adds to the law's diagnostics.
struct VisibilityQpDiagnostics {
  int constraints = 0;         ///< barrier rows built (points in the band, per border)
  int active_constraints = 0;  ///< barrier rows at their bound at the answer (to 1e-9 px/s relative)
  int active_bounds = 0;       ///< components at their bound after the saturation scaled the twist
  bool solved_qp = false;      ///< false: the unconstrained twist satisfied every barrier
  bool slack_used = false;     ///< a barrier could not be met: the soft constraints relaxed it
  double max_slack = 0.0;      ///< pixels/s
  bool warm_started = false;   ///< the solver started from the last call's active set
  double regularization = 0.0; ///< the ridge applied: options' eps * ||A||_F^2 / 6
};

class VisibilityQpLaw {
 public:
  struct Workspace {
    ImageBasedLaw::Workspace law;
    /// The QP's rows: A = W L-hat (2n x 6) and b = W (s - s*) of the measured points.
    MatrixX6d A;
    Eigen::VectorXd b;
    Eigen::VectorXd f;
    /// The barriers: G v <= h (at most 4n rows; `rows` in use), each with its point and border.
    MatrixX6d G;
    Eigen::VectorXd h;
    Eigen::VectorXi row_point;
    Eigen::VectorXi row_border;  ///< 0 u_min, 1 u_max, 2 v_min, 3 v_max
    int rows = 0;
    /// Per point (column) and border (row, as row_border): the largest distance to that border, in
    /// pixels, since the point was last measured without a break; NaN while it is not measured.
    /// The barrier keeps the point min(margin, that distance) inside: a point that enters (or is
    /// first seen) inside the margin is held where it is, not kicked back to the margin at once,
    /// and the margin it is held to grows back as it moves inward. The one state the law keeps
    /// between calls: a stateless caller (`wvs step`, a new workspace per call) gets the hold of a
    /// first call, min(margin, distance).
    Eigen::Array4Xd deepest;
    Eigen::VectorXd residual;  ///< G v - h of the unconstrained twist (4n; `rows` in use)
    Eigen::VectorXd slack;     ///< sigma_j of the answer (4n; `rows` in use; 0 without the QP)
    /// The last call's rows (point * 4 + border), for the warm start: vpQuadProg's active set is
    /// a list of row indices, valid only if the rows are the same.
    std::vector<int> last_signature;
    std::vector<int> signature;
    /// The solver and its buffers (pimpl: no ViSP header in this one). Copies of a workspace share
    /// it: make one workspace per stream of calls.
    struct Solver;
    std::shared_ptr<Solver> solver;
    LawDiagnostics scratch_diagnostics;
    TaskSolverWorkspace task_solver;
    MatrixX6d A_augmented;
    Eigen::VectorXd b_augmented;
    Eigen::VectorXd f_augmented;
    VisibilityQpDiagnostics qp;
    LawOutput output;
  };

  /// @throws wvs::InvalidInput as ImageBasedLaw's constructor, or an option VisibilityQpLawOptions
  ///   refuses.
  VisibilityQpLaw(const VisibilityQpLawOptions& options, ReferenceFeatures reference);

  int size() const { return law_.size(); }
  const VisibilityQpLawOptions& options() const { return options_; }
  const ImageBasedLaw& unconstrained_law() const { return law_; }
  Workspace make_workspace() const;

  /// One iteration: the unconstrained law (its checks, weights and diagnostics), then the QP if a
  /// barrier binds, then the saturation of the control options. The twist in output.v_c;
  /// output.diagnostics are the unconstrained law's (rank and counts) with this law's
  /// saturation_scale; ws.qp holds the QP's.
  /// @param camera current camera: its bounds are the image's borders, its K the barrier's K_2x2.
  /// @throws wvs::InvalidInput, wvs::InsufficientFeatures, wvs::DegenerateConfiguration as
  ///   ImageBasedLaw::compute; wvs::Error("vpQuadProg ...") if the solver fails on the soft problem
  ///   or returns a non-finite answer (always feasible, so a numerical failure). Constructing the
  ///   law turns GSL's abort-on-error handler off for the process (ViSP 3.5's SVDs run on GSL).
  const LawOutput& compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot = std::nullopt) const;

 private:
  VisibilityQpLawOptions options_;
  ImageBasedLaw law_;
  MatrixX6d L_star_;  // L(s*, Z*), unweighted
  double reference_cost_scale_ = 0.0;  // ||L*||_F^2 / 6, or ||C* L*||_F^2 / 6 with C fixed

  void stack(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
             const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const;
  void solve_qp(Workspace& ws) const;
};

}  // namespace wvs
