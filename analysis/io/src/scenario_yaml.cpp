#include "wvs/io/scenario_yaml.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "input_text.hpp"
#include "scenario_sections.hpp"
#include "wvs/check.hpp"
#include "wvs/continuous_inverse.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/names.hpp"

namespace wvs {
namespace {

using detail::input_text;
using detail::to_text;

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + input_text(node.Scalar()) + "'";
  if (node.IsSequence()) return "a list";
  return "a map";
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// Reads one YAML map under a dotted path, refusing keys it does not know.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, std::vector<std::string> allowed)
      : node_(node), path_(std::move(path)) {
    if (!node_.IsMap()) throw InvalidInput(path_.empty() ? "scenario" : path_, "a map of keys", describe(node_));
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        throw InvalidInput(field(input_text(key)), "a known key (one of " + join(allowed) + ")", "unknown key '" + input_text(key) + "'");
    }
  }

  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }

  YAML::Node required(const std::string& key) const {
    YAML::Node child = node_[key];
    if (!child) throw InvalidInput(field(key), "a value (required field)", "missing");
    return child;
  }

  double number(const std::string& key) const { return to_number(required(key), field(key)); }
  double number(const std::string& key, double fallback) const {
    return has(key) ? to_number(node_[key], field(key)) : fallback;
  }
  std::string text(const std::string& key, const std::string& fallback) const {
    if (!has(key)) return fallback;
    const YAML::Node child = node_[key];
    if (!child.IsScalar()) throw InvalidInput(field(key), "a word", describe(child));
    return child.Scalar();
  }
  YAML::Node child(const std::string& key) const { return node_[key]; }
  bool flag(const std::string& key, bool fallback) const {
    const std::string word = text(key, fallback ? "true" : "false");
    if (word != "true" && word != "false") throw InvalidInput(field(key), "true or false", "'" + input_text(word) + "'");
    return word == "true";
  }

  static double to_number(const YAML::Node& node, const std::string& field) {
    if (!node.IsScalar()) throw InvalidInput(field, "a number", describe(node));
    try {
      return node.as<double>();
    } catch (const YAML::Exception&) {
      throw InvalidInput(field, "a number", describe(node));
    }
  }

  template <int N>
  static Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& field) {
    if (!node.IsSequence() || node.size() != static_cast<std::size_t>(N))
      throw InvalidInput(field, "a list of " + std::to_string(N) + " numbers", describe(node));
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out(i) = to_number(node[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    return out;
  }

 private:
  YAML::Node node_;
  std::string path_;
};

// The value that `word` names in `table` (names.hpp).
template <typename Enum, std::size_t N>
Enum choice(const std::string& field, const std::string& word, const std::array<EnumName<Enum>, N>& table) {
  if (const auto value = from_name(table, word)) return *value;
  throw InvalidInput(field, "one of " + name_list(table), "'" + input_text(word) + "'");
}

Pose read_pose(const YAML::Node& node, const std::string& path) {
  const MapReader r(node, path, {"translation", "rotation_vector"});
  const Eigen::Vector3d t = MapReader::vector<3>(r.required("translation"), r.field("translation"));
  const Eigen::Vector3d theta_u =
      r.has("rotation_vector") ? MapReader::vector<3>(r.child("rotation_vector"), r.field("rotation_vector"))
                               : Eigen::Vector3d::Zero();
  return Pose::from_translation_rotation_vector(t, theta_u);
}

void require_positive(const std::string& field, double x) {
  if (!(x > 0.0) || !std::isfinite(x)) throw InvalidInput(field, "a finite number > 0", to_text(x));
}

std::string line_of(const YAML::Mark& mark) { return "line " + std::to_string(mark.line + 1); }

// What the reader refuses before yaml-cpp builds its tree, found by walking the parser's event
// stream once (YAML::Parser + YAML::EventHandler), so that nothing below ever recurses through a
// tree it has not bounded:
// - an anchor, an alias or a merge key (`<<`): no scenario needs them, and an alias may refer to
//   its own anchor (`a: &x {b: *x}`), which makes the tree a cycle that every walk follows for
//   ever (the crash of issue 22), or multiply a small text into a huge tree (a billion laughs);
// - an explicit tag (`!!str 1`, `!custom`): the reader types each value by its key, so a tag could
//   only be ignored or contradicted;
// - a key that is not a plain word (a list or a map as a key);
// - a key twice in one map: yaml-cpp keeps both entries and `node[key]` silently reads the first,
//   so a scenario edited by appending "dt: 0.001" would run with the old dt;
// - nesting deeper than ScenarioLimits::kMaxDepth, and a second document (YAML::Load would read the
//   first alone, silently).
// Each refusal names the source and the line.
class ScenarioShapeCheck final : public YAML::EventHandler {
 public:
  explicit ScenarioShapeCheck(std::string source) : source_(std::move(source)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { value(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    refuse(mark, "an alias (*name)", "write the value out");
  }
  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    refuse(mark, "an anchor (&" + input_text(name) + ")", "write each value out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, const std::string& text) override {
    check_tag(mark, tag);
    value(mark, &text);
    if (is_key_ && tag == "?" && text == "<<") refuse(mark, "a merge key (<<)", "write the keys out");
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, tag, false);
  }
  void OnSequenceEnd() override { frames_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, tag, true);
  }
  void OnMapEnd() override { frames_.pop_back(); }

 private:
  struct Frame {
    bool map = false;
    std::size_t children = 0;
    std::set<std::string> keys;  // of a map (a set: a hostile map may hold 10^5 keys)
  };

  [[noreturn]] void refuse(const YAML::Mark& mark, const std::string& what, const std::string& advice = "") const {
    throw InvalidInput(source_, "a scenario in plain YAML (docs/simulate.md)",
                       what + " at " + line_of(mark) + (advice.empty() ? "" : " (" + advice + ")"));
  }

  // "?": a plain scalar or a collection without a tag; "!": a quoted scalar (JSON's strings).
  void check_tag(const YAML::Mark& mark, const std::string& tag) const {
    if (tag != "?" && tag != "!") refuse(mark, "an explicit tag (" + input_text(tag) + ")");
  }

  // One child of the innermost collection; in a map every other child is a key. `text` is a
  // scalar's text, null for a null, and a collection is neither.
  void value(const YAML::Mark& mark, const std::string* text, bool collection = false) {
    is_key_ = false;
    if (frames_.empty()) return;
    Frame& frame = frames_.back();
    const bool key = frame.map && frame.children % 2 == 0;
    ++frame.children;
    if (!key) return;
    is_key_ = true;
    if (collection) refuse(mark, "a list or a map as a key");
    const std::string word = text ? *text : "";
    if (!frame.keys.insert(word).second)
      throw InvalidInput(source_, "each key once per map", "'" + input_text(word) + "' again at " + line_of(mark));
  }

  void open(const YAML::Mark& mark, const std::string& tag, bool map) {
    check_tag(mark, tag);
    value(mark, nullptr, true);
    if (static_cast<int>(frames_.size()) >= ScenarioLimits::kMaxDepth)
      throw InvalidInput(source_, "maps and lists nested at most " + std::to_string(ScenarioLimits::kMaxDepth) + " deep",
                         "deeper at " + line_of(mark));
    frames_.push_back(Frame{map, 0, {}});
  }

  std::string source_;
  std::vector<Frame> frames_;
  bool is_key_ = false;  // the last scalar was a map's key
};

// Refuses what ScenarioShapeCheck refuses, and a text longer than ScenarioLimits::kMaxBytes.
void check_shape(const std::string& yaml_text, const std::string& source) {
  if (yaml_text.size() > ScenarioLimits::kMaxBytes)
    throw InvalidInput(source, "a scenario of at most " + std::to_string(ScenarioLimits::kMaxBytes) + " bytes",
                       std::to_string(yaml_text.size()) + " bytes");
  std::istringstream in(yaml_text);
  YAML::Parser parser(in);
  ScenarioShapeCheck check(source);
  if (parser.HandleNextDocument(check) && parser.HandleNextDocument(check))
    throw InvalidInput(source, "one YAML document", "a second one (after ---)");
}

// control.lambda (a number, or the map of an adaptive gain), control.smooth_start, control.max_velocity
// and control.controlled_dof: the options of wvs/control.hpp, checked by Scenario::validate.
void read_control_options(const MapReader& c, Scenario& s) {
  if (c.has("lambda") && c.child("lambda").IsMap()) {
    const MapReader g(c.child("lambda"), c.field("lambda"), {"at_zero", "at_infinity", "slope_at_zero"});
    s.control.adaptive_gain = AdaptiveGain{g.number("at_zero"), g.number("at_infinity"), g.number("slope_at_zero")};
  } else {
    s.lambda = c.number("lambda", s.lambda);
  }
  if (c.has("smooth_start")) {
    const MapReader m(c.child("smooth_start"), c.field("smooth_start"), {"mu"});
    s.control.smooth_start = SmoothStart{m.number("mu", SmoothStart{}.mu)};
  }
  if (c.has("max_velocity")) s.control.max_velocity = MapReader::vector<6>(c.child("max_velocity"), c.field("max_velocity"));
  if (c.has("controlled_dof")) {
    const YAML::Node list = c.child("controlled_dof");
    if (!list.IsSequence() || list.size() != 6)
      throw InvalidInput(c.field("controlled_dof"), "a list of 6 flags (vx, vy, vz, wx, wy, wz), each 1 or 0", describe(list));
    for (std::size_t i = 0; i < 6; ++i) {
      const std::string field = c.field("controlled_dof") + "[" + std::to_string(i) + "]";
      const std::string word = list[i].IsScalar() ? list[i].Scalar() : "";
      if (word == "1" || word == "true") s.control.controlled_dof(static_cast<Eigen::Index>(i)) = true;
      else if (word == "0" || word == "false") s.control.controlled_dof(static_cast<Eigen::Index>(i)) = false;
      else throw InvalidInput(field, "1 or 0 (true or false)", describe(list[i]));
    }
  }
}

// A per-axis value of the robot section: one number for the six axes, or a list of six
// (vx, vy, vz, wx, wy, wz); `.inf` is no limit.
Vector6d per_axis(const YAML::Node& node, const std::string& field) {
  if (node.IsScalar()) return Vector6d::Constant(MapReader::to_number(node, field));
  if (!node.IsSequence()) throw InvalidInput(field, "a number or a list of 6 numbers (vx, vy, vz, wx, wy, wz)", describe(node));
  return MapReader::vector<6>(node, field);
}

// A whole number within [low, high] (a count of frames, a seed).
double whole_number(const MapReader& r, const std::string& key, double fallback, double low, double high) {
  const double x = r.number(key, fallback);
  if (!(x >= low && x <= high) || x != std::floor(x))
    throw InvalidInput(r.field(key), "a whole number in [" + to_text(low) + ", " + to_text(high) + "]", to_text(x));
  return x;
}

// The `robot:` section (robot.hpp); its values are checked by RobotModel::validate.
RobotModel read_robot(const YAML::Node& node) {
  const MapReader r(node, "robot",
                    {"camera_period", "latency_frames", "time_constant", "max_velocity", "max_acceleration", "pixel_noise",
                     "round_pixels", "dropout_probability", "seed"});
  RobotModel robot;
  robot.camera_period = r.number("camera_period", robot.camera_period);
  robot.latency_frames =
      static_cast<int>(whole_number(r, "latency_frames", 0.0, 0.0, static_cast<double>(RobotModel::kMaxLatencyFrames)));
  if (r.has("time_constant")) robot.time_constant = per_axis(r.child("time_constant"), r.field("time_constant"));
  if (r.has("max_velocity")) robot.max_velocity = per_axis(r.child("max_velocity"), r.field("max_velocity"));
  if (r.has("max_acceleration"))
    robot.max_acceleration = per_axis(r.child("max_acceleration"), r.field("max_acceleration"));
  robot.pixel_noise = r.number("pixel_noise", robot.pixel_noise);
  robot.round_pixels = r.flag("round_pixels", false);
  robot.dropout_probability = r.number("dropout_probability", robot.dropout_probability);
  robot.seed = static_cast<unsigned>(whole_number(r, "seed", 1.0, 0.0, 4294967295.0));
  return robot;
}

// The `vision:` section (wvs/vision/vision_model.hpp); its values are checked by VisionModel::validate.
VisionModel read_vision(const YAML::Node& node) {
  const MapReader r(node, "vision", {"target", "dot_radius", "image_noise", "seed", "min_area", "save_frames"});
  const std::string target = r.text("target", "dots");
  if (target != "dots")
    throw InvalidInput(r.field("target"), "dots (black discs tracked by vpDot2; AprilTags are not implemented)",
                       "'" + input_text(target) + "'");
  VisionModel vision;
  vision.dot_radius = r.number("dot_radius", vision.dot_radius);
  vision.image_noise = r.number("image_noise", vision.image_noise);
  vision.seed = static_cast<unsigned>(whole_number(r, "seed", 1.0, 0.0, 4294967295.0));
  vision.min_area = r.number("min_area", vision.min_area);
  vision.save_frames = r.flag("save_frames", true);
  return vision;
}

}  // namespace

