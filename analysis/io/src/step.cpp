#include "wvs/io/step.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "wvs/io/json_fields.hpp"
#include "wvs/io/names.hpp"
#include "wvs/simulation/servo_law.hpp"
#include "input_text.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

// RequestLimits::kMaxPoints, checked on the text before any tree is built (DepthBound) and on the
// tree (parse_request, for a request given as JSON already): one rule, one message.
void refuse_points_over_bound(std::size_t points) {
  if (points > RequestLimits::kMaxPoints)
    throw InvalidInput("points", "at most " + std::to_string(RequestLimits::kMaxPoints) + " points",
                       std::to_string(points) + " points");
}

using nlohmann::json;

InteractionEstimate parse_interaction(const std::string& name) {
  if (const auto value = from_name(kInteractionNames, name)) return *value;
  throw InvalidInput("interaction", "one of " + name_list(kInteractionNames, "\""), "\"" + detail::input_text(name) + "\"");
}

// The table's words (names.hpp), and "fixed": the README's short word for fixed_at_reference.
GainMatrix parse_gain_matrix(const std::string& name) {
  if (name == "fixed") return GainMatrix::kFixedAtReference;
  if (const auto value = from_name(kGainMatrixNames, name)) return *value;
  throw InvalidInput("gain_matrix", "one of " + name_list(kGainMatrixNames, "\"") + " or \"fixed\"", "\"" + detail::input_text(name) + "\"");
}

// "degradation" and "inverse": the words of names.hpp.
bool parse_degradation(const std::string& name) {
  if (const auto value = from_name(kDegradationNames, name)) return *value;
  throw InvalidInput("degradation", "one of " + name_list(kDegradationNames, "\""), "\"" + detail::input_text(name) + "\"");
}
TaskInverse parse_inverse(const std::string& name) {
  if (const auto value = from_name(kTaskInverseNames, name)) return *value;
  throw InvalidInput("inverse", "one of " + name_list(kTaskInverseNames, "\""), "\"" + detail::input_text(name) + "\"");
}

json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// The parts of a request shared by every method.
struct StepRequest {
  std::string method;
  bool weighting = true;
  BellShape shape;
  InteractionEstimate interaction = InteractionEstimate::kCurrent;
  GainMatrix gain_matrix = GainMatrix::kRecomputed;
  double lambda = 0.0;  // required: a gain moves a robot, it must be chosen
  bool exact_weight_rate = false;
  bool graceful = true;  // "degradation": "graceful" (LawOptions defaults) or "off" (the paper's laws)
  TaskInverse inverse = TaskInverse::kPseudo;
  Camera camera;
  ReferenceFeatures reference;
  FeatureMeasurement measurement;
  std::optional<Eigen::VectorXd> s_star_dot;
  // The options of wvs/control.hpp; the smooth start's time and initial value travel with the
  // request so that one call stays stateless.
  ControlOptions control;
  ControlState control_state;
  MatrixX6d user_interaction;
  // "constraints": {"visibility": {...}}: the arena's visibility QP law (wvs/arena/), and its
  // "regularization" eps.
  std::optional<VisibilityConstraint> visibility;
  std::optional<double> regularization;
};

