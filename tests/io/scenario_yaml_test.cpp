// Tests of wvs/io/scenario_yaml.hpp (and Scenario::validate): the shipped scenarios load, and each bad input is named.
#include "wvs/simulation/scenario.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(scenario_yaml_test)

namespace {

// A small valid scenario; `extra` is appended (top-level keys), `replace` swaps a line.
std::string scenario_text(const std::string& extra = "", const std::string& from = "", const std::string& to = "") {
  std::string text =
      "dt: 0.01\n"
      "duration: 2\n"
      "camera: {fx: 500, width: 500, height: 500}\n"
      "object:\n"
      "  points:\n"
      "    - [-0.1, -0.1, 0.0]\n"
      "    - [ 0.1, -0.1, 0.05]\n"
      "    - [ 0.1,  0.1, 0.0]\n"
      "    - [-0.1,  0.1, -0.05]\n"
      "reference_pose: {translation: [0, 0, 1], rotation_vector: [0, 0, 0]}\n"
      "perturbations:\n"
      "  - {start: 0.5, duration: 1, twist: [0.01, 0, 0, 0, 0, 0]}\n"
      "control: {lambda: 1.0, interaction: current}\n";
  if (!from.empty()) {
    const auto at = text.find(from);
    BOOST_REQUIRE_MESSAGE(at != std::string::npos, "test text has no '" << from << "'");
    text.replace(at, from.size(), to);
  }
  return text + extra;
}

// Parses `text`, expects wvs::InvalidInput naming `field`, and prints the message either way.
void check_rejected(const std::string& text, const std::string& field) {
  try {
    wvs::parse_scenario(text);
    BOOST_ERROR("expected wvs::InvalidInput naming '" << field << "', the scenario was accepted:\n" << text);
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST_MESSAGE("message: " << e.what());
    BOOST_CHECK_MESSAGE(e.field() == field, "expected field '" << field << "', got '" << e.field() << "' (" << e.what() << ")");
  }
}

std::filesystem::path shipped(const std::string& name) {
  return std::filesystem::path(WVS_SOURCE_DIR) / "scenarios" / (name + ".yaml");
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_minimal_scenario_parses_with_the_defaults) {
  const wvs::Scenario s = wvs::parse_scenario(scenario_text());
  BOOST_TEST(s.dt == 0.01);
  BOOST_TEST(s.object_points.cols() == 4);
  BOOST_TEST(s.laws.size() == 4u);  // all four laws when the file names none
  BOOST_TEST(s.perturbations.size() == 1u);
  BOOST_TEST((s.perturbations[0].frame == wvs::TwistFrame::kCamera));
  BOOST_TEST((s.perturbations[0].profile == wvs::PerturbationProfile::kBump));
  BOOST_TEST(s.camera.bounds.u_max == 500.0);
  // cMo_initial defaults to the reference pose.
  BOOST_TEST((s.cMo_initial.t - s.cdMo.t).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(the_shipped_paper_scenarios_load_and_each_has_a_weighted_and_an_unweighted_law) {
  for (const char* name : {"paper-zoom", "paper-constant-L", "paper-updated-L", "paper-robot-constant-L"}) {
    BOOST_TEST_CONTEXT(name) {
      const wvs::Scenario s = wvs::load_scenario(shipped(name));
      BOOST_TEST(s.name == name);
      BOOST_TEST(!s.perturbations.empty());
      bool weighted = false, unweighted = false;
      for (auto kind : s.laws) (wvs::is_weighted(kind) ? weighted : unweighted) = true;
      BOOST_TEST(weighted);
      BOOST_TEST(unweighted);
    }
  }
}

BOOST_AUTO_TEST_CASE(an_unknown_key_is_named_with_its_path) {
  check_rejected(scenario_text("speed: 3\n"), "speed");
  check_rejected(scenario_text("", "control: {lambda: 1.0,", "control: {lamda: 1.0,"), "control.lamda");
  check_rejected(scenario_text("", "twist:", "amplitude: 1, twist:"), "perturbations[0].amplitude");
}

BOOST_AUTO_TEST_CASE(a_missing_required_field_is_named) {
  check_rejected(scenario_text("", "dt: 0.01\n", ""), "dt");
  check_rejected(scenario_text("", "duration: 2\n", ""), "duration");
  check_rejected(scenario_text("", "reference_pose: {translation: [0, 0, 1], rotation_vector: [0, 0, 0]}\n", ""),
                 "reference_pose");
  check_rejected(scenario_text("", "{start: 0.5, ", "{"), "perturbations[0].start");
  check_rejected(scenario_text("", "reference_pose: {translation: [0, 0, 1], ", "reference_pose: {"),
                 "reference_pose.translation");
}

BOOST_AUTO_TEST_CASE(a_non_positive_control_period_is_refused) {
  check_rejected(scenario_text("", "dt: 0.01", "dt: 0"), "dt");
  check_rejected(scenario_text("", "dt: 0.01", "dt: -0.01"), "dt");
  check_rejected(scenario_text("", "dt: 0.01", "dt: .nan"), "dt");
  check_rejected(scenario_text("", "dt: 0.01", "dt: fast"), "dt");
}

BOOST_AUTO_TEST_CASE(an_object_with_fewer_than_four_points_is_refused) {
  check_rejected(scenario_text("", "    - [-0.1,  0.1, -0.05]\n", ""), "object.points");
}

BOOST_AUTO_TEST_CASE(a_point_the_reference_camera_cannot_see_is_named) {
  check_rejected(scenario_text("", "[ 0.1,  0.1, 0.0]", "[ 0.1,  0.1, -2.0]"), "object.points[2]");  // behind
  check_rejected(scenario_text("", "[ 0.1,  0.1, 0.0]", "[ 0.9,  0.1, 0.0]"), "object.points[2]");  // u = 700
}

BOOST_AUTO_TEST_CASE(bad_values_inside_sections_are_named) {
  check_rejected(scenario_text("", "duration: 1,", "duration: 0,"), "perturbations[0].duration");
  check_rejected(scenario_text("", "twist: [0.01, 0, 0, 0, 0, 0]", "twist: [0.01, 0, 0]"), "perturbations[0].twist");
  check_rejected(scenario_text("", "interaction: current", "interaction: sometimes"), "control.interaction");
  check_rejected(scenario_text("laws: [ibvs, fuzzy]\n"), "laws[1]");
  check_rejected(scenario_text("noise: {sigma: -1}\n"), "noise.sigma");
  check_rejected(scenario_text("zoom: {duration: 1, final_focal_scale: 0}\n"), "zoom.final_focal_scale");
}

BOOST_AUTO_TEST_CASE(a_yaml_syntax_error_names_its_line) {
  try {
    wvs::parse_scenario("dt: 0.01\nobject: [1, 2\n", "bad.yaml");
    BOOST_ERROR("a YAML syntax error was accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "bad.yaml");
    BOOST_TEST_MESSAGE(e.what());
    BOOST_TEST(std::string(e.what()).find("line") != std::string::npos, "message: " << e.what());
  }
}

BOOST_AUTO_TEST_CASE(a_missing_file_is_named) {
  BOOST_CHECK_THROW(wvs::load_scenario("/nonexistent/scenario.yaml"), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(the_mean_of_a_perturbation_profile_over_a_period_is_its_average) {
  for (auto profile : {wvs::PerturbationProfile::kBump, wvs::PerturbationProfile::kConstant}) {
    wvs::Perturbation p;
    p.start = 1.0;
    p.duration = 2.0;
    p.profile = profile;
    for (double t0 : {0.5, 0.99, 1.3, 2.0, 2.95}) {
      const double t1 = t0 + 0.1;
      // Midpoint rule with 10^4 samples: error below 1e-8 for this smooth profile (the constant one
      // is exact except at the window ends, which fall on no sample boundary here).
      double sum = 0.0;
      const int samples = 10000;
      for (int k = 0; k < samples; ++k) sum += p.factor(t0 + (k + 0.5) * (t1 - t0) / samples);
      BOOST_TEST(p.mean_factor(t0, t1) == sum / samples, boost::test_tools::tolerance(1e-4));
    }
  }
}

BOOST_AUTO_TEST_CASE(the_zoom_starts_at_the_reference_camera_and_ends_at_the_final_scale) {
  wvs::ZoomProfile zoom;
  zoom.start = 1.0;
  zoom.duration = 2.0;
  zoom.final_focal_scale = 2.0;
  zoom.principal_point_drift = {10.0, -5.0};
  const wvs::Camera reference = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
  BOOST_TEST(zoom.at(reference, 0.0).intrinsics.fx == reference.intrinsics.fx);
  BOOST_TEST(zoom.at(reference, 5.0).intrinsics.fx == 2.0 * reference.intrinsics.fx);
  BOOST_TEST(zoom.at(reference, 5.0).intrinsics.u0 == reference.intrinsics.u0 + 10.0);
  BOOST_TEST(zoom.at(reference, 5.0).intrinsics.v0 == reference.intrinsics.v0 - 5.0);
  const double mid = zoom.at(reference, 2.0).intrinsics.fx;
  BOOST_TEST(mid == 1.5 * reference.intrinsics.fx, boost::test_tools::tolerance(1e-12));  // smoothstep(1/2) = 1/2
}

BOOST_AUTO_TEST_CASE(law_names_round_trip) {
  for (auto kind : wvs::kAllLawVariants) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      BOOST_TEST((wvs::parse_law_name(wvs::law_name(kind)) == kind));
      // Every law has a counterpart of the other weighting (the report's side-by-side figures).
      BOOST_TEST(wvs::is_weighted(kind) != wvs::is_weighted(wvs::counterpart(kind)));
    }
  }
  for (auto kind : {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased, wvs::LawKind::kInvariant,
                    wvs::LawKind::kWeightedInvariant}) {
    BOOST_TEST((wvs::parse_law_name(wvs::law_name(kind)) == kind));
    BOOST_TEST(wvs::is_weighted(kind) != wvs::is_weighted(wvs::counterpart(kind)));
  }
  BOOST_TEST(!wvs::parse_law_name("IBVS").has_value());
}

BOOST_AUTO_TEST_CASE(a_key_given_twice_is_refused_with_the_line_of_the_second) {
  // yaml-cpp keeps both and node["dt"] reads the first: appending "dt: 0.001" would run at 0.01.
  const std::string top = scenario_text("dt: 0.001\n");
  check_rejected(top, "scenario");
  try {
    wvs::parse_scenario(top);
  } catch (const wvs::InvalidInput& e) {
    // scenario_text has 13 lines; the repeated key is on line 14.
    BOOST_TEST(std::string(e.what()).find("'dt' again at line 14") != std::string::npos, e.what());
  }
  // In a nested flow map and in a map inside a list.
  check_rejected(scenario_text("", "control: {lambda: 1.0,", "control: {lambda: 1.0, lambda: 2.0,"), "scenario");
  check_rejected(scenario_text("", "{start: 0.5,", "{start: 0.5, start: 0.7,"), "scenario");
  // Negative control: the same keys once each parse.
  BOOST_CHECK_NO_THROW(wvs::parse_scenario(scenario_text("", "control: {lambda: 1.0,", "control: {lambda: 2.0,")));
}

BOOST_AUTO_TEST_CASE(a_non_finite_or_non_positive_gain_or_period_is_refused) {
  check_rejected(scenario_text("", "lambda: 1.0", "lambda: .nan"), "control.lambda");
  check_rejected(scenario_text("", "lambda: 1.0", "lambda: 0"), "control.lambda");
  check_rejected(scenario_text("", "lambda: 1.0", "lambda: -1"), "control.lambda");
  check_rejected(scenario_text("", "dt: 0.01", "dt: -0.01"), "dt");
  check_rejected(scenario_text("", "dt: 0.01", "dt: .inf"), "dt");
  check_rejected(scenario_text("", "width: 500,", "width: 0,"), "camera.width");
  check_rejected(scenario_text("", "camera: {fx: 500,", "camera: {fx: .nan,"), "camera.fx");
  check_rejected(scenario_text("", "camera: {fx: 500,", "camera: {fx: .inf,"), "camera.fx");
  // No default camera (issue 23): the section is required.
  check_rejected(scenario_text("", "camera: {fx: 500, width: 500, height: 500}\n", ""), "camera");
}

BOOST_AUTO_TEST_CASE(the_control_options_parse_under_control_and_default_to_off) {
  const wvs::Scenario plain = wvs::parse_scenario(scenario_text());
  BOOST_TEST(!plain.control.adaptive_gain.has_value());
  BOOST_TEST(!plain.control.smooth_start.has_value());
  BOOST_TEST(!plain.control.max_velocity.has_value());
  BOOST_TEST(plain.control.controlled_dof.all());
  const std::string options =
      "control:\n"
      "  lambda: {at_zero: 4, at_infinity: 0.4, slope_at_zero: 30}\n"
      "  smooth_start: {mu: 3}\n"
      "  max_velocity: [0.1, 0.1, 0.1, 0.5, 0.5, 0.5]\n"
      "  controlled_dof: [1, 1, 1, 0, 0, true]\n";
  const wvs::Scenario s = wvs::parse_scenario(scenario_text(options, "control: {lambda: 1.0, interaction: current}\n", ""));
  BOOST_REQUIRE(s.control.adaptive_gain.has_value());
  BOOST_TEST(s.control.adaptive_gain->at_zero == 4.0);
  BOOST_TEST(s.control.adaptive_gain->at_infinity == 0.4);
  BOOST_TEST(s.control.adaptive_gain->slope_at_zero == 30.0);
  BOOST_REQUIRE(s.control.smooth_start.has_value());
  BOOST_TEST(s.control.smooth_start->mu == 3.0);
  BOOST_REQUIRE(s.control.max_velocity.has_value());
  BOOST_TEST((*s.control.max_velocity)(4) == 0.5);
  BOOST_TEST((s.control.controlled_dof == (wvs::DofMask() << true, true, true, false, false, true).finished()).all());
  // smooth_start: {} is mu = 4, vpServo's default.
  const wvs::Scenario d = wvs::parse_scenario(scenario_text("", "interaction: current}", "interaction: current, smooth_start: {}}"));
  BOOST_TEST(d.control.smooth_start->mu == 4.0);
}

BOOST_AUTO_TEST_CASE(nonsense_control_options_are_named_with_their_path) {
  const std::string line = "control: {lambda: 1.0, interaction: current}";
  check_rejected(scenario_text("", line, "control: {lambda: {at_zero: 4, at_infinity: 0.4}}"), "control.lambda.slope_at_zero");
  check_rejected(scenario_text("", line, "control: {lambda: {at_zero: 0.1, at_infinity: 0.4, slope_at_zero: 1}}"),
                 "control.lambda.at_infinity");
  check_rejected(scenario_text("", line, "control: {lambda: {at_zero: 4, at_infinity: 0.4, slope: 1}}"), "control.lambda.slope");
  check_rejected(scenario_text("", line, "control: {smooth_start: {mu: -1}}"), "control.smooth_start.mu");
  check_rejected(scenario_text("", line, "control: {smooth_start: {tau: 1}}"), "control.smooth_start.tau");
  check_rejected(scenario_text("", line, "control: {max_velocity: [1, 1, 1]}"), "control.max_velocity");
  check_rejected(scenario_text("", line, "control: {max_velocity: [1, 1, 0, 1, 1, 1]}"), "control.max_velocity[2]");
  check_rejected(scenario_text("", line, "control: {controlled_dof: [1, 1, 2, 1, 1, 1]}"), "control.controlled_dof[2]");
  check_rejected(scenario_text("", line, "control: {controlled_dof: [0, 0, 0, 0, 0, 0]}"), "control.controlled_dof");
  check_rejected(scenario_text("", line, "control: {interaction: user}"), "control.interaction");
  check_rejected(scenario_text("", line, "control: {inverse_damping: 1}"), "control.inverse_damping");
  check_rejected(scenario_text("", line, "control: {inverse_damping: -0.1}"), "control.inverse_damping");
  check_rejected(scenario_text("", line, "control: {inverse_damping: .nan}"), "control.inverse_damping");
  check_rejected(scenario_text("", line, "control: {max_transition_points: 17}"), "control.max_transition_points");
  check_rejected(scenario_text("", line, "control: {max_transition_points: 2.5}"), "control.max_transition_points");
}

BOOST_AUTO_TEST_CASE(the_arena_section_parses_and_its_flags_are_true_or_false) {
  const wvs::Scenario plain = wvs::parse_scenario(scenario_text());
  BOOST_TEST(!plain.predictive.reference_trajectory);
  const wvs::Scenario s = wvs::parse_scenario(scenario_text(
      "arena:\n"
      "  visibility: {margin: 12, band: 50, gain: 4}\n"
      "  predictive: {prediction_horizon: 5, control_horizon: 1, period: 0.02, reference_trajectory: true}\n"));
  BOOST_TEST(s.qp.visibility.margin == 12.0);
  BOOST_TEST(s.predictive.prediction_horizon == 5);
  BOOST_TEST(s.predictive.period == 0.02);
  BOOST_TEST(s.predictive.reference_trajectory);
  check_rejected(scenario_text("arena: {predictive: {reference_trajectory: maybe}}\n"), "arena.predictive.reference_trajectory");
  check_rejected(scenario_text("arena: {predictive: {reference_trajectory: [1]}}\n"), "arena.predictive.reference_trajectory");
}

BOOST_AUTO_TEST_CASE(the_continuous_inverse_settings_parse_under_control_and_default_to_the_laws) {
  const wvs::Scenario plain = wvs::parse_scenario(scenario_text());
  BOOST_TEST(plain.inverse_damping == wvs::LawOptions{}.inverse_damping);
  BOOST_TEST(plain.max_transition_points == wvs::LawOptions{}.max_transition_points);
  const wvs::Scenario s =
      wvs::parse_scenario(scenario_text("", "control: {lambda: 1.0, interaction: current}",
                                        "control: {inverse_damping: 0.003, max_transition_points: 5}"));
  BOOST_TEST(s.inverse_damping == 0.003);
  BOOST_TEST(s.max_transition_points == 5);
}

BOOST_AUTO_TEST_CASE(a_robot_section_is_read_with_per_axis_values) {
  const wvs::Scenario none = wvs::parse_scenario(scenario_text());
  BOOST_TEST(!none.robot.has_value());  // absent: the ideal loop
  const wvs::Scenario s = wvs::parse_scenario(scenario_text(
      "robot:\n"
      "  camera_period: 0.04\n"
      "  latency_frames: 2\n"
      "  time_constant: 0.05\n"
      "  max_velocity: [0.2, 0.2, 0.2, 0.5, 0.5, .inf]\n"
      "  max_acceleration: 2\n"
      "  pixel_noise: 0.3\n"
      "  round_pixels: true\n"
      "  dropout_probability: 0.01\n"
      "  seed: 7\n"));
  BOOST_TEST_REQUIRE(s.robot.has_value());
  BOOST_TEST(s.robot->camera_period == 0.04);
  BOOST_TEST(s.robot->latency_frames == 2);
  BOOST_TEST(s.robot->time_constant(3) == 0.05);
  BOOST_TEST(s.robot->max_velocity(0) == 0.2);
  BOOST_TEST(std::isinf(s.robot->max_velocity(5)));
  BOOST_TEST(s.robot->max_acceleration(5) == 2.0);
  BOOST_TEST(s.robot->pixel_noise == 0.3);
  BOOST_TEST(s.robot->round_pixels);
  BOOST_TEST(s.robot->dropout_probability == 0.01);
  BOOST_TEST(s.robot->seed == 7u);
}

BOOST_AUTO_TEST_CASE(nonsense_in_the_robot_section_is_named) {
  check_rejected(scenario_text("robot: {camera_priod: 0.04}\n"), "robot.camera_priod");
  check_rejected(scenario_text("robot: {camera_period: 0.035}\n"), "robot.camera_period");
  check_rejected(scenario_text("robot: {latency_frames: 1.5}\n"), "robot.latency_frames");
  check_rejected(scenario_text("robot: {latency_frames: -1}\n"), "robot.latency_frames");
  check_rejected(scenario_text("robot: {time_constant: [0.1, 0.1]}\n"), "robot.time_constant");
  check_rejected(scenario_text("robot: {time_constant: .nan}\n"), "robot.time_constant[0] (vx)");
  check_rejected(scenario_text("robot: {max_velocity: 0}\n"), "robot.max_velocity[0] (vx)");
  check_rejected(scenario_text("robot: {max_acceleration: fast}\n"), "robot.max_acceleration");
  check_rejected(scenario_text("robot: {round_pixels: maybe}\n"), "robot.round_pixels");
  check_rejected(scenario_text("robot: {dropout_probability: 1}\n"), "robot.dropout_probability");
  check_rejected(scenario_text("robot: {seed: -3}\n"), "robot.seed");
  check_rejected(scenario_text("robot: 25Hz\n"), "robot");
  check_rejected(scenario_text("robot: {}\nnoise: {sigma: 0.5}\n"), "noise");
}

namespace {

// Parses `text` and expects wvs::InvalidInput whose message holds `words`.
void check_refused_saying(const std::string& text, const std::string& words) {
  try {
    wvs::parse_scenario(text);
    BOOST_ERROR("expected a refusal saying '" << words << "', the scenario was accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST_MESSAGE("message: " << e.what());
    BOOST_CHECK_MESSAGE(std::string(e.what()).find(words) != std::string::npos,
                        "expected '" << words << "' in: " << e.what());
  }
}

std::string nested_lists(int depth) { return std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']'); }

}  // namespace

BOOST_AUTO_TEST_CASE(a_recursive_alias_is_refused_with_its_line_not_followed) {
  // Issue 22: these two made refuse_duplicate_keys recurse through the alias until the stack ran out.
  check_refused_saying("a: &x {b: *x}\n", "an anchor (&x) at line 1");
  std::ifstream file(shipped("paper-zoom"));
  std::stringstream buffer;
  buffer << file.rdbuf();
  const std::string zoom = buffer.str();
  const std::string line = std::to_string(std::count(zoom.begin(), zoom.end(), '\n') + 1);
  check_refused_saying(zoom + "x: &a [*a]\n", "an anchor (&a) at line " + line);
  // Negative control: the shipped scenario alone parses.
  BOOST_CHECK_NO_THROW(wvs::parse_scenario(zoom));
}

BOOST_AUTO_TEST_CASE(anchors_aliases_merge_keys_and_tags_are_refused_and_the_same_scenario_written_out_parses) {
  const std::string pose = "{translation: [0, 0, 1], rotation_vector: [0, 0, 0]}";
  check_refused_saying(scenario_text("initial_pose: *r\n", "reference_pose: {", "reference_pose: &r {"), "an anchor (&r)");
  // An alias always follows its anchor, which is refused first; one without an anchor is a
  // syntax error to yaml-cpp.
  check_refused_saying(scenario_text("initial_pose: *r\n"), "a syntax error at line 14");
  check_refused_saying(scenario_text("settling: {<<: {position: 0.001}}\n"), "a merge key (<<) at line 14");
  check_refused_saying(scenario_text("", "dt: 0.01", "dt: !!float 0.01"), "an explicit tag (tag:yaml.org,2002:float) at line 1");
  check_refused_saying(scenario_text("", "duration: 2", "duration: !seconds 2"), "an explicit tag (!seconds)");
  check_refused_saying(scenario_text("[a]: 1\n"), "a list or a map as a key at line 14");
  // Negative controls: the pose written out twice, a quoted value (JSON's strings, tag "!") and
  // a "<<" that is a quoted key (then an unknown key, named as such).
  BOOST_CHECK_NO_THROW(wvs::parse_scenario(scenario_text("initial_pose: " + pose + "\n")));
  BOOST_CHECK_NO_THROW(wvs::parse_scenario(scenario_text("name: \"quoted\"\n")));
  check_rejected(scenario_text("\"<<\": 1\n"), "<<");
}

BOOST_AUTO_TEST_CASE(a_second_document_is_refused_and_document_markers_alone_are_read) {
  check_refused_saying(scenario_text("---\ndt: 0.02\n"), "a second one");
  BOOST_CHECK_NO_THROW(wvs::parse_scenario("---\n" + scenario_text() + "...\n"));
}

BOOST_AUTO_TEST_CASE(nesting_beyond_the_bound_is_refused_before_the_tree_is_built) {
  // The root map is depth 1: a list value under it at depth kMaxDepth - 1 stays within the bound
  // (then refused as an unknown key), one level more is refused for its depth.
  const int bound = wvs::ScenarioLimits::kMaxDepth;
  check_rejected(scenario_text("deep: " + nested_lists(bound - 1) + "\n"), "deep");
  check_refused_saying(scenario_text("deep: " + nested_lists(bound) + "\n"), "nested at most 16 deep");
  // Far beyond: yaml-cpp's own recursion would reach its limit of 2000 or the stack's.
  check_refused_saying(scenario_text("deep: " + nested_lists(100000) + "\n"), "deeper at line 14");
  std::string block;
  for (int i = 0; i < 300; ++i) block += std::string(static_cast<std::size_t>(i), ' ') + "k" + std::to_string(i) + ":\n";
  check_refused_saying(block, "nested at most 16 deep, got deeper at line");
}

BOOST_AUTO_TEST_CASE(a_text_longer_than_the_bound_is_refused_and_one_at_the_bound_is_read) {
  const std::string text = scenario_text();
  const std::size_t bound = wvs::ScenarioLimits::kMaxBytes;
  // A comment pads the text to exactly the bound ("# " + filler + "\n").
  const std::string at_bound = text + "# " + std::string(bound - text.size() - 3, 'x') + "\n";
  BOOST_TEST_REQUIRE(at_bound.size() == bound);
  BOOST_CHECK_NO_THROW(wvs::parse_scenario(at_bound));
  check_refused_saying(at_bound + "\n", "at most 1048576 bytes, got 1048577 bytes");
}

BOOST_AUTO_TEST_CASE(more_points_than_the_bound_are_refused_and_the_bound_itself_is_read) {
  const auto with_points = [](std::size_t n) {
    std::string points;
    for (std::size_t i = 0; i < n; ++i) points += "    - [" + std::to_string(i % 100) + "e-3, 0.0, 0.0]\n";
    return scenario_text("", "    - [-0.1, -0.1, 0.0]\n", points);
  };
  BOOST_CHECK_NO_THROW(wvs::parse_scenario(with_points(wvs::ScenarioLimits::kMaxPoints - 3)));
  check_refused_saying(with_points(wvs::ScenarioLimits::kMaxPoints - 2), "object.points: expected at most 10000 points, got 10001 points");
}

BOOST_AUTO_TEST_CASE(a_scenario_file_beyond_the_bound_is_refused_without_reading_it_all) {
  const auto file = std::filesystem::temp_directory_path() / "wvs-scenario-too-long.yaml";
  {
    std::ofstream out(file);
    out << scenario_text() << "# " << std::string(2 * wvs::ScenarioLimits::kMaxBytes, 'x') << "\n";
  }
  try {
    wvs::load_scenario(file);
    BOOST_ERROR("a file of 2 MiB was accepted");
  } catch (const wvs::InvalidInput& e) {
    // load_scenario reads one byte more than the bound, so the size it reports is that.
    BOOST_TEST(std::string(e.what()).find("got 1048577 bytes") != std::string::npos, e.what());
    BOOST_TEST(e.field() == file.string());
  }
  std::filesystem::remove(file);
}

BOOST_AUTO_TEST_CASE(a_quoted_key_stays_one_short_line_in_the_message) {
  // A newline or a 10^4-character key quoted as is would make the CLI's one line several, or huge.
  for (const std::string& key : {std::string("\"dt\\nduration\""), std::string(10000, 'k')}) {
    try {
      wvs::parse_scenario(scenario_text(key + ": 1\n"));
      BOOST_ERROR("an unknown key was accepted");
    } catch (const wvs::InvalidInput& e) {
      const std::string message = e.what();
      BOOST_TEST(message.find('\n') == std::string::npos, message);
      BOOST_TEST(message.size() < 600u, message);  // the list of known keys is most of it
    }
  }
  check_refused_saying(scenario_text("\"dt\\nduration\": 1\n"), "unknown key 'dt\\nduration'");
}

BOOST_AUTO_TEST_SUITE_END()  // scenario_yaml_test
