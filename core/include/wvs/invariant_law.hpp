#pragma once
/// @file invariant_law.hpp
/// The weighted invariant (intrinsics-free) law of Section IV: s = (q_1 .. q_n) stacks the points
/// of the weighted projective space Q^gamma of the current image (Eq. 16), s* = (q_1* .. q_n*)
/// those of the reference image built with the SAME weights gamma_i (Eq. 17), and the control law
/// is Eq. (9) with W = diag(gamma_uv^i) repeated over the three rows of each point.
///
/// Since q does not depend on K (Eq. 15-16), s = s* at the reference pose whatever the current
/// and the reference intrinsics (zoom). With L-hat desired (evaluated at the reference points and
/// depths, in the space of the current weights) the law reads no current intrinsics at all: the
/// weights come from the pixels and the image bounds, q from the pixels through T_p.
///
/// With weighting off the law is the classic invariant law: the measured points have weight 1,
/// the others 0, and both spaces are rebuilt from the measured points alone, so that a point
/// leaving the image moves every q_i and q_i* at once (the discontinuity of the paper's Fig. 2).
///
/// Rank: for n points carrying weight, L_q has rank at most 2n - 5 (six points are needed for
/// the six dof), and at most 3 for coplanar points; for a fronto-parallel plane the three
/// translations are invisible (they act on the image as an upper-triangular K would: a
/// principal-point shift and a zoom). `LawDiagnostics::rank` reports it.
///
/// Graceful degradation (LawOptions::invariant_fallback = kBlendToImageBased, the default): S needs
/// three non-collinear weighted points, in the current image and, with the same weights, in the
/// reference one, and the task L_q needs six (rank <= 2k - 5 from k weighted points). As either
/// fails the law blends towards the weighted image-based law on the same points: an ImageBasedLaw
/// held by this law, built once from its options and reference (`image_based_law()`), so that every
/// option means the same in both (L-hat of the same kind, C recomputed or fixed at (W* L*)^+, the
/// same inverse, weighting, dof mask); InteractionEstimate::kUserDefined, whose L-hat is the
/// invariant task's (3n rows of q), becomes kDesired there, the constant L(s*, Z*) of the same
/// points, which reads no depth either:
///   v = beta v_invariant + (1 - beta) v_image_based,
///   beta = smoothstep((log r - log r_low) / (log r_high - log r_low))
///          * smoothstep((w_k - w_low) / (w_high - w_low)),
/// r the smaller reciprocal condition number of the two S (invariant_space_rcond), r_low and r_high
/// LawOptions::blend_rcond_low and blend_rcond_high; w_k the weight of the k-th strongest point,
/// k = min(6, n), w_low and w_high LawOptions::blend_weight_low and blend_weight_high. The second
/// factor hands over before the task loses rank, where S alone would still read well conditioned
/// (the sweep of docs/verify.md: the law otherwise servoed one to three dof while the points
/// left, then blended back to an invariant law of three points, whose q hardly move). r and w_k
/// are continuous functions of the weights and of the pixels, so beta is, and the twist does not
/// jump; at beta = 0 (r <= r_low, e.g. fewer than three weighted points, or w_k <= w_low) the
/// invariant law is not evaluated at all, and servoing goes on while at least one point carries
/// weight. The image-based law then reads the current K
/// (the invariant law with L-hat desired reads none) and gets no feed-forward (s*-dot is in q).
///
/// A const law plus a mutable workspace: `compute` allocates nothing once the workspace is built.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "wvs/camera.hpp"
#include "wvs/continuous_inverse.hpp"
#include "wvs/features.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/indirect.hpp"
#include "wvs/invariant_space.hpp"
#include "wvs/law_options.hpp"
#include "wvs/task.hpp"
#include "wvs/weight.hpp"

namespace wvs {

namespace detail {
struct InvariantStages;
struct InvariantPointColumns;      // invariant_point_kernel.hpp (not installed)
struct InvariantReferenceColumns;  // the same
}  // namespace detail

/// Options of the invariant law: those of every law. With InteractionEstimate::kDesired the law
/// reads no current intrinsics. There is no exact weight rate (Eq. 8, ImageBasedLawOptions::
/// exact_weight_rate) here: W-dot also moves T_p and every q_i through Eq. (10)-(11), a term not
/// derived; the option is absent rather than accepted and ignored, and wvs::ServoLaw refuses it.
using InvariantLawOptions = LawOptions;

class InvariantLaw {
 public:
  /// Output and scratch of one law; build it with `make_workspace`. Opaque but for what a caller
  /// reads (`output`, the last iteration's stacks and invariant points) and what it must carry
  /// between calls (the smooth start's `control`). A default-constructed one has no size:
  /// `compute` refuses it.
  class Workspace {
   public:
    Workspace();
    Workspace(const Workspace&);
    Workspace& operator=(const Workspace&);
    ~Workspace();