// "constraints" and "regularization" (docs/arena.md): the QP laws, "ibvs" with graceful degradation only.
void parse_constraints(const json& request, StepRequest& r) {
  if (const auto it = request.find("constraints"); it != request.end()) {
    json_require_known_keys(*it, "constraints", {"visibility"});
    const auto& v = json_require(*it, "constraints", "visibility");
    json_require_known_keys(v, "constraints.visibility", {"margin", "band", "gain"});
    VisibilityConstraint c;
    c.margin = json_number_or(v, "constraints.visibility", "margin", c.margin);
    c.band = json_number_or(v, "constraints.visibility", "band", c.band);
    c.gain = json_number_or(v, "constraints.visibility", "gain", c.gain);
#ifdef WVS_WITH_ARENA
    c.validate("constraints.visibility.");
#else
    throw InvalidInput("constraints", "none in this build (the QP laws need wvs::arena: ViSP, -DWVS_WITH_VISP=ON)",
                       "visibility constraints");
#endif
    if (r.method != "ibvs")
      throw InvalidInput("constraints", "none with \"invariant\" (the visibility QP is an image-based law)",
                         "visibility constraints");
    if (!r.graceful)
      throw InvalidInput("constraints", "\"degradation\": \"graceful\" (the QP laws degrade gracefully)",
                         "\"degradation\": \"off\"");
    r.visibility = c;
  }
  if (const auto it = request.find("regularization"); it != request.end()) {
    if (!r.visibility)
      throw InvalidInput("regularization", "none without \"constraints\" (eps of the QP laws)", it->dump());
    r.regularization = json_number(*it, "regularization");
    if (!(*r.regularization >= 0.0))
      throw InvalidInput("regularization", "eps >= 0", json(*r.regularization).dump());
  }
}

// A list of 6 numbers at request[key].
Vector6d json_vector6(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 6) throw InvalidInput(path, "an array of 6 numbers", json_brief(value));
  Vector6d out;
  for (int k = 0; k < 6; ++k) out(k) = json_number(value[static_cast<size_t>(k)], path + "[" + std::to_string(k) + "]");
  return out;
}

// "lambda" as an object (adaptive gain), "smooth_start" with "t", "max_velocity", "controlled_dof".
void parse_control(const json& request, StepRequest& r) {
  if (const auto it = request.find("smooth_start"); it != request.end()) {
    json_require_known_keys(*it, "smooth_start", {"mu", "initial"});
    r.control.smooth_start = SmoothStart{json_number_or(*it, "smooth_start", "mu", SmoothStart{}.mu)};
    r.control_state.t = json_number(json_require(request, "", "t"), "t");
    if (!(r.control_state.t >= 0.0))
      throw InvalidInput("t", "a time >= 0 since the run began (s)", detail::to_text(r.control_state.t));
    if (const auto initial = it->find("initial"); initial != it->end()) {
      r.control_state.initial = json_vector6(*initial, "smooth_start.initial");
    } else if (r.control_state.t > 0.0) {
      // ViSP would take the current value (its first call); a stateless call cannot know that
      // it is the first, and a smooth start from the wrong value is a jump.
      throw InvalidInput("smooth_start.initial",
                         "the smooth_start_initial returned by the call at t = 0 (required when t > 0)", "missing");
    }
  } else if (request.contains("t")) {
    throw InvalidInput("t", "no time without smooth_start (it is read by the smooth start only)",
                       json_brief(request.at("t")));
  }
  if (const auto it = request.find("max_velocity"); it != request.end())
    r.control.max_velocity = json_vector6(*it, "max_velocity");
  if (const auto it = request.find("controlled_dof"); it != request.end()) {
    if (!it->is_array() || it->size() != 6)
      throw InvalidInput("controlled_dof", "an array of 6 booleans (vx, vy, vz, wx, wy, wz)", json_brief(*it));
    for (int k = 0; k < 6; ++k) {
      const auto& flag = (*it)[static_cast<size_t>(k)];
      if (!flag.is_boolean())
        throw InvalidInput("controlled_dof[" + std::to_string(k) + "]", "true or false", json_brief(flag));
      r.control.controlled_dof(k) = flag.get<bool>();
    }
  }
  r.control.validate();
}

// "interaction_matrix": rows x 6 (2n rows for "ibvs", 3n for "invariant"), with "interaction": "user".
MatrixX6d parse_interaction_matrix(const json& value) {
  if (!value.is_array() || value.empty())
    throw InvalidInput("interaction_matrix", "an array of rows of 6 numbers", json_brief(value));
  MatrixX6d L(static_cast<Eigen::Index>(value.size()), 6);
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string path = "interaction_matrix[" + std::to_string(i) + "]";
    if (!value[i].is_array() || value[i].size() != 6) throw InvalidInput(path, "a row of 6 numbers", json_brief(value[i]));
    for (size_t j = 0; j < 6; ++j)
      L(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          json_number(value[i][j], path + "[" + std::to_string(j) + "]");
  }
  return L;
}

