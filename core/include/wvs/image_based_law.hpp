#pragma once
/// @file image_based_law.hpp
/// The weighted image-based law of Section III: s stacks the normalized coordinates m_i = K^-1 p_i
/// of the points, W = diag(gamma_uv^i) (each weight on the two rows of its point), and Eq. (9)
/// gives the camera twist. With weighting off, W is 1 on measured points and 0 elsewhere, which
/// drops the points that left the image from the stacks: the classic law of ViSP's vpServo.
///
/// A const law plus a mutable workspace (Pinocchio's Model/Data): `compute` allocates nothing
/// once the workspace is built for the law's number of points.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "wvs/camera.hpp"
#include "wvs/continuous_inverse.hpp"
#include "wvs/features.hpp"
#include "wvs/indirect.hpp"
#include "wvs/law_options.hpp"
#include "wvs/task.hpp"
#include "wvs/weight.hpp"

namespace wvs {

namespace detail {
struct ImagePointColumns;      // image_point_kernel.hpp (not installed)
struct ReferencePointColumns;  // the same
}  // namespace detail

/// Options of the image-based law: those of every law, and Eq. (8)'s exact weight rate.
struct ImageBasedLawOptions : LawOptions {
  /// Eq. (8) instead of Eq. (9): keep the term C W-dot (s - s*) that Eq. (9) drops. It is linear
  /// in v through the image motion: w_i-dot = grad gamma_uv(p_i) . p_i-dot with p_i-dot = K L_i v
  /// (K the current intrinsics, L_i the law's L-hat), so W-dot (s - s*) = D v, D stacking
  ///   D_i = (m_i - m_i*) grad gamma_uv(p_i)^T K_2x2 L-hat_i   (2 x 6 per point),
  /// and v = (C (W L-hat + D))^-1 (-lambda e + C W s*-dot) stays one linear solve. The part of
  /// W-dot due to a zoom (K-dot m_i) is not known to the law and not included. No effect
  /// without weighting (W is then constant between events).
  bool exact_weight_rate = false;
};

class ImageBasedLaw {
 public:
  /// Output and scratch of one law; build it with `make_workspace`. Opaque but for what a caller
  /// reads (`output`, the last iteration's stacks) and what it must carry between calls (the
  /// smooth start's `control`). A default-constructed one has no size: `compute` refuses it.
  class Workspace {
   public:
    Workspace();
    Workspace(const Workspace&);
    Workspace& operator=(const Workspace&);
    ~Workspace();

    /// The smooth start's time and initial twist (control.hpp): set `control.t` before `compute`.
    ControlState control;
    LawOutput output;

    /// Of the last `compute` (2n rows, point i's rows 2i and 2i + 1; zero on points not measured):
    /// W L-hat, W (s - s*) and W s*-dot (0 without feed-forward), the rows of Eq. (4). With
    /// TaskInverse::kContinuous the rows are not weighted (the weights are the activations).
    const MatrixX6d& WL_hat() const { return A_; }
    const Eigen::VectorXd& weighted_error() const { return b_; }
    const Eigen::VectorXd& weighted_feed_forward() const { return f_; }
    /// Eq. (8)'s D, W-dot (s - s*) = D v (2n x 6), with exact_weight_rate and weighting; empty
    /// otherwise.
    const MatrixX6d& weight_rate() const { return D_; }

   private:
    friend class ImageBasedLaw;
    friend class InvariantLaw;  // its fallback's workspace (invariant_law.hpp)

    MatrixX6d A_;
    Eigen::VectorXd b_;
    Eigen::VectorXd f_;
    MatrixX6d D_;
    TaskSolverWorkspace solver_;
    TaskTerms terms_;
    ContinuousInverse inverse_;  // TaskInverse::kContinuous: n points of 2 rows (empty otherwise)
    // The current points as arrays, for the vectorised per-point pass (image_point_kernel.hpp).
    detail::Indirect<detail::ImagePointColumns> points_;
  };

