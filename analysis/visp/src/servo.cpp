#include "wvs/visp/servo.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"

namespace wvs::visp {

namespace {

// Without weighting the law reads the features' normalized coordinates as pixels of a camera with
// K = I (p = m exactly, no rounding), over bounds no feature reaches: the weights are then 1 on
// every point read, and the law is vpServo's.
Camera unit_camera() {
  Camera camera;
  camera.intrinsics = Intrinsics{1.0, 1.0, 0.0, 0.0, 0.0};
  const double far = 1e300;
  camera.bounds = ImageBounds{-far, far, -far, far};
  return camera;
}

}  // namespace

void Servo::setServo(const vpServo::vpServoType& servo_type) {
  if (servo_type != vpServo::EYEINHAND_CAMERA)
    throw InvalidInput("servo_type", "vpServo::EYEINHAND_CAMERA (wvs::visp::Servo servoes the camera frame only)",
                       "vpServoType " + std::to_string(static_cast<int>(servo_type)));
}

void Servo::setInteractionMatrixType(const vpServo::vpServoIteractionMatrixType& interaction_matrix_type,
                                     const vpServo::vpServoInversionType& inversion_type) {
  if (inversion_type != vpServo::PSEUDO_INVERSE)
    throw InvalidInput("inversion_type", "vpServo::PSEUDO_INVERSE (the transpose is not a wvs law)",
                       "vpServoInversionType " + std::to_string(static_cast<int>(inversion_type)));
  switch (interaction_matrix_type) {
    case vpServo::CURRENT: options_.interaction = InteractionEstimate::kCurrent; break;
    case vpServo::DESIRED: options_.interaction = InteractionEstimate::kDesired; break;
    case vpServo::MEAN: options_.interaction = InteractionEstimate::kMean; break;
    case vpServo::USER_DEFINED: options_.interaction = InteractionEstimate::kUserDefined; break;
    default:
      throw InvalidInput("interaction_matrix_type", "CURRENT, DESIRED, MEAN or USER_DEFINED",
                         "vpServoIteractionMatrixType " + std::to_string(static_cast<int>(interaction_matrix_type)));
  }
  if (options_.interaction != InteractionEstimate::kUserDefined) options_.user_interaction.resize(0, 6);
  invalidate();
}

void Servo::setInteractionMatrix(const vpMatrix& L) {
  if (L.getCols() != 6)
    throw InvalidInput("interaction_matrix", "6 columns", std::to_string(L.getCols()));
  options_.user_interaction.resize(static_cast<Eigen::Index>(L.getRows()), 6);
  for (unsigned r = 0; r < L.getRows(); ++r)
    for (unsigned c = 0; c < 6; ++c) options_.user_interaction(r, c) = L[r][c];
  invalidate();
}

void Servo::setLambda(double lambda) {
  if (!(lambda > 0.0) || !std::isfinite(lambda)) throw InvalidInput("lambda", "a finite gain > 0 (1/s)", detail::to_text(lambda));
  options_.lambda = lambda;
  options_.control.adaptive_gain.reset();
  lambda_set_ = true;
  invalidate();
}

void Servo::setLambda(double gain_at_zero, double gain_at_infinity, double slope_at_zero) {
  const AdaptiveGain gain{gain_at_zero, gain_at_infinity, slope_at_zero};
  gain.validate();
  options_.control.adaptive_gain = gain;
  // Not read with an adaptive gain, but LawOptions::validate wants a gain there (no default).
  options_.lambda = gain_at_zero;
  lambda_set_ = true;
  invalidate();
}

void Servo::setLambda(const vpAdaptiveGain& lambda) {
  // lambda(x) = a exp(-b x) + c. ViSP keeps a, b, c private; c and a + c are its values at
  // infinity and at 0, and b follows from one more value, taken where exp(-b x) ~ 1/e so that
  // the logarithm loses nothing: relative error of b ~ 3 eps (1 + c / a).
  const double c = lambda.limitValue_const();
  const double a = lambda.value_const(0.0) - c;
  if (std::fabs(a) <= std::numeric_limits<double>::epsilon()) {
    setLambda(c);  // a constant gain (vpAdaptiveGain(c), initFromConstant)
    return;
  }
  double x = 1.0;
  double b = 0.0;
  for (int pass = 0; pass < 3; ++pass) {
    const double y = (lambda.value_const(x) - c) / a;  // exp(-b x)
    if (y >= 1.0) break;  // b = 0 to the precision of the values
    if (y <= 0.0) {       // exp(-b x) underflowed: b >> 1 / x
      x *= 1e-3;
      continue;
    }
    b = -std::log(y) / x;
    x = 1.0 / b;
  }
  setLambda(a + c, c, a * b);
}

void Servo::setMu(double mu) {
  const SmoothStart start{mu};
  start.validate();
  mu_ = mu;
  invalidate();
}

void Servo::setCameraDoF(const vpColVector& dof) {
  if (dof.getRows() != 6) throw InvalidInput("dof", "6 entries (vx, vy, vz, wx, wy, wz)", std::to_string(dof.getRows()));
  DofMask mask;
  for (unsigned i = 0; i < 6; ++i) mask(i) = dof[i] != 0.0;
  if (!mask.any()) throw InvalidInput("dof", "at least one dof servoed", "none");
  options_.control.controlled_dof = mask;
  invalidate();
}

void Servo::addFeature(vpFeaturePoint& s, vpFeaturePoint& s_star) {
  features_.push_back({&s, &s_star});
  visible_.push_back(true);
  invalidate();
}

void Servo::kill() {
  features_.clear();
  visible_.clear();
  invalidate();
}

void Servo::setWeighting(const vpCameraParameters& cam, unsigned width, unsigned height, const BellShape& shape) {
  Camera camera;
  camera.intrinsics = Intrinsics{cam.get_px(), cam.get_py(), 0.0, cam.get_u0(), cam.get_v0()};
  camera.bounds = ImageBounds{0.0, static_cast<double>(width), 0.0, static_cast<double>(height)};
  if (width == 0) throw InvalidInput("width", "an image width > 0 (pixels)", "0");
  if (height == 0) throw InvalidInput("height", "an image height > 0 (pixels)", "0");
  camera.validate();
  shape.validate();
  options_.weighting = true;
  options_.shape = shape;
  weighting_camera_ = camera;
  invalidate();
}

void Servo::setWeightingOff() {
  options_.weighting = false;
  weighting_camera_.reset();
  invalidate();
}

void Servo::setVisible(unsigned i, bool visible) {
  if (i >= features_.size())
    throw InvalidInput("feature", "an index < " + std::to_string(features_.size()) + " (the points added)",
                       std::to_string(i));
  visible_[i] = visible;
}

void Servo::setGracefulDegradation(bool graceful) {
  const ImageBasedLawOptions defaults;
  options_.minimum_weighted_points = defaults.minimum_weighted_points;
  options_.invariant_fallback = defaults.invariant_fallback;
  if (!graceful) set_degradation_off(options_);
  invalidate();
}

void Servo::setContinuousInverse(bool continuous) {
  options_.inverse = continuous ? TaskInverse::kContinuous : TaskInverse::kPseudo;
  invalidate();
}

vpColVector Servo::computeControlLaw() { return to_visp(compute(false, 0.0).v_c); }

vpColVector Servo::computeControlLaw(double t) { return to_visp(compute(true, t).v_c); }

vpColVector Servo::to_visp(const Vector6d& v_c) {
  vpColVector v(6);
  for (unsigned i = 0; i < 6; ++i) v[i] = v_c(static_cast<Eigen::Index>(i));
  return v;
}

Camera Servo::camera() const { return weighting_camera_ ? *weighting_camera_ : unit_camera(); }

void Servo::invalidate() {
  plain_.reset();
  smooth_.reset();
  last_ = nullptr;
}

bool Servo::reference_changed() const {
  for (size_t i = 0; i < features_.size(); ++i) {
    const vpFeaturePoint& s_star = *features_[i].s_star;
    const auto col = static_cast<Eigen::Index>(i);
    if (s_star.get_x() != reference_snapshot_(0, col) || s_star.get_y() != reference_snapshot_(1, col) ||
        s_star.get_Z() != reference_snapshot_(2, col))
      return true;
  }
  return false;
}

Servo::Built& Servo::law_for(bool smooth_start) {
  // s* moved (vpServo reads it at every call): both laws hold the old reference.
  if ((plain_ || smooth_) && reference_changed()) invalidate();
  std::optional<Built>& slot = smooth_start ? smooth_ : plain_;
  if (slot) return *slot;
  if (!lambda_set_) throw InvalidInput("lambda", "a gain set by setLambda before computeControlLaw", "none");
  const auto n = static_cast<Eigen::Index>(features_.size());
  const Camera cam = camera();
  ReferenceFeatures reference;
  reference.camera = cam;
  reference.pixels.resize(2, n);
  reference.depths.resize(n);
  reference_snapshot_.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const vpFeaturePoint& s_star = *features_[static_cast<size_t>(i)].s_star;
    reference.pixels.col(i) = cam.intrinsics.pixel(Eigen::Vector2d(s_star.get_x(), s_star.get_y()));
    reference.depths(i) = s_star.get_Z();
    reference_snapshot_.col(i) << s_star.get_x(), s_star.get_y(), s_star.get_Z();
  }
  ImageBasedLawOptions options = options_;
  if (smooth_start) options.control.smooth_start = SmoothStart{mu_};
  ImageBasedLaw law(options, std::move(reference));
  auto ws = law.make_workspace();
  slot.emplace(Built{std::move(law), std::move(ws)});
  measurement_ = FeatureMeasurement::of_size(static_cast<int>(n));
  return *slot;
}

