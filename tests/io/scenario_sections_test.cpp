// Tests of analysis/io/src/scenario_sections.hpp, the readers of the scenario file's sections that
// read_scenario calls: each section's defaults, and each bad value named by its path in the file
// with the message parse_scenario gives (tests/io/scenario_yaml_test.cpp checks the whole file).
#include "../../analysis/io/src/scenario_sections.hpp"

#include <yaml-cpp/yaml.h>

#include <boost/test/unit_test.hpp>
#include <functional>
#include <string>
#include <vector>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(scenario_sections_test)

namespace {

// Runs `read`, expects wvs::InvalidInput with the message `message`, and prints it either way.
void check_refused(const std::function<void()>& read, const std::string& message) {
  try {
    read();
    BOOST_ERROR("expected wvs::InvalidInput \"" << message << "\", the section was accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(std::string(e.what()) == message);
  }
}

wvs::LawKind law(const char* name) {
  const auto kind = wvs::parse_law_name(name);
  BOOST_REQUIRE_MESSAGE(kind, "no law named " << name);
  return *kind;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_principal_point_defaults_to_the_image_centre_and_fy_to_fx) {
  const wvs::Camera camera = wvs::detail::read_camera(YAML::Load("{width: 640, height: 480, fx: 800}"));
  BOOST_TEST(camera.bounds.u_min == 0.0);
  BOOST_TEST(camera.bounds.u_max == 640.0);
  BOOST_TEST(camera.bounds.v_max == 480.0);
  BOOST_TEST(camera.intrinsics.fx == 800.0);
  BOOST_TEST(camera.intrinsics.fy == 800.0);
  BOOST_TEST(camera.intrinsics.u0 == 320.0);
  BOOST_TEST(camera.intrinsics.v0 == 240.0);
  BOOST_TEST(camera.intrinsics.skew == 0.0);
  // Given values are kept, not derived.
  const wvs::Camera given =
      wvs::detail::read_camera(YAML::Load("{width: 500, height: 500, fx: 800, fy: 700, u0: 10, v0: 20}"));
  BOOST_TEST(given.intrinsics.fy == 700.0);
  BOOST_TEST(given.intrinsics.u0 == 10.0);
}

BOOST_AUTO_TEST_CASE(a_bad_camera_value_is_named_by_its_key_in_the_file) {
  // The file's own message ("a finite number > 0"), not check.hpp's require_positive ("a positive number").
  check_refused([] { wvs::detail::read_camera(YAML::Load("{width: 500, height: 500, fx: 0}")); },
                "camera.fx: expected a finite number > 0, got 0");
  check_refused([] { wvs::detail::read_camera(YAML::Load("{width: -1, height: 500, fx: 500}")); },
                "camera.width: expected a finite number > 0, got -1");
  check_refused([] { wvs::detail::read_camera(YAML::Load("{width: 500, height: 500, fx: 500, u0: .nan}")); },
                "camera.u0: expected a finite number, got nan");
  check_refused([] { wvs::detail::read_camera(YAML::Load("{f: 500}")); },
                "camera.f: expected a known key (one of fx, fy, skew, u0, v0, width, height), got unknown key 'f'");
}

BOOST_AUTO_TEST_CASE(a_camera_without_its_image_or_focal_length_is_refused) {
  // Before issue 23 an empty section meant a 500 x 500 image and f = 500: no default camera now.
  for (const auto& [text, field] : {std::pair{"{}", "camera.width"}, std::pair{"{width: 640}", "camera.height"},
                                    std::pair{"{width: 640, height: 480}", "camera.fx"}}) {
    try {
      wvs::detail::read_camera(YAML::Load(text));
      BOOST_ERROR("accepted " << text);
    } catch (const wvs::InvalidInput& e) {
      BOOST_TEST(e.field() == field);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_object_points_are_one_column_each_in_the_files_order) {
  const Eigen::Matrix3Xd points = wvs::detail::read_object_points(YAML::Load("{points: [[1, 2, 3], [-4, 5.5, 0]]}"));
  BOOST_REQUIRE(points.cols() == 2);
  Eigen::Matrix<double, 3, 2> expected;
  expected << 1, -4, 2, 5.5, 3, 0;
  BOOST_TEST((points == expected), "got\n" << points << "\nexpected\n" << expected);
  check_refused([] { wvs::detail::read_object_points(YAML::Load("{points: [[1, 2, 3], [1, 2]]}")); },
                "object.points[1]: expected a list of 3 numbers, got a list");
  check_refused([] { wvs::detail::read_object_points(YAML::Load("{}")); },
                "object.points: expected a value (required field), got missing");
  check_refused([] { wvs::detail::read_object_points(YAML::Load("{points: 3}")); },
                "object.points: expected a list of [x, y, z] points, got '3'");
}

BOOST_AUTO_TEST_CASE(more_object_points_than_the_limit_are_refused_before_any_is_read) {
  // kMaxPoints + 1 points, the last of them not even a point: the count is what is refused.
  std::string text = "{points: [";
  for (std::size_t i = 0; i < wvs::ScenarioLimits::kMaxPoints; ++i) text += "[0, 0, 1], ";
  text += "x]}";
  check_refused([&] { wvs::detail::read_object_points(YAML::Load(text)); },
                "object.points: expected at most 10000 points, got 10001 points");
}

BOOST_AUTO_TEST_CASE(a_perturbation_defaults_to_a_bump_in_the_camera_frame) {
  const std::vector<wvs::Perturbation> list = wvs::detail::read_perturbations(
      YAML::Load("[{start: 0.5, duration: 1, twist: [0.01, 0, 0, 0, 0, 0.2]},"
                 " {start: 2, duration: 0.5, twist: [0, 0, 0, 0, 0, 0], frame: world, profile: constant}]"));
  BOOST_REQUIRE(list.size() == 2u);
  BOOST_TEST(list[0].start == 0.5);
  BOOST_TEST(list[0].duration == 1.0);
  BOOST_TEST(list[0].twist(0) == 0.01);
  BOOST_TEST(list[0].twist(5) == 0.2);
  BOOST_TEST((list[0].frame == wvs::TwistFrame::kCamera));
  BOOST_TEST((list[0].profile == wvs::PerturbationProfile::kBump));
  BOOST_TEST((list[1].frame == wvs::TwistFrame::kWorld));
  BOOST_TEST((list[1].profile == wvs::PerturbationProfile::kConstant));
  const YAML::Node short_twist =
      YAML::Load("[{start: 0, duration: 1, twist: [0, 0, 0, 0, 0, 0]}, {start: 0, duration: 1, twist: [0, 0, 0]}]");
  check_refused([&] { wvs::detail::read_perturbations(short_twist); },
                "perturbations[1].twist: expected a list of 6 numbers, got a list");
  check_refused([] { wvs::detail::read_perturbations(YAML::Load("{start: 0}")); },
                "perturbations: expected a list, got a map");
  check_refused([] { wvs::detail::read_perturbations(YAML::Load("[{duration: 1, twist: [0, 0, 0, 0, 0, 0]}]")); },
                "perturbations[0].start: expected a value (required field), got missing");
}

BOOST_AUTO_TEST_CASE(the_zoom_starts_at_zero_unless_given_and_needs_its_duration_and_scale) {
  const wvs::ZoomProfile zoom = wvs::detail::read_zoom(YAML::Load("{duration: 2, final_focal_scale: 1.5}"));
  BOOST_TEST(zoom.start == 0.0);
  BOOST_TEST(zoom.duration == 2.0);
  BOOST_TEST(zoom.final_focal_scale == 1.5);
  BOOST_TEST(zoom.principal_point_drift.isZero());
  const wvs::ZoomProfile drift = wvs::detail::read_zoom(
      YAML::Load("{start: 1, duration: 2, final_focal_scale: 1.5, principal_point_drift: [3, -2]}"));
  BOOST_TEST(drift.start == 1.0);
  BOOST_TEST(drift.principal_point_drift(1) == -2.0);
  check_refused([] { wvs::detail::read_zoom(YAML::Load("{duration: 2}")); },
                "zoom.final_focal_scale: expected a value (required field), got missing");
}

BOOST_AUTO_TEST_CASE(the_noise_seed_defaults_to_one_and_must_be_a_whole_number) {
  const wvs::ImageNoise noise = wvs::detail::read_noise(YAML::Load("{sigma: 0.5}"));
  BOOST_TEST(noise.sigma == 0.5);
  BOOST_TEST(noise.seed == 1u);
  BOOST_TEST(wvs::detail::read_noise(YAML::Load("{sigma: 0.5, seed: 4294967295}")).seed == 4294967295u);
  check_refused([] { wvs::detail::read_noise(YAML::Load("{sigma: 0.5, seed: 1.5}")); },
                "noise.seed: expected a non-negative integer, got 1.5");
  check_refused([] { wvs::detail::read_noise(YAML::Load("{sigma: 0.5, seed: 4294967296}")); },
                "noise.seed: expected a non-negative integer, got 4294967296");
}

BOOST_AUTO_TEST_CASE(the_control_section_changes_only_the_fields_it_names) {
  wvs::Scenario s;
  s.lambda = 0.7;
  s.inverse_damping = 0.03;
  s.shape.n = 5.0;
  wvs::detail::read_control(YAML::Load("{interaction: desired, weighting: {m: 2}}"), s);
  BOOST_TEST((s.interaction == wvs::InteractionEstimate::kDesired));
  BOOST_TEST((s.gain_matrix == wvs::GainMatrix::kRecomputed));  // the documented default
  BOOST_TEST((s.depth == wvs::DepthSource::kTrue));
  BOOST_TEST(s.lambda == 0.7);
  BOOST_TEST(s.inverse_damping == 0.03);
  BOOST_TEST(s.shape.n == 5.0);
  BOOST_TEST(s.shape.m == 2.0);
  BOOST_TEST(!s.control.adaptive_gain);
  // A map as lambda is an adaptive gain, and the constant gain is left as it was.
  wvs::detail::read_control(YAML::Load("{lambda: {at_zero: 4, at_infinity: 0.4, slope_at_zero: 30}}"), s);
  BOOST_REQUIRE(s.control.adaptive_gain);
  BOOST_TEST(s.control.adaptive_gain->at_infinity == 0.4);
  BOOST_TEST(s.lambda == 0.7);
  // interaction, gain_matrix and depth are not kept: absent, they are the file format's defaults.
  BOOST_TEST((s.interaction == wvs::InteractionEstimate::kCurrent));
  check_refused([&] { wvs::detail::read_control(YAML::Load("{weighting: {n: 4, k: 2}}"), s); },
                "control.weighting.k: expected a known key (one of n, m), got unknown key 'k'");
  check_refused([&] { wvs::detail::read_control(YAML::Load("{max_transition_points: 2.5}"), s); },
                "control.max_transition_points: expected a whole number in [0, 16], got 2.5");
}

BOOST_AUTO_TEST_CASE(each_law_is_kept_once_at_its_first_place) {
  const std::vector<wvs::LawKind> laws =
      wvs::detail::read_laws(YAML::Load("[weighted-ibvs, ibvs, weighted-ibvs, invariant, ibvs]"));
  const std::vector<wvs::LawKind> expected = {law("weighted-ibvs"), law("ibvs"), law("invariant")};
  BOOST_TEST((laws == expected), laws.size() << " laws");
  BOOST_TEST(wvs::detail::read_laws(YAML::Load("[]")).empty());
  check_refused([] { wvs::detail::read_laws(YAML::Load("ibvs")); }, "laws: expected a list of law names, got 'ibvs'");
  check_refused([] { wvs::detail::read_laws(YAML::Load("[ibvs, [invariant]]")); },
                "laws[1]: expected a law name, got a list");
}

BOOST_AUTO_TEST_CASE(an_unknown_law_is_named_by_its_place_in_the_list) {
  try {
    wvs::detail::read_laws(YAML::Load("[ibvs, pbvs]"));
    BOOST_ERROR("pbvs was read as a law");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "laws[1]");
    BOOST_TEST(std::string(e.what()).ends_with(", got 'pbvs'"), e.what());
  }
}

BOOST_AUTO_TEST_CASE(a_settling_threshold_not_given_keeps_its_default) {
  const wvs::SettlingThresholds settling = wvs::detail::read_settling(YAML::Load("{position: 0.01}"));
  BOOST_TEST(settling.position == 0.01);
  BOOST_TEST(settling.orientation == wvs::SettlingThresholds{}.orientation);
  check_refused([] { wvs::detail::read_settling(YAML::Load("{position: fast}")); },
                "settling.position: expected a number, got 'fast'");
}

BOOST_AUTO_TEST_SUITE_END()  // scenario_sections_test