    /// The smooth start's time and initial twist (control.hpp): set `control.t` before `compute`.
    ControlState control;
    LawOutput output;

    /// Of the last `compute` in which the invariant law ran (3n rows, point i's rows 3i to 3i + 2;
    /// zero on points not measured): W L-hat (L_q, Eq. 16) and W (q - q*), the rows of Eq. (4).
    /// With TaskInverse::kContinuous the rows are not weighted (the weights are the activations).
    const MatrixX6d& WL_hat() const { return A_; }
    const Eigen::VectorXd& weighted_error() const { return b_; }
    /// The invariant points q_i (Eq. 16) and q_i* (Eq. 17, in the space of the current weights),
    /// 3 x n, of the last `compute` in which the invariant law ran (q* also of `reference_rate`).
    const Eigen::Matrix3Xd& q() const { return q_; }
    const Eigen::Matrix3Xd& q_star() const { return q_star_; }
    /// The weights of Eq. (10) (n) and the current space they built (Eq. 11-14), of the last
    /// `compute` (its T_inverse: T_p~^-1, image-normalized pixels).
    const Eigen::VectorXd& redistributed_weights() const { return gamma_; }
    const InvariantSpace& space() const { return space_; }

   private:
    friend class InvariantLaw;
    friend struct detail::InvariantStages;  // the stages of `compute` (invariant_law.cpp)

    MatrixX6d A_;                        // W L-hat (3n x 6)
    MatrixX6d L_other_;                  // L_q* for InteractionEstimate::kMean (3n x 6)
    Eigen::VectorXd b_;                  // W (s - s*)
    Eigen::VectorXd f_;                  // W s*-dot
    Eigen::VectorXd gamma_;              // redistributed weights, Eq. (10) (n)
    Eigen::VectorXd pixel_u_, pixel_v_;  // the pixels' coordinates, contiguous, for point_weights (n)
    Eigen::Matrix2Xd p_;                 // current pixels, image-normalized (0 where not measured)
    Eigen::Matrix2Xd m_;                 // current normalized points (kCurrent, kMean)
    Eigen::Matrix3Xd q_;                 // current invariant points, Eq. (16)
    Eigen::Matrix3Xd q_star_;            // reference invariant points, Eq. (17)
    InvariantSpace space_;               // of the current image (image-normalized pixels)
    InvariantSpace reference_space_;     // of the reference image with the same weights
    TaskSolverWorkspace solver_;
    TaskTerms terms_;
    ContinuousInverse inverse_;  // TaskInverse::kContinuous: n points of 3 rows (empty otherwise)
    // InvariantFallback::kBlendToImageBased: the workspace of `image_based_law()` (empty
    // otherwise); its terms are blended with terms_ before the one apply_control.
    ImageBasedLaw::Workspace image_based_;
    // The current points as arrays, for the vectorised per-point passes (invariant_point_kernel.hpp).
    detail::Indirect<detail::InvariantPointColumns> points_;
  };

  /// @throws wvs::InvalidInput if the options or the reference are invalid.
  /// @throws wvs::InsufficientFeatures if the reference has fewer than three points.
  /// @throws wvs::DegenerateConfiguration if the reference points are collinear, or (C fixed) if
  ///   W* L_q* has rank below 6 (fewer than six points, or a planar target).
  InvariantLaw(const InvariantLawOptions& options, ReferenceFeatures reference);

  int size() const { return static_cast<int>(reference_.pixels.cols()); }
  const InvariantLawOptions& options() const { return options_; }
  const ReferenceFeatures& reference() const { return reference_; }
  /// W* L_q* (3n x 6): the interaction matrix of the reference points q_i* (Eq. 17) built with
  /// the reference weights gamma_uv(p_i*) redistributed by Eq. (10), each point's three rows
  /// weighted by gamma_uv(p_i*) (1 without weighting), whatever the law's L-hat.
  const MatrixX6d& WL_star() const { return WL_star_; }
  /// C* = (W* L_q*)^+ (6 x 3n), singular values below kRankThreshold of the largest dropped: the
  /// fixed C of GainMatrix::kFixedAtReference (text after Eq. 9), computed whatever the option.
  const Matrix6Xd& C_star() const { return C_star_; }
  /// The weighted image-based law the blend hands over to (InvariantFallback::kBlendToImageBased;
  /// nullptr with kNone): this law's options (kUserDefined as kDesired) and reference.
  const ImageBasedLaw* image_based_law() const { return image_based_ ? &*image_based_ : nullptr; }

  Workspace make_workspace() const;

