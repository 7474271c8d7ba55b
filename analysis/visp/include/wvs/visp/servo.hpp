#pragma once
/// @file servo.hpp
/// wvs::visp::Servo: the weighted image-based law of Section III in place of ViSP's vpServo, for
/// the eye-in-hand point task, so that a ViSP program tries the paper's weights by changing three
/// lines:
///
///   #include <wvs/visp/servo.hpp>   // instead of #include <visp3/vs/vpServo.h> (it includes it)
///   wvs::visp::Servo task;          // instead of vpServo task;
///   task.setWeighting(cam, 640, 480, wvs::BellShape{4, 4});  // the weights of Section III-A
///
/// With weighting off (the default) every point the task holds is used with weight 1 and the twist
/// is vpServo's (EYEINHAND_CAMERA, PSEUDO_INVERSE) to rounding: v = -lambda L-hat^+ (s - s*).
/// With weighting on each point gets gamma_uv of its pixel (Eq. 2, Section III-A) and the twist is
/// Eq. (9) with C = (W L-hat)^+: v = -lambda (W L-hat)^+ W (s - s*), continuous when a point
/// leaves the image, where vpServo's twist jumps.
///
/// Supported vpServo calls (same meaning as ViSP 3.5's):
///   setServo(vpServo::EYEINHAND_CAMERA); setInteractionMatrixType(CURRENT | DESIRED | MEAN |
///   USER_DEFINED, PSEUDO_INVERSE); setLambda(double); setLambda(lambda(0), lambda(inf),
///   lambda'(0)); setLambda(const vpAdaptiveGain&); setMu(double); setCameraDoF(const vpColVector&);
///   addFeature(vpFeaturePoint&, vpFeaturePoint&); computeControlLaw(); computeControlLaw(double t);
///   getError(); getTaskRank(); getInteractionMatrix(); getDimension(); kill().
/// Refused (wvs::InvalidInput naming the call): setServo with any other vpServoType (EYETOHAND_*,
///   EYEINHAND_L_cVe_eJe: the law is written in the camera frame), setInteractionMatrixType with
///   TRANSPOSE.
/// Not declared (a program that calls them does not compile): addFeature of any feature but
///   vpFeaturePoint (and the one-argument addFeature, s* = 0), the `select` argument of addFeature,
///   computeControlLaw(t, e_dot_init), secondaryTask, the joint-limit avoidance,
///   set_cVe / set_eJe / set_cVf / set_fVe / set_fJe, setPseudoInverseThreshold (the rank threshold
///   is wvs::kRankThreshold = 1e-6, ViSP's default), setForceInteractionMatrixComputation,
///   computeError / computeInteractionMatrix alone, print, and the public members (L, error, J1...).
/// Differences from vpServo, on purpose:
///   - setCameraDoF is honoured by computeControlLaw(t) too (ViSP 3.5's ignores it, see
///     tests/visp/visp_agreement_test.cpp);
///   - there is no default gain: computeControlLaw before setLambda throws wvs::InvalidInput;
///   - setServo may be left out (EYEINHAND_CAMERA is the only type; vpServo throws without it);
///   - a point can be marked not visible (setVisible): it is not read, and leaves the task (weighting
///     off) or has weight 0 (weighting on); vpServo has no such notion (its users rebuild the task);
///   - with L-hat DESIRED, L* follows s* when s* changes (vpServo keeps the first iteration's).
///
/// Cost: the class holds a core wvs::ImageBasedLaw and its workspace, built at the first
/// computeControlLaw after a change of configuration (a setter, addFeature, a change of s*), and
/// computeControlLaw then allocates nothing but the vpColVector it returns (ViSP's vpArray2D: one
/// realloc for the 6 doubles and one for its row pointer; a test counts them). getError,
/// getWeights and getInteractionMatrix return ViSP objects by value, as vpServo, and allocate.
///
/// Python: ViSP's Python bindings are not in Debian 12, so this class has no Python counterpart.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpAdaptiveGain.h>
#include <visp3/vs/vpServo.h>

#include "wvs/image_based_law.hpp"
#include "wvs/weight.hpp"

namespace wvs::visp {

class Servo {
 public:
  Servo() = default;
  Servo(const Servo&) = delete;  // holds pointers to the caller's features, as vpServo
  Servo& operator=(const Servo&) = delete;

  /// Only vpServo::EYEINHAND_CAMERA (also what the class does without this call).
  /// @throws wvs::InvalidInput("servo_type") for any other type.
  void setServo(const vpServo::vpServoType& servo_type);
  /// CURRENT: L(s, Z) at every iteration; DESIRED: L(s*, Z*) (the default, as vpServo's); MEAN:
  /// (L + L*) / 2; USER_DEFINED: the matrix of setInteractionMatrix. Only PSEUDO_INVERSE.
  /// @throws wvs::InvalidInput("interaction_matrix_type" or "inversion_type") otherwise.
  void setInteractionMatrixType(const vpServo::vpServoIteractionMatrixType& interaction_matrix_type,
                                const vpServo::vpServoInversionType& inversion_type = vpServo::PSEUDO_INVERSE);
  /// L-hat for USER_DEFINED, unweighted, 2n x 6 (rows 2i, 2i + 1: the i-th point added); checked
  /// against the number of points at the next computeControlLaw.
  void setInteractionMatrix(const vpMatrix& L);
  /// A constant gain, 1/s.
  /// @throws wvs::InvalidInput("lambda") unless finite and > 0.
  void setLambda(double lambda);
  /// vpAdaptiveGain(gain_at_zero, gain_at_infinity, slope_at_zero): lambda(||e||_inf).
  void setLambda(double gain_at_zero, double gain_at_infinity, double slope_at_zero);
  /// The gain of a vpAdaptiveGain, recovered from it (ViSP keeps its coefficients private):
  /// c = limitValue_const(), a = value_const(0) - c, b from value_const at x ~ 1 / b.
  /// @throws wvs::InvalidInput ("lambda.*") if the gain is not one wvs accepts (c > 0, a >= 0).
  void setLambda(const vpAdaptiveGain& lambda);
  /// The rate mu of the smooth start of computeControlLaw(t), 1/s (vpServo's default 4).
  void setMu(double mu);
  /// vpServo::setCameraDoF: dof i is servoed where dof[i] is not 0.
  /// @throws wvs::InvalidInput("dof") unless it has 6 entries, at least one of them non-zero.
  void setCameraDoF(const vpColVector& dof);