  /// @throws wvs::InvalidInput if the options or the reference are invalid, if the reference
  ///   has fewer than three points (the six dof need three), if a user-defined L-hat is not 2n x 6,
  ///   or "inverse" continuous with exact_weight_rate (Eq. 8 is a pseudo-inverse law).
  ImageBasedLaw(const ImageBasedLawOptions& options, ReferenceFeatures reference);

  int size() const { return static_cast<int>(reference_.pixels.cols()); }
  const ImageBasedLawOptions& options() const { return options_; }
  const ReferenceFeatures& reference() const { return reference_; }
  /// s* in normalized coordinates (2n).
  const Eigen::VectorXd& desired_features() const { return s_star_; }
  /// W* L* = W(s*) L(s*, Z*) (2n x 6): the interaction matrix at the reference, each point's two
  /// rows weighted by gamma_uv(p_i*) (1 without weighting), whatever the law's L-hat.
  const MatrixX6d& WL_star() const { return WL_star_; }
  /// C* = (W* L* S)^+ (6 x 2n), S = diag(controlled_dof), singular values below kRankThreshold of
  /// the largest dropped: the fixed C of GainMatrix::kFixedAtReference (text after Eq. 9),
  /// computed whatever the option.
  const Matrix6Xd& C_star() const { return C_star_; }

  Workspace make_workspace() const;

  /// One iteration: weights, stacks, interaction matrix, Eq. (9), or with TaskInverse::kContinuous
  /// v = -lambda L-hat^(+W) (s - s*) + L-hat^(+W) s*-dot (continuous_inverse.hpp). When the weighted
  /// points fix fewer than six dof the twist is the minimum-norm one (diagnostics: mode kDegraded,
  /// controlled_dof).
  /// Then the gain, smooth start and saturation of LawOptions::control (apply_control; the smooth
  /// start reads ws.control.t).
  /// @param camera current camera (K may differ from K*: zoom); its bounds define the weights.
  /// @param s_star_dot optional rate of s* (2n, normalized coordinates per second): the
  ///   feed-forward term of Eq. (9).
  /// @throws wvs::InvalidInput on a size mismatch, or NaN / Z <= 0 in a measured point.
  /// @throws wvs::InsufficientFeatures if fewer than `minimum_weighted_points` points carry weight.
  const LawOutput& compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot = std::nullopt) const;

 private:
  // The invariant law's fallback is this law (invariant_law.hpp): it blends the terms before the
  // one apply_control, so it calls solve_terms.
  friend class InvariantLaw;

  // `compute` up to apply_control: the weights, the stacks, Eq. (9) (or the continuous inverse) into
  // ws.terms_, and ws.output but for v_c and the gain's diagnostics.
  void solve_terms(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                   const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const;

  ImageBasedLawOptions options_;
  PointKernel kernel_ = PointKernel::kGeneric;  // options_.point_kernel resolved for this CPU
  ReferenceFeatures reference_;
  Eigen::VectorXd s_star_;       // m_i*, stacked
  MatrixX6d L_star_;             // L(s*, Z*)
  MatrixX6d WL_star_;            // W* L*
  Matrix6Xd C_star_;             // (W* L*)^+
  // s* and 1 / Z* as arrays, for the kernel; shared by the law's copies (it never changes).
  std::shared_ptr<const detail::ReferencePointColumns> reference_columns_;

  // The per-point pass of `compute` the vectorised kernel does not cover (D of Eq. 8, the
  // continuous inverse, L-hat mean or user-defined): fills ws.A_, ws.b_, ws.f_, ws.D_ and the outputs.
  void stack_points(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                    const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const;
  // The vectorised pass: checks and weights point by point, then the kernel, which also forms
  // G = A^T A and A^T b (in `G`, `A_t_b`).
  void stack_points_vectorised(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                               const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot, Matrix6d& G,
                               Vector6d& A_t_b) const;
};

}  // namespace wvs