  /// One iteration: weights, both spaces, the stacks, the interaction matrix, Eq. (9) (or the
  /// continuous inverse, TaskInverse::kContinuous), blended with the image-based law as S
  /// degenerates (see the file comment; `diagnostics.mode`, `invariant_blend`, `controlled_dof`).
  /// In mode kImageBased `feature_error` is 0 (q is not defined) and the diagnostics are those of
  /// the image-based law; in kBlended they are the invariant law's, `task_error` is blended as v.
  /// Then the gain, smooth start and saturation of LawOptions::control (apply_control, once, on
  /// the blended terms; the smooth start reads ws.control.t).
  /// `output.feature_error` is q - q* (3n, 0 on the rows of points not measured), `output.weights`
  /// gamma_uv (1 on measured points without weighting), `diagnostics.S_condition_number` that of
  /// the current S (Eq. 11) in image-normalized pixels (see `image_normalization`), NaN unless
  /// `full_diagnostics` (like the singular values).
  /// @param camera current camera: its bounds define the weights; its K is read only for L-hat
  ///   current or mean.
  /// @param s_star_dot optional rate of s* (3n, per second), the feed-forward term of Eq. (9);
  ///   `reference_rate` computes the part due to changing weights.
  /// @throws wvs::InvalidInput on a size mismatch, NaN in a measured point, or (kCurrent, kMean)
  ///   a depth that is not finite and positive.
  /// @throws wvs::InsufficientFeatures if fewer than `minimum_weighted_points` points carry weight,
  ///   or (InvariantFallback::kNone) fewer than three.
  /// @throws wvs::DegenerateConfiguration (InvariantFallback::kNone) if the weighted points are
  ///   collinear (S singular).
  const LawOutput& compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot = std::nullopt) const;

  /// The rate of s* (Eq. 17) when the weights change: the reference points are fixed, but their
  /// space is built with the current weights, so s* moves as the weights do:
  ///   q_i*-dot = -Phi(T*^-1 S*-dot T*^-T) q_i*  (see `invariant_points_weight_rate`).
  /// Pass the weights gamma_uv of the last iteration (`output.weights`) and their rate (e.g. their
  /// finite difference over the time step, or grad gamma_uv . p-dot); the result can be fed
  /// forward through `compute`'s s_star_dot. Note that the current q moves with the weights by
  /// the same formula applied to the current points; at the reference pose both rates are equal.
  /// Allocates nothing.
  /// @throws wvs::InvalidInput on a size mismatch.
  void reference_rate(const Eigen::Ref<const Eigen::VectorXd>& weights,
                      const Eigen::Ref<const Eigen::VectorXd>& weights_rate, Workspace& ws,
                      Eigen::Ref<Eigen::VectorXd> s_star_dot) const;

 private:
  // The image-based law's terms on the same measurement into ws.image_based_ (its diagnostics in
  // ws.image_based_.output), for the blend.
  void image_based_terms(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws) const;
  // The stages of `compute` after the weights and the second moments (invariant_law.cpp):
  // beta = 0, the image-based law's twist and diagnostics in this law's mode, then apply_control;
  // Eq. (16)-(17) and (9), the invariant law's terms into ws.terms_ (its diagnostics in ws.output);
  // 0 < beta < 1, those terms blended with the image-based law's.
  const LawOutput& image_based_only(const Camera& camera, const FeatureMeasurement& measurement, double rcond_current,
                                    Workspace& ws) const;
  void invariant_terms(const Camera& camera, const FeatureMeasurement& measurement,
                       const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot, Workspace& ws) const;
  void blend_terms(double beta, const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws) const;

  // The pseudo-inverse law with L-hat current or desired on a vectorised kernel: the passes of
  // invariant_point_kernel.hpp instead of the scalar stages.
  bool vectorised() const;

  InvariantLawOptions options_;
  PointKernel kernel_ = PointKernel::kGeneric;  // options_.point_kernel resolved for this CPU
  ReferenceFeatures reference_;
  Eigen::Matrix3d N_ref_;          // image normalization of the reference camera
  Eigen::Matrix3d N_ref_K_ref_;    // N* K*: T_m*^-1 = T_p~*^-1 N* K*
  Eigen::Matrix2Xd p_ref_;         // reference pixels, image-normalized
  Eigen::Matrix2Xd m_ref_;         // reference normalized points m_i* = K*^-1 p_i*
  MatrixX6d WL_star_;              // W* L_q*
  Matrix6Xd C_star_;               // (W* L_q*)^+
  std::optional<ImageBasedLaw> image_based_;  // the fallback of kBlendToImageBased
  // p~*, m* and 1 / Z* as arrays, for the kernel; shared by the law's copies (it never changes).
  std::shared_ptr<const detail::InvariantReferenceColumns> reference_columns_;
};

}  // namespace wvs