StepRequest parse_request(const json& request) {
  json_require_known_keys(request, "", {"method", "weighting", "interaction", "gain_matrix", "lambda", "camera",
                                         "reference_camera", "points", "s_star_dot", "exact_weight_rate",
                                         "smooth_start", "t", "max_velocity", "controlled_dof", "interaction_matrix",
                                         "degradation", "inverse", "constraints", "regularization"});
  StepRequest r;
  const auto& method = json_require(request, "", "method");
  if (!method.is_string()) throw InvalidInput("method", "a string", json_brief(method));
  r.method = method.get<std::string>();
  if (r.method != "ibvs" && r.method != "invariant")
    throw InvalidInput("method", "\"ibvs\" or \"invariant\"", "\"" + detail::input_text(r.method) + "\"");

  if (const auto it = request.find("weighting"); it != request.end()) {
    json_require_known_keys(*it, "weighting", {"enabled", "n", "m"});
    r.weighting = json_boolean_or(*it, "weighting", "enabled", true);
    r.shape.n = json_number_or(*it, "weighting", "n", r.shape.n);
    r.shape.m = json_number_or(*it, "weighting", "m", r.shape.m);
  }
  r.interaction = parse_interaction(json_string_or(request, "", "interaction", "current"));
  r.gain_matrix = parse_gain_matrix(json_string_or(request, "", "gain_matrix", "recomputed"));
  // No default: a gain moves a robot, so a request must choose it (README, `wvs step`).
  // A number, or {"at_zero", "at_infinity", "slope_at_zero"}: ViSP's vpAdaptiveGain (control.hpp).
  if (const auto& lambda = json_require(request, "", "lambda"); lambda.is_object()) {
    json_require_known_keys(lambda, "lambda", {"at_zero", "at_infinity", "slope_at_zero"});
    r.control.adaptive_gain =
        AdaptiveGain{json_number(json_require(lambda, "lambda", "at_zero"), "lambda.at_zero"),
                     json_number(json_require(lambda, "lambda", "at_infinity"), "lambda.at_infinity"),
                     json_number(json_require(lambda, "lambda", "slope_at_zero"), "lambda.slope_at_zero")};
    r.control.adaptive_gain->validate();
    r.lambda = r.control.adaptive_gain->at_zero;  // not read: the adaptive gain replaces it
  } else {
    r.lambda = json_number(lambda, "lambda");
    if (!(r.lambda > 0.0)) throw InvalidInput("lambda", "a gain > 0 (1/s)", detail::to_text(r.lambda));
  }
  parse_control(request, r);
  if (const auto it = request.find("interaction_matrix"); it != request.end()) {
    if (r.interaction != InteractionEstimate::kUserDefined)
      throw InvalidInput("interaction_matrix", "none unless \"interaction\" is \"user\"", "a matrix");
    r.user_interaction = parse_interaction_matrix(*it);
  } else if (r.interaction == InteractionEstimate::kUserDefined) {
    throw InvalidInput("interaction_matrix", "the L-hat of \"interaction\": \"user\" (rows of 6 numbers)", "missing");
  }
  r.exact_weight_rate = json_boolean_or(request, "", "exact_weight_rate", false);
  r.graceful = parse_degradation(json_string_or(request, "", "degradation", "graceful"));
  r.inverse = parse_inverse(json_string_or(request, "", "inverse", "pseudo"));
  if (r.inverse == TaskInverse::kContinuous && !r.graceful)
    throw InvalidInput("inverse", "\"pseudo\" with \"degradation\": \"off\" (the continuous laws degrade gracefully)",
                       "\"continuous\"");
  parse_constraints(request, r);
  r.camera = json_camera(json_require(request, "", "camera"), "camera");
  r.reference.camera = request.contains("reference_camera")
                           ? json_camera(request.at("reference_camera"), "reference_camera")
                           : r.camera;

  const auto& points = json_require(request, "", "points");
  if (!points.is_array() || points.empty()) throw InvalidInput("points", "a non-empty array of points", json_brief(points));
  refuse_points_over_bound(points.size());
  const int n = static_cast<int>(points.size());
  r.reference.pixels.resize(2, n);
  r.reference.depths.resize(n);
  r.measurement = FeatureMeasurement::of_size(n);
  const bool needs_depth =
      r.interaction == InteractionEstimate::kCurrent || r.interaction == InteractionEstimate::kMean;
  for (int i = 0; i < n; ++i) {
    const std::string path = "points[" + std::to_string(i) + "]";
    const auto& point = points[static_cast<size_t>(i)];
    json_require_known_keys(point, path, {"u", "v", "Z", "u_ref", "v_ref", "Z_ref"});
    const auto u = json_nullable_number(json_require(point, path, "u"), path + ".u");
    const auto v = json_nullable_number(json_require(point, path, "v"), path + ".v");
    if (u.has_value() != v.has_value())
      throw InvalidInput(path, "u and v both numbers or both null", u ? "v null" : "u null");
    r.reference.pixels(0, i) = json_number(json_require(point, path, "u_ref"), path + ".u_ref");
    r.reference.pixels(1, i) = json_number(json_require(point, path, "v_ref"), path + ".v_ref");
    r.reference.depths(i) = json_number(json_require(point, path, "Z_ref"), path + ".Z_ref");
    if (!u) continue;  // not measured: nothing else of it is read
    r.measurement.measured(i) = true;
    r.measurement.pixels.col(i) << *u, *v;
    if (needs_depth) {
      const double Z = json_number(json_require(point, path, "Z"), path + ".Z");
      if (!(Z > 0.0)) throw InvalidInput(path + ".Z", "a finite depth > 0", detail::to_text(Z));
      r.measurement.depths(i) = Z;
    }
  }
  if (const auto it = request.find("s_star_dot"); it != request.end()) {
    if (!it->is_array()) throw InvalidInput("s_star_dot", "an array of numbers", json_brief(*it));
    Eigen::VectorXd rates(static_cast<Eigen::Index>(it->size()));
    for (size_t k = 0; k < it->size(); ++k)
      rates(static_cast<Eigen::Index>(k)) = json_number((*it)[k], "s_star_dot[" + std::to_string(k) + "]");
    r.s_star_dot = rates;
  }
  return r;
}

