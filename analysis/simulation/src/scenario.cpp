#include "wvs/simulation/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "wvs/check.hpp"
#include "wvs/continuous_inverse.hpp"
#include "wvs/errors.hpp"
#include "wvs/simulation/image_measurement.hpp"

namespace wvs {
namespace {

using detail::require_finite;

void require_positive(const std::string& field, double x) {
  if (!(x > 0.0) || !std::isfinite(x)) throw InvalidInput(field, "a finite number > 0", detail::to_text(x));
}

// The robot section, and what does not go with it.
void validate_robot(const Scenario& s) {
  s.robot->validate(s.dt);
  if (s.noise.sigma > 0.0)
    throw InvalidInput("noise", "no noise section with a robot section (the robot's noise is robot.pixel_noise, per image)",
                       "sigma " + detail::to_text(s.noise.sigma));
  if (s.depth != DepthSource::kTrue && s.depth != DepthSource::kReference)
    throw InvalidInput("control.depth",
                       "true or reference with a robot section (the estimators are not run at the camera rate)",
                       "an estimator");
}

// The arena's laws: in this build, and their options (the `arena:` section) valid. The laws'
// own validate() names the field; it is given here under "arena.".
void validate_arena(const Scenario& s) {
  for (std::size_t k = 0; k < s.laws.size(); ++k) {
    if (!is_arena(s.laws[k])) continue;
    if (!arena_available())
      throw InvalidInput("laws[" + std::to_string(k) + "]",
                         "a law of this build (the arena's laws need wvs::arena: ViSP, -DWVS_WITH_VISP=ON)",
                         "'" + std::string(law_name(s.laws[k])) + "'");
  }
#ifdef WVS_WITH_ARENA
  try {
    VisibilityQpLawOptions qp = s.qp;
    qp.law = {};
    qp.validate();
    PredictiveLawOptions predictive = s.predictive;
    predictive.law = {};
    predictive.validate();
  } catch (const InvalidInput& e) {
    throw InvalidInput("arena." + e.field(), std::string("a valid value (") + e.what() + ")", "see docs/arena.md");
  }
#endif
}

// The vision section (vision_model.hpp): ViSP in this build, an image size to render, and one
// source of noise and loss (the tracker's), not the analytic measurement's as well.
void validate_vision(const Scenario& s) {
  s.vision->validate();
  VisionModel::image_size(s.camera);
  if (s.noise.sigma > 0.0)
    throw InvalidInput("noise", "no noise section with a vision section (the image's noise is vision.image_noise)",
                       "sigma " + detail::to_text(s.noise.sigma));
  if (s.robot) {
    if (s.robot->pixel_noise != 0.0)
      throw InvalidInput("robot.pixel_noise", "0 with a vision section (the image's noise is vision.image_noise)",
                         detail::to_text(s.robot->pixel_noise));
    if (s.robot->round_pixels)
      throw InvalidInput("robot.round_pixels", "false with a vision section (the tracker measures the rendered image)",
                         "true");
    if (s.robot->dropout_probability != 0.0)
      throw InvalidInput("robot.dropout_probability", "0 with a vision section (the tracker itself loses dots)",
                         detail::to_text(s.robot->dropout_probability));
  }
  if (s.depth != DepthSource::kTrue && s.depth != DepthSource::kReference)
    throw InvalidInput("control.depth", "true or reference with a vision section", "an estimator");
  if (!vision_available()) refuse_vision_without_visp();
}

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace

std::string_view law_name(LawKind kind) {
  switch (kind) {
    case LawKind::kImageBased: return "ibvs";
    case LawKind::kWeightedImageBased: return "weighted-ibvs";
    case LawKind::kInvariant: return "invariant";
    case LawKind::kWeightedInvariant: return "weighted-invariant";
    case LawKind::kGracefulImageBased: return "ibvs-graceful";
    case LawKind::kGracefulWeightedImageBased: return "weighted-ibvs-graceful";
    case LawKind::kContinuousWeightedImageBased: return "weighted-ibvs-continuous";
    case LawKind::kGracefulInvariant: return "invariant-graceful";
    case LawKind::kGracefulWeightedInvariant: return "weighted-invariant-graceful";
    case LawKind::kContinuousWeightedInvariant: return "weighted-invariant-continuous";
    case LawKind::kQpVisibility: return "qp-visibility";
    case LawKind::kWeightedQpVisibility: return "weighted-qp-visibility";
    case LawKind::kPredictiveVisibility: return "mpc-visibility";
    case LawKind::kWeightedPredictiveVisibility: return "weighted-mpc-visibility";
  }
  return "?";
}

std::optional<LawKind> parse_law_name(std::string_view name) {
  for (LawKind kind : kAllLawVariants)
    if (law_name(kind) == name) return kind;
  return std::nullopt;
}

std::string law_names_list() {
  std::string list;
  for (LawKind kind : kAllLawVariants) list += (list.empty() ? "" : ", ") + std::string(law_name(kind));
  return list;
}

bool is_weighted(LawKind kind) {
  switch (kind) {
    case LawKind::kWeightedImageBased:
    case LawKind::kWeightedInvariant:
    case LawKind::kGracefulWeightedImageBased:
    case LawKind::kContinuousWeightedImageBased:
    case LawKind::kGracefulWeightedInvariant:
    case LawKind::kContinuousWeightedInvariant:
    case LawKind::kWeightedQpVisibility:
    case LawKind::kWeightedPredictiveVisibility: return true;
    default: return false;
  }
}

bool is_arena(LawKind kind) {
  return kind == LawKind::kQpVisibility || kind == LawKind::kWeightedQpVisibility ||
         kind == LawKind::kPredictiveVisibility || kind == LawKind::kWeightedPredictiveVisibility;
}

bool arena_available() {
#ifdef WVS_WITH_ARENA
  return true;
#else
  return false;
#endif
}

bool is_invariant(LawKind kind) {
  switch (kind) {
    case LawKind::kInvariant:
    case LawKind::kWeightedInvariant:
    case LawKind::kGracefulInvariant:
    case LawKind::kGracefulWeightedInvariant:
    case LawKind::kContinuousWeightedInvariant: return true;
    default: return false;
  }
}

bool degrades_gracefully(LawKind kind) { return static_cast<int>(kind) >= static_cast<int>(LawKind::kGracefulImageBased); }

TaskInverse task_inverse(LawKind kind) {
  return kind == LawKind::kContinuousWeightedImageBased || kind == LawKind::kContinuousWeightedInvariant
             ? TaskInverse::kContinuous
             : TaskInverse::kPseudo;
}

LawKind counterpart(LawKind kind) {
  switch (kind) {
    case LawKind::kImageBased: return LawKind::kWeightedImageBased;
    case LawKind::kWeightedImageBased: return LawKind::kImageBased;
    case LawKind::kInvariant: return LawKind::kWeightedInvariant;
    case LawKind::kWeightedInvariant: return LawKind::kInvariant;
    case LawKind::kGracefulImageBased: return LawKind::kGracefulWeightedImageBased;
    case LawKind::kGracefulWeightedImageBased:
    case LawKind::kContinuousWeightedImageBased: return LawKind::kGracefulImageBased;
    case LawKind::kGracefulInvariant: return LawKind::kGracefulWeightedInvariant;
    case LawKind::kGracefulWeightedInvariant:
    case LawKind::kContinuousWeightedInvariant: return LawKind::kGracefulInvariant;
    case LawKind::kQpVisibility: return LawKind::kWeightedQpVisibility;
    case LawKind::kWeightedQpVisibility: return LawKind::kQpVisibility;
    case LawKind::kPredictiveVisibility: return LawKind::kWeightedPredictiveVisibility;
    case LawKind::kWeightedPredictiveVisibility: return LawKind::kPredictiveVisibility;
  }
  return kind;
}

double Perturbation::factor(double t) const {
  const double s = (t - start) / duration;
  if (!(s >= 0.0 && s <= 1.0)) return 0.0;
  if (profile == PerturbationProfile::kConstant) return 1.0;
  const double sn = std::sin(std::numbers::pi * s);
  return sn * sn;
}

double Perturbation::mean_factor(double t0, double t1) const {
  // Integral of the profile over [t0, t1] clipped to the window, divided by (t1 - t0).
  const double a = std::max(t0, start);
  const double b = std::min(t1, start + duration);
  if (!(b > a) || !(t1 > t0)) return 0.0;
  if (profile == PerturbationProfile::kConstant) return (b - a) / (t1 - t0);
  // sin^2(pi s) = (1 - cos(2 pi s)) / 2, s = (t - start) / duration.
  const double k = 2.0 * std::numbers::pi / duration;
  const double integral = 0.5 * (b - a) - (std::sin(k * (b - start)) - std::sin(k * (a - start))) / (2.0 * k);
  return integral / (t1 - t0);
}

Camera ZoomProfile::at(const Camera& reference, double t) const {
  const double r = smoothstep((t - start) / duration);
  Camera camera = reference;
  const double scale = 1.0 + (final_focal_scale - 1.0) * r;
  camera.intrinsics.fx *= scale;
  camera.intrinsics.fy *= scale;
  camera.intrinsics.skew *= scale;
  camera.intrinsics.u0 += principal_point_drift.x() * r;
  camera.intrinsics.v0 += principal_point_drift.y() * r;
  return camera;
}

void Scenario::validate() const {
  require_positive("dt", dt);
  require_positive("duration", duration);
  if (dt > duration) throw InvalidInput("dt", "at most the duration (" + detail::to_text(duration) + " s)", detail::to_text(dt));
  camera.validate();
  if (object_points.cols() < 4)
    throw InvalidInput("object.points", "at least 4 points", std::to_string(object_points.cols()) + " points");
  for (int i = 0; i < object_points.cols(); ++i) {
    const std::string field = "object.points[" + std::to_string(i) + "]";
    for (int k = 0; k < 3; ++k) require_finite(field, object_points(k, i));
    const Eigen::Vector3d cd_P = cdMo * Eigen::Vector3d(object_points.col(i));
    if (!camera.sees(cd_P))
      throw InvalidInput(field, "a point seen by the camera at the reference pose",
                         cd_P.z() > 0.0 ? "a point projected outside the image" : "a point behind the camera");
  }
  for (std::size_t k = 0; k < perturbations.size(); ++k) {
    const std::string field = "perturbations[" + std::to_string(k) + "]";
    require_finite(field + ".start", perturbations[k].start);
    require_positive(field + ".duration", perturbations[k].duration);
    for (int j = 0; j < 6; ++j) require_finite(field + ".twist", perturbations[k].twist(j));
  }
  require_finite("zoom.start", zoom.start);
  require_positive("zoom.duration", zoom.duration);
  require_positive("zoom.final_focal_scale", zoom.final_focal_scale);
  require_finite("zoom.principal_point_drift", zoom.principal_point_drift.x());
  require_finite("zoom.principal_point_drift", zoom.principal_point_drift.y());
  if (!(noise.sigma >= 0.0) || !std::isfinite(noise.sigma))
    throw InvalidInput("noise.sigma", "a finite number >= 0 (pixels)", detail::to_text(noise.sigma));
  require_positive("control.lambda", lambda);
  control.validate("control.");
  if (!(inverse_damping >= 0.0 && inverse_damping < 1.0))
    throw InvalidInput("control.inverse_damping", "a number in [0, 1)", detail::to_text(inverse_damping));
  if (max_transition_points < 0 || max_transition_points > ContinuousInverse::kMaxTransitionPoints)
    throw InvalidInput("control.max_transition_points", "an integer in [0, 16] (2^k terms)",
                       std::to_string(max_transition_points));
  if (interaction == InteractionEstimate::kUserDefined)
    throw InvalidInput("control.interaction", "current, desired or mean (a user-defined L-hat is for `wvs step` and the library)",
                       "user");
  shape.validate();
  if (laws.empty()) throw InvalidInput("laws", "at least one law", "none");
  validate_arena(*this);
  require_positive("settling.position", settling.position);
  require_positive("settling.orientation", settling.orientation);
  if (robot) validate_robot(*this);
  if (vision) validate_vision(*this);
}

ReferenceFeatures reference_features(const Scenario& scenario) {
  const int n = static_cast<int>(scenario.object_points.cols());
  ReferenceFeatures reference;
  reference.camera = scenario.camera;
  reference.pixels.resize(2, n);
  reference.depths.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d cd_P = scenario.cdMo * Eigen::Vector3d(scenario.object_points.col(i));
    reference.pixels.col(i) = scenario.camera.project(cd_P);
    reference.depths(i) = cd_P.z();
  }
  return reference;
}

}  // namespace wvs