const LawOutput& Servo::compute(bool smooth_start, double t) {
  Built& built = law_for(smooth_start);
  const Camera& cam = built.law.reference().camera;
  for (size_t i = 0; i < features_.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    measurement_.measured(col) = false;
    if (!visible_[i]) continue;  // a point the tracker lost is never read
    const vpFeaturePoint& s = *features_[i].s;
    const Eigen::Vector2d p = cam.intrinsics.pixel(Eigen::Vector2d(s.get_x(), s.get_y()));
    // With weighting, a point outside the image has weight 0: it is not read (its depth may be
    // meaningless there, e.g. behind the camera).
    if (options_.weighting && !cam.bounds.contains(p)) continue;
    measurement_.pixels.col(col) = p;
    measurement_.depths(col) = s.get_Z();
    measurement_.measured(col) = true;
  }
  built.ws.control.t = t;
  const LawOutput& out = built.law.compute(cam, measurement_, built.ws);
  last_ = &out;
  return out;
}

const LawOutput& Servo::last_output(const char* getter) const {
  if (!last_) throw InvalidInput(getter, "a call after computeControlLaw", "no control law computed since the last change");
  return *last_;
}

vpColVector Servo::getError() const {
  const LawOutput& out = last_output("getError");
  vpColVector e(static_cast<unsigned>(out.feature_error.size()));
  for (unsigned i = 0; i < e.getRows(); ++i) e[i] = out.feature_error(static_cast<Eigen::Index>(i));
  return e;
}