json diagnostics_json(const LawDiagnostics& d) {
  return {{"measured_points", d.measured_points},
          {"weighted_points", d.weighted_points},
          {"weight_log_scale", d.weight_log_scale},
          {"rank", d.rank},
          {"smallest_singular_value", finite_or_null(d.smallest_singular_value)},
          {"largest_singular_value", finite_or_null(d.largest_singular_value)},
          {"condition_number", finite_or_null(d.condition_number)},
          {"weights_effective", d.weights_effective},
          {"gain_condition_number", finite_or_null(d.gain_condition_number)},
          {"S_condition_number", finite_or_null(d.S_condition_number)},
          {"gain", finite_or_null(d.gain)},
          {"saturation_scale", d.saturation_scale},
          {"mode", std::string(name_of(kLawModeNames, d.mode))},
          {"controlled_dof", d.controlled_dof},
          {"invariant_blend", finite_or_null(d.invariant_blend)},
          {"inverse_terms", d.inverse_terms},
          {"inverse_transition_points", d.inverse_transition_points},
          {"inverse_rounded_points", d.inverse_rounded_points}};
}

json response_json(const LawOutput& out, const MeasuredMask& measured, int rows_per_point) {
  json error = json::array();
  for (Eigen::Index k = 0; k < out.feature_error.size(); ++k)
    error.push_back(measured(k / rows_per_point) ? json(out.feature_error(k)) : json(nullptr));
  json velocity = json::array(), weights = json::array(), task_error = json::array();
  for (int k = 0; k < 6; ++k) velocity.push_back(out.v_c(k));
  for (int k = 0; k < 6; ++k) task_error.push_back(out.task_error(k));
  for (Eigen::Index i = 0; i < out.weights.size(); ++i) weights.push_back(out.weights(i));
  return {{"velocity", velocity},
          {"weights", weights},
          {"error", error},
          {"task_error", task_error},
          {"diagnostics", diagnostics_json(out.diagnostics)}};
}