namespace {

// The `arena:` section (docs/arena.md): the options of the QP and predictive laws; their values are
// checked by the laws' validate() when a law is built.
void read_arena(const YAML::Node& node, Scenario& s) {
  const MapReader a(node, "arena", {"visibility", "regularization", "slack_penalty", "predictive"});
  if (a.has("visibility")) {
    const MapReader v(a.child("visibility"), "arena.visibility", {"margin", "band", "gain"});
    s.qp.visibility.margin = v.number("margin", s.qp.visibility.margin);
    s.qp.visibility.band = v.number("band", s.qp.visibility.band);
    s.qp.visibility.gain = v.number("gain", s.qp.visibility.gain);
  }
  s.qp.regularization = a.number("regularization", s.qp.regularization);
  s.qp.slack_penalty = a.number("slack_penalty", s.qp.slack_penalty);
  if (a.has("predictive")) {
    const MapReader p(a.child("predictive"), "arena.predictive",
                      {"prediction_horizon", "control_horizon", "period", "velocity_weight", "margin", "max_velocity",
                       "reference_trajectory"});
    PredictiveLawOptions& o = s.predictive;
    o.prediction_horizon = static_cast<int>(whole_number(p, "prediction_horizon", o.prediction_horizon, 1.0, 1000.0));
    o.control_horizon = static_cast<int>(whole_number(p, "control_horizon", o.control_horizon, 1.0, 1000.0));
    o.period = p.number("period", o.period);
    o.velocity_weight = p.number("velocity_weight", o.velocity_weight);
    o.margin = p.number("margin", o.margin);
    if (p.has("max_velocity")) o.max_velocity = per_axis(p.child("max_velocity"), p.field("max_velocity"));
    o.reference_trajectory = p.flag("reference_trajectory", o.reference_trajectory);
  }
}

}  // namespace