vpColVector Servo::getWeights() const {
  const LawOutput& out = last_output("getWeights");
  vpColVector w(static_cast<unsigned>(out.weights.size()));
  for (unsigned i = 0; i < w.getRows(); ++i) w[i] = out.weights(static_cast<Eigen::Index>(i));
  return w;
}

unsigned Servo::getTaskRank() const { return static_cast<unsigned>(last_output("getTaskRank").diagnostics.rank); }

const LawDiagnostics& Servo::getDiagnostics() const { return last_output("getDiagnostics").diagnostics; }

vpMatrix Servo::getInteractionMatrix() const {
  last_output("getInteractionMatrix");
  const Camera cam = camera();
  const auto n = features_.size();
  vpMatrix L(static_cast<unsigned>(2 * n), 6, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    if (!measurement_.measured(col)) continue;
    // The L-hat of the last computeControlLaw: its measurement and the reference it was built with.
    const Eigen::Vector2d m = cam.intrinsics.normalized(measurement_.pixels.col(col));
    Matrix26d L_i = Matrix26d::Zero();
    switch (options_.interaction) {
      case InteractionEstimate::kCurrent: L_i = point_interaction_matrix(m.x(), m.y(), measurement_.depths(col)); break;
      case InteractionEstimate::kDesired:
        L_i = point_interaction_matrix(reference_snapshot_(0, col), reference_snapshot_(1, col), reference_snapshot_(2, col));
        break;
      case InteractionEstimate::kMean:
        L_i = 0.5 * (point_interaction_matrix(m.x(), m.y(), measurement_.depths(col)) +
                     point_interaction_matrix(reference_snapshot_(0, col), reference_snapshot_(1, col),
                                              reference_snapshot_(2, col)));
        break;
      case InteractionEstimate::kUserDefined: L_i = options_.user_interaction.middleRows<2>(2 * col); break;
    }
    for (unsigned r = 0; r < 2; ++r)
      for (unsigned c = 0; c < 6; ++c) L[static_cast<unsigned>(2 * i) + r][c] = L_i(r, c);
  }
  return L;
}

}  // namespace wvs::visp