json run_law(const StepRequest& r) {
  LawSettings settings;
  settings.lambda = r.lambda;
  settings.shape = r.shape;
  settings.interaction = r.interaction;
  settings.gain_matrix = r.gain_matrix;
  settings.exact_weight_rate = r.exact_weight_rate;  // refused by the invariant laws (ServoLaw)
  settings.control = r.control;
  settings.user_interaction = r.user_interaction;
  if (r.visibility) settings.qp.visibility = *r.visibility;
  if (r.regularization) settings.qp.regularization = *r.regularization;
  settings.full_diagnostics = true;  // the response reports the singular values and condition numbers
  // "invariant": Section IV; "reference_camera" (K*, bounds of the reference image) may differ
  // from "camera" (zoom); the error has three rows per point (q - q*).
  const bool invariant = r.method == "invariant";
  // The law of that method, weighting, degradation and inverse. Unweighted, the continuous inverse
  // of binary weights is the pseudo-inverse (tests/core/graceful_degradation_test.cpp): the
  // graceful unweighted law.
  const bool continuous = r.inverse == TaskInverse::kContinuous && r.weighting;
  const LawKind kind =
      r.visibility ? (r.weighting ? LawKind::kWeightedQpVisibility : LawKind::kQpVisibility)
      : !r.graceful ? (invariant ? (r.weighting ? LawKind::kWeightedInvariant : LawKind::kInvariant)
                               : (r.weighting ? LawKind::kWeightedImageBased : LawKind::kImageBased))
      : continuous ? (invariant ? LawKind::kContinuousWeightedInvariant : LawKind::kContinuousWeightedImageBased)
      : invariant  ? (r.weighting ? LawKind::kGracefulWeightedInvariant : LawKind::kGracefulInvariant)
                   : (r.weighting ? LawKind::kGracefulWeightedImageBased : LawKind::kGracefulImageBased);
  const ServoLaw law(kind, settings, r.reference);
  auto ws = law.make_workspace();
  ServoLaw::control_state(ws) = r.control_state;
  const auto& out = law.compute(r.camera, r.measurement, ws,
                                r.s_star_dot ? std::optional<Eigen::Ref<const Eigen::VectorXd>>(*r.s_star_dot) : std::nullopt);
  if (!out.v_c.allFinite()) throw DegenerateConfiguration("the law produced a non-finite velocity");
  json response = response_json(out, r.measurement.measured, static_cast<int>(out.feature_error.size() / law.size()));
#ifdef WVS_WITH_ARENA
  if (const auto* qp = std::get_if<VisibilityQpLaw::Workspace>(&ws)) {
    response["diagnostics"]["qp"] = {{"constraints", qp->qp.constraints},
                                     {"active_constraints", qp->qp.active_constraints},
                                     {"active_bounds", qp->qp.active_bounds},
                                     {"solved_qp", qp->qp.solved_qp},
                                     {"slack_used", qp->qp.slack_used},
                                     {"max_slack", qp->qp.max_slack}};
  }
#endif
  if (r.control.smooth_start) {
    // To pass back as smooth_start.initial in the requests at t > 0 of the same run.
    const Vector6d& initial = *ServoLaw::control_state(ws).initial;
    response["smooth_start_initial"] = json::array();
    for (int k = 0; k < 6; ++k) response["smooth_start_initial"].push_back(initial(k));
  }
  return response;
}

}  // namespace