// The section readers of scenario_sections.hpp, whose contracts are stated there.
namespace detail {

Camera read_camera(const YAML::Node& node) {
  const MapReader c(node, "camera", {"fx", "fy", "skew", "u0", "v0", "width", "height"});
  Camera camera;
  // No default camera (camera.hpp): the image and the focal length are the file's to give.
  const double width = c.number("width");
  const double height = c.number("height");
  // wvs::require_positive is this file's ("a finite number > 0"); in here the bare name would find
  // check.hpp's detail::require_positive first, whose message differs.
  wvs::require_positive("camera.width", width);
  wvs::require_positive("camera.height", height);
  camera.bounds = ImageBounds{0.0, width, 0.0, height};
  camera.intrinsics.fx = c.number("fx");
  camera.intrinsics.fy = c.number("fy", camera.intrinsics.fx);
  camera.intrinsics.skew = c.number("skew", 0.0);
  camera.intrinsics.u0 = c.number("u0", 0.5 * width);
  camera.intrinsics.v0 = c.number("v0", 0.5 * height);
  // Named by the file's keys (camera.fx), not by Intrinsics::validate's (K.fx).
  wvs::require_positive("camera.fx", camera.intrinsics.fx);
  wvs::require_positive("camera.fy", camera.intrinsics.fy);
  for (const auto& [key, x] : {std::pair{"camera.skew", camera.intrinsics.skew},
                               std::pair{"camera.u0", camera.intrinsics.u0}, std::pair{"camera.v0", camera.intrinsics.v0}})
    if (!std::isfinite(x)) throw InvalidInput(key, "a finite number", to_text(x));
  return camera;
}

Eigen::Matrix3Xd read_object_points(const YAML::Node& node) {
  const MapReader o(node, "object", {"points"});
  const YAML::Node points = o.required("points");
  if (!points.IsSequence()) throw InvalidInput("object.points", "a list of [x, y, z] points", describe(points));
  if (points.size() > ScenarioLimits::kMaxPoints)
    throw InvalidInput("object.points", "at most " + std::to_string(ScenarioLimits::kMaxPoints) + " points",
                       std::to_string(points.size()) + " points");
  Eigen::Matrix3Xd object_points(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    object_points.col(static_cast<Eigen::Index>(i)) =
        MapReader::vector<3>(points[i], "object.points[" + std::to_string(i) + "]");
  return object_points;
}

std::vector<Perturbation> read_perturbations(const YAML::Node& list) {
  if (!list.IsSequence()) throw InvalidInput("perturbations", "a list", describe(list));
  std::vector<Perturbation> perturbations;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string path = "perturbations[" + std::to_string(k) + "]";
    const MapReader p(list[k], path, {"start", "duration", "twist", "frame", "profile"});
    Perturbation perturbation;
    perturbation.start = p.number("start");
    perturbation.duration = p.number("duration");
    perturbation.twist = MapReader::vector<6>(p.required("twist"), p.field("twist"));
    perturbation.frame = choice(p.field("frame"), p.text("frame", "camera"), kTwistFrameNames);
    perturbation.profile =
        choice(p.field("profile"), p.text("profile", "bump"), kPerturbationProfileNames);
    perturbations.push_back(perturbation);
  }
  return perturbations;
}

ZoomProfile read_zoom(const YAML::Node& node) {
  const MapReader z(node, "zoom", {"start", "duration", "final_focal_scale", "principal_point_drift"});
  ZoomProfile zoom;
  zoom.start = z.number("start", 0.0);
  zoom.duration = z.number("duration");
  zoom.final_focal_scale = z.number("final_focal_scale");
  if (z.has("principal_point_drift"))
    zoom.principal_point_drift = MapReader::vector<2>(z.child("principal_point_drift"), z.field("principal_point_drift"));
  return zoom;
}

ImageNoise read_noise(const YAML::Node& node) {
  const MapReader n(node, "noise", {"sigma", "seed"});
  ImageNoise noise;
  noise.sigma = n.number("sigma");
  const double seed = n.number("seed", 1.0);
  if (!(seed >= 0.0) || seed != std::floor(seed) || seed > 4294967295.0)
    throw InvalidInput("noise.seed", "a non-negative integer", to_text(seed));
  noise.seed = static_cast<unsigned>(seed);
  return noise;
}

void read_control(const YAML::Node& node, Scenario& s) {
  const MapReader c(node, "control",
                    {"lambda", "interaction", "gain_matrix", "depth", "weighting", "smooth_start", "max_velocity",
                     "controlled_dof", "inverse_damping", "max_transition_points"});
  read_control_options(c, s);
  s.interaction = choice(c.field("interaction"), c.text("interaction", "current"), kInteractionNames);
  s.gain_matrix = choice(c.field("gain_matrix"), c.text("gain_matrix", "recomputed"), kGainMatrixNames);
  s.depth = choice(c.field("depth"), c.text("depth", "true"), kDepthSourceNames);
  s.inverse_damping = c.number("inverse_damping", s.inverse_damping);
  s.max_transition_points = static_cast<int>(whole_number(c, "max_transition_points", s.max_transition_points, 0.0,
                                                          ContinuousInverse::kMaxTransitionPoints));
  if (c.has("weighting")) {
    const MapReader w(c.child("weighting"), c.field("weighting"), {"n", "m"});
    s.shape.n = w.number("n", s.shape.n);
    s.shape.m = w.number("m", s.shape.m);
  }
}

std::vector<LawKind> read_laws(const YAML::Node& list) {
  if (!list.IsSequence()) throw InvalidInput("laws", "a list of law names", describe(list));
  std::vector<LawKind> laws;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string field = "laws[" + std::to_string(k) + "]";
    if (!list[k].IsScalar()) throw InvalidInput(field, "a law name", describe(list[k]));
    const auto kind = parse_law_name(list[k].Scalar());
    if (!kind) throw InvalidInput(field, "one of " + law_names_list(), "'" + input_text(list[k].Scalar()) + "'");
    if (std::find(laws.begin(), laws.end(), *kind) == laws.end()) laws.push_back(*kind);
  }
  return laws;
}