  /// Adds a point: s (current) and s* (desired) are read, through these references, at every
  /// computeControlLaw (as vpServo): the caller keeps both alive and updates them.
  void addFeature(vpFeaturePoint& s, vpFeaturePoint& s_star);
  /// Empties the task (vpServo::kill).
  void kill();

  /// The weights of Section III-A, with the camera that converts the features' normalized
  /// coordinates to pixels (u = u0 + px x, v = v0 + py y; distortion is not modelled) and the image
  /// [0, width] x [0, height]. A point outside the image has weight 0 and is not read.
  /// @throws wvs::InvalidInput ("camera.px", "width"...) on a camera or a size that is not usable.
  void setWeighting(const vpCameraParameters& cam, unsigned width, unsigned height, const BellShape& shape);
  /// Back to the classic law (weights 1), the default.
  void setWeightingOff();
  /// Whether point i (in the order added) is read: a tracker that lost it says false.
  /// @throws wvs::InvalidInput("feature") if i is not a point of the task.
  void setVisible(unsigned i, bool visible);

  /// Graceful degradation (the default, as vpServo: the minimum-norm twist whatever the points
  /// still fix; stops only with no point) or the paper's law (false: throws below three weighted
  /// points). See wvs::LawOptions.
  void setGracefulDegradation(bool graceful);
  /// Mansard's continuous inverse instead of (W L-hat)^+ W (wvs::TaskInverse::kContinuous), with
  /// LawOptions' defaults for the number of transition points and the damping.
  void setContinuousInverse(bool continuous);

  /// v = -lambda L-hat^+ (s - s*) (weighting off) or Eq. (9) (weighting on), camera frame.
  /// @throws wvs::InvalidInput if no gain was set, a feature is not finite or has Z <= 0 where
  ///   L-hat needs it, a user-defined L-hat has the wrong size; wvs::InsufficientFeatures if no
  ///   point carries weight.
  vpColVector computeControlLaw();
  /// With the smooth start of vpServo::computeControlLaw(double t) (Mansard and Chaumette 2007,
  /// Eq. 17): v = -lambda (d - d(0) exp(-mu t)), d(0) taken at t = 0 or at the first call.
  vpColVector computeControlLaw(double t);

  /// s - s* (2n; zero on the rows of a point not read) of the last computeControlLaw.
  vpColVector getError() const;
  /// L-hat (2n x 6, unweighted; zero rows for a point not read) of the last computeControlLaw.
  vpMatrix getInteractionMatrix() const;
  /// The rank of W L-hat at the last computeControlLaw.
  unsigned getTaskRank() const;
  /// 2n, the rows of the task (vpServo's getDimension with every point read).
  unsigned getDimension() const { return static_cast<unsigned>(2 * features_.size()); }
  /// gamma_uv per point (1 or 0 without weighting) at the last computeControlLaw.
  vpColVector getWeights() const;
  /// What the core law says about the last computeControlLaw (rank, mode, controlled dof...).
  /// @throws wvs::InvalidInput("computeControlLaw") before the first call.
  const LawDiagnostics& getDiagnostics() const;
  /// The core law's options as this class has set them.
  const ImageBasedLawOptions& options() const { return options_; }

 private:
  struct Feature {
    vpFeaturePoint* s;
    vpFeaturePoint* s_star;
  };
  // One core law (with or without the smooth start) and its workspace, built on demand.
  struct Built {
    ImageBasedLaw law;
    ImageBasedLaw::Workspace ws;
  };

  static vpColVector to_visp(const Vector6d& v_c);
  const LawOutput& compute(bool smooth_start, double t);
  void invalidate();
  Built& law_for(bool smooth_start);
  bool reference_changed() const;
  Camera camera() const;
  const LawOutput& last_output(const char* getter) const;

  ImageBasedLawOptions options_ = [] {
    ImageBasedLawOptions o;
    o.weighting = false;
    o.interaction = InteractionEstimate::kDesired;  // vpServo's default (vpServo::init)
    return o;
  }();
  bool lambda_set_ = false;
  double mu_ = 4.0;
  std::optional<Camera> weighting_camera_;
  std::vector<Feature> features_;
  std::vector<bool> visible_;
  Eigen::Matrix3Xd reference_snapshot_;  // (x*, y*, Z*) of each point when the laws were built
  std::optional<Built> plain_;          // computeControlLaw()
  std::optional<Built> smooth_;         // computeControlLaw(t)
  FeatureMeasurement measurement_;
  const LawOutput* last_ = nullptr;
};

}  // namespace wvs::visp