namespace {

// The nesting depth of a JSON text, bounded: a SAX pass that builds nothing. nlohmann's parser
// keeps its own stack (no recursion), but the tree it builds is walked by recursive code (dump, the
// destructor), so the depth is checked before the tree exists. Not json::parse's callback: with a
// callback the parser ran 30 times slower (7.3 s against 0.24 s on a 9.5 MB request of 10^5 points).
// It also counts the elements of the request's top-level "points" array, so that a request over
// RequestLimits::kMaxPoints is refused before the tree is built (10^5 points: 0.24 s of parsing).
struct DepthBound final : json::json_sax_t {
  int depth = 0;
  bool too_deep = false;
  bool top_level_points_key = false;  // the last key at depth 1 was "points"
  int points_depth = 0;               // depth of the "points" array while inside it, else 0
  std::size_t points = 0;
  bool enter() {
    if (points_depth != 0 && depth == points_depth) ++points;  // an element of "points" that is an array or object
    too_deep = ++depth > RequestLimits::kMaxDepth;
    return !too_deep;
  }
  bool value() {
    if (points_depth != 0 && depth == points_depth) ++points;
    return true;
  }
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return enter(); }
  bool key(string_t& name) override {
    top_level_points_key = depth == 1 && name == "points";
    return true;
  }
  bool end_object() override { return --depth, true; }
  bool start_array(std::size_t) override {
    const bool is_points = top_level_points_key && depth == 1;
    top_level_points_key = false;
    if (!enter()) return false;
    if (is_points) points_depth = depth;
    return true;
  }
  bool end_array() override {
    if (depth == points_depth) points_depth = 0;
    return --depth, true;
  }
  // A malformed text: json::parse below reports it, with nlohmann's message.
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }
};

}  // namespace

json parse_json(const std::string& text) {
  if (text.size() > RequestLimits::kMaxBytes)
    throw InvalidInput("input", "a request of at most " + std::to_string(RequestLimits::kMaxBytes) + " bytes",
                       std::to_string(text.size()) + " bytes");
  DepthBound depth;
  json::sax_parse(text, &depth);
  if (depth.too_deep)
    throw InvalidInput("input", "objects and arrays nested at most " + std::to_string(RequestLimits::kMaxDepth) + " deep",
                       "deeper");
  refuse_points_over_bound(depth.points);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InvalidInput("input", "well-formed JSON", "a parse error: " + detail::input_text(e.what(), detail::kParserMessageChars));
  } catch (const json::exception& e) {
    // A number too large for a double (1e999) is nlohmann's out_of_range, not a parse_error
    // (found by tests/fuzz/step_fuzz.cpp; its input is in tests/fuzz/regressions/step/).
    throw InvalidInput("input", "JSON whose numbers fit a double", detail::input_text(e.what(), detail::kParserMessageChars));
  }
}

json read_request(std::istream& in, const std::string& source) {
  // One byte more than the bound, so that parse_json sees a request that is too long as such
  // without this reading all of it.
  std::string text(RequestLimits::kMaxBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InvalidInput(source, "a readable request", "a read error");
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse_json(text);
}

json evaluate_step(const json& request) {
  StepRequest r;
  try {
    r = parse_request(request);
  } catch (const json::exception& e) {
    // Every field is read through the typed readers of json_fields.hpp, which name it; this is the
    // last line of the contract, so that no nlohmann exception escapes as an untyped error.
    throw InvalidInput("request", "a request of the documented shape", detail::input_text(e.what(), detail::kParserMessageChars));
  }
  return run_law(r);
}

}  // namespace wvs