SettlingThresholds read_settling(const YAML::Node& node) {
  const MapReader st(node, "settling", {"position", "orientation"});
  SettlingThresholds settling;
  settling.position = st.number("position", settling.position);
  settling.orientation = st.number("orientation", settling.orientation);
  return settling;
}

}  // namespace detail

namespace {

// The scenario from its parsed tree, section by section in the file's documented order (the first
// bad value found is the one named); yaml-cpp's own exceptions (a key that is not a plain word, a
// value of the wrong type) are turned into InvalidInput by parse_scenario.
Scenario read_scenario(const YAML::Node& root) {
  const MapReader r(root, "",
                    {"name", "description", "dt", "duration", "camera", "object", "reference_pose", "initial_pose",
                     "perturbations", "zoom", "noise", "control", "laws", "settling", "robot", "arena", "vision"});
  Scenario s;
  s.name = r.text("name", s.name);
  s.description = r.text("description", "");
  s.dt = r.number("dt");
  s.duration = r.number("duration");
  s.camera = detail::read_camera(r.required("camera"));
  s.object_points = detail::read_object_points(r.required("object"));
  s.cdMo = read_pose(r.required("reference_pose"), "reference_pose");
  s.cMo_initial = r.has("initial_pose") ? read_pose(r.child("initial_pose"), "initial_pose") : s.cdMo;
  if (r.has("perturbations")) s.perturbations = detail::read_perturbations(r.child("perturbations"));
  if (r.has("zoom")) s.zoom = detail::read_zoom(r.child("zoom"));
  if (r.has("noise")) s.noise = detail::read_noise(r.child("noise"));
  if (r.has("control")) detail::read_control(r.child("control"), s);
  if (r.has("laws")) s.laws = detail::read_laws(r.child("laws"));
  else s.laws.assign(std::begin(kAllLaws), std::end(kAllLaws));
  if (r.has("settling")) s.settling = detail::read_settling(r.child("settling"));
  if (r.has("robot")) s.robot = read_robot(r.child("robot"));
  if (r.has("arena")) read_arena(r.child("arena"), s);
  if (r.has("vision")) s.vision = read_vision(r.child("vision"));
  s.validate();
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    check_shape(yaml_text, source);
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InvalidInput(source, "valid YAML",
                       "a syntax error at line " + std::to_string(e.mark.line + 1) + ": " + input_text(e.msg, detail::kParserMessageChars));
  }
  try {
    return read_scenario(root);
  } catch (const YAML::Exception& e) {
    // Found by tests/fuzz/scenario_fuzz.cpp (a map used as a key escaped as YAML::TypedBadConversion);
    // its input is in tests/fuzz/regressions/scenario/.
    throw InvalidInput(source, "a scenario of the documented shape (plain keys, values of the documented types)",
                       "at line " + std::to_string(e.mark.line + 1) + ": " + input_text(e.msg, detail::kParserMessageChars));
  }
}

Scenario load_scenario(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InvalidInput(file.string(), "a readable scenario file", "cannot open it");
  // One byte more than the bound, so that parse_scenario sees a file that is too long as such
  // without this reading all of it.
  std::string text(ScenarioLimits::kMaxBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InvalidInput(file.string(), "a readable scenario file", "a read error");
  text.resize(static_cast<std::size_t>(in.gcount()));
  Scenario s = parse_scenario(text, file.string());
  // The name defaults to the file's stem; the text has passed the checks, so loading it again is safe.
  const YAML::Node root = YAML::Load(text);
  if (!root["name"]) s.name = file.stem().string();
  return s;
}

}  // namespace wvs
