// The `vision:` section of a scenario (wvs/vision/vision_model.hpp) in every build: its fields are
// checked by name, and a build without ViSP refuses it with one line saying ViSP is needed.
#include <boost/test/unit_test.hpp>
#include <string>

#include "wvs/errors.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/image_measurement.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {
namespace {

const std::string kScenario = R"(
name: small
dt: 0.04
duration: 1
camera: {fx: 840, fy: 840, u0: 320, v0: 240, width: 640, height: 480}
object:
  points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
reference_pose: {translation: [0, 0, 0.75]}
control: {lambda: 0.5}
laws: [ibvs]
)";

bool names(const InvalidInput& e, const std::string& field) {
  BOOST_TEST_MESSAGE(e.what());
  return e.field() == field;
}

BOOST_AUTO_TEST_CASE(a_scenario_with_a_vision_section_is_refused_in_one_line_naming_visp_where_this_build_has_none) {
  const std::string text = kScenario + "vision: {dot_radius: 0.01}\n";
  if (vision_available()) {
    BOOST_TEST_MESSAGE("this build has ViSP: the section is read, and the refusal of a build without it is checked alone");
    const Scenario s = parse_scenario(text);
    BOOST_REQUIRE(s.vision.has_value());
    BOOST_TEST(s.vision->dot_radius == 0.01);
  } else {
    BOOST_CHECK_EXCEPTION(parse_scenario(text), InvalidInput, [](const InvalidInput& e) { return names(e, "vision"); });
  }
  // The refusal itself (what a build without ViSP runs): the field, ViSP named, one line.
  try {
    refuse_vision_without_visp();
    BOOST_FAIL("no refusal");
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    BOOST_TEST(e.field() == "vision");
    BOOST_TEST(what.find("ViSP") != std::string::npos);
    BOOST_TEST(what.find('\n') == std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(wvs_simulate_and_verify_refuse_a_rendered_scenario_without_visp_before_running) {
  // The run itself: simulate_law validates the scenario first.
  if (vision_available()) return;
  const Scenario s = [] {
    Scenario scenario = parse_scenario(kScenario);
    scenario.vision = VisionModel{};
    return scenario;
  }();
  BOOST_CHECK_EXCEPTION(simulate_law(s, LawKind::kImageBased), InvalidInput,
                        [](const InvalidInput& e) { return names(e, "vision"); });
}

BOOST_AUTO_TEST_CASE(without_a_vision_section_a_scenario_needs_no_visp) {
  const Scenario s = parse_scenario(kScenario);
  BOOST_TEST(!s.vision.has_value());
}

BOOST_AUTO_TEST_CASE(a_bad_vision_section_is_refused_naming_the_field_in_every_build) {
  const auto refused = [](const std::string& extra, const std::string& field) {
    BOOST_CHECK_EXCEPTION(parse_scenario(kScenario + extra), InvalidInput,
                          [&](const InvalidInput& e) { return names(e, field); });
  };
  refused("vision: {radius: 0.01}\n", "vision.radius");
  refused("vision: {dot_radius: -0.01}\n", "vision.dot_radius");
  refused("vision: {dot_radius: .nan}\n", "vision.dot_radius");
  refused("vision: {target: apriltag}\n", "vision.target");
  refused("vision: {image_noise: -1}\n", "vision.image_noise");
  refused("vision: {min_area: 0}\n", "vision.min_area");
  refused("vision: {save_frames: maybe}\n", "vision.save_frames");
  refused("vision: {seed: -3}\n", "vision.seed");
  refused("vision: [1, 2]\n", "vision");
  refused("noise: {sigma: 0.5}\nvision: {}\n", "noise");
  refused("robot: {camera_period: 0.04, pixel_noise: 0.1}\nvision: {}\n", "robot.pixel_noise");
  refused("robot: {camera_period: 0.04, dropout_probability: 0.1}\nvision: {}\n", "robot.dropout_probability");
}

BOOST_AUTO_TEST_CASE(a_hostile_vision_value_is_quoted_in_one_short_line) {
  // A block scalar puts newlines in the value; the message quotes it escaped and cut, as every
  // other field's (input_text.hpp).
  for (const std::string key : {"target", "save_frames"}) {
    const std::string text =
        kScenario + "vision:\n  " + key + ": |\n    one\n    two\n    " + std::string(200, 'x') + "\n";
    try {
      parse_scenario(text);
      BOOST_FAIL("no refusal for vision." + key);
    } catch (const InvalidInput& e) {
      const std::string what = e.what();
      BOOST_TEST(e.field() == "vision." + key);
      BOOST_TEST(what.find('\n') == std::string::npos, what);
      BOOST_TEST(what.size() < 300u, what);
    }
  }
}

}  // namespace
}  // namespace wvs
