// Tests of wvs/io/step.hpp: the `wvs step` JSON contract.
#include "wvs/io/step.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "wvs/errors.hpp"
#include "wvs/pose.hpp"

BOOST_AUTO_TEST_SUITE(step_test)

namespace {

nlohmann::json example() {
  std::ifstream file(std::string(WVS_SOURCE_DIR) + "/examples/step-ibvs.json");
  std::stringstream text;
  text << file.rdbuf();
  return wvs::parse_json(text.str());
}

void expect_field(const nlohmann::json& request, const std::string& field) {
  try {
    wvs::evaluate_step(request);
    BOOST_ERROR("no error for " << field);
  } catch (const wvs::InvalidInput& e) {
    BOOST_CHECK_MESSAGE(e.field() == field, "expected field " << field << ", got " << e.field() << ": " << e.what());
  }
}

// A JSON number that holds a finite double. nlohmann::json stores NaN and infinities as numbers
// (is_number() is true for them), so is_number() alone cannot tell a finite velocity.
bool is_finite_number(const nlohmann::json& x) { return x.is_number() && std::isfinite(x.get<double>()); }

}  // namespace

BOOST_AUTO_TEST_CASE(the_finite_number_check_rejects_nan_and_infinity) {
  // Negative control of the check below: is_number() alone accepts NaN.
  const nlohmann::json nan = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK(nan.is_number());
  BOOST_CHECK(!is_finite_number(nan));
  BOOST_CHECK(!is_finite_number(nlohmann::json(std::numeric_limits<double>::infinity())));
  BOOST_CHECK(!is_finite_number(nlohmann::json(nullptr)));
  BOOST_CHECK(is_finite_number(nlohmann::json(0.25)));
}

BOOST_AUTO_TEST_CASE(the_shipped_example_answers_with_a_finite_velocity_and_one_weight_per_point) {
  const auto response = wvs::evaluate_step(example());
  BOOST_REQUIRE_EQUAL(response.at("velocity").size(), 6u);
  for (const auto& x : response.at("velocity")) BOOST_CHECK_MESSAGE(is_finite_number(x), "velocity " << x.dump());
  BOOST_CHECK_EQUAL(response.at("weights").size(), 8u);
  BOOST_CHECK_EQUAL(response.at("weights")[1].get<double>(), 0.0);  // point 1 is not measured
  BOOST_CHECK(response.at("error")[2].is_null());
  BOOST_CHECK_EQUAL(response.at("diagnostics").at("measured_points").get<int>(), 7);
  BOOST_CHECK_EQUAL(response.at("diagnostics").at("rank").get<int>(), 6);
}

BOOST_AUTO_TEST_CASE(weighting_off_and_on_give_different_velocities_when_points_are_near_the_border) {
  auto request = example();
  const auto weighted = wvs::evaluate_step(request).at("velocity");
  request["weighting"]["enabled"] = false;
  const auto classic = wvs::evaluate_step(request).at("velocity");
  double diff = 0.0;
  for (int k = 0; k < 6; ++k) diff += std::abs(weighted[k].get<double>() - classic[k].get<double>());
  BOOST_CHECK_GT(diff, 1e-3);
}

BOOST_AUTO_TEST_CASE(every_bad_input_names_its_field) {
  auto r = example();
  r.erase("camera");
  expect_field(r, "camera");
  r = example();
  r["method"] = "pbvs";
  expect_field(r, "method");
  r = example();
  r["colour"] = "red";
  expect_field(r, "colour");
  r = example();
  r["points"][3]["Z"] = -1.0;
  expect_field(r, "points[3].Z");
  r = example();
  r["points"][3]["Z"] = 0.0;
  expect_field(r, "points[3].Z");
  r = example();
  r["points"][0]["u"] = "12";
  expect_field(r, "points[0].u");
  r = example();
  r["points"][0].erase("u_ref");
  expect_field(r, "points[0].u_ref");
  r = example();
  r["points"][0]["v"] = nullptr;
  expect_field(r, "points[0]");
  r = example();
  r["camera"]["K"][0][0] = 0.0;
  expect_field(r, "camera.K");
  r = example();
  r["camera"]["K"][1][0] = 3.0;
  expect_field(r, "camera.K");
  r = example();
  r["camera"]["K"] = {1, 2, 3};
  expect_field(r, "camera.K[0]");
  r = example();
  r["camera"]["width"] = -500;
  expect_field(r, "camera.width");
  r = example();
  r["interaction"] = "sometimes";
  expect_field(r, "interaction");
  r = example();
  r["lambda"] = -0.5;
  expect_field(r, "lambda");
  r = example();
  r["weighting"]["n"] = 0;
  expect_field(r, "weighting.n");
  r = example();
  for (int i = 2; i < 8; ++i) r["points"][i]["u"] = r["points"][i]["v"] = nullptr;
  // Degradation off (the paper's law) stops below three weighted points; graceful (the default)
  // servos the four dof the two points fix, and says so.
  r["degradation"] = "off";
  BOOST_CHECK_THROW(wvs::evaluate_step(r), wvs::InsufficientFeatures);
  r.erase("degradation");
  const nlohmann::json degraded = wvs::evaluate_step(r);
  BOOST_TEST(degraded["diagnostics"]["mode"] == "degraded");
  // At most the four dof two points fix (fewer if one of them is nearly weightless).
  BOOST_TEST(degraded["diagnostics"]["controlled_dof"].get<int>() <= 4);
  BOOST_TEST(degraded["diagnostics"]["controlled_dof"] == degraded["diagnostics"]["rank"]);
  r["inverse"] = "continuous";
  r["degradation"] = "off";
  expect_field(r, "inverse");
  r["degradation"] = "sometimes";
  expect_field(r, "degradation");
  BOOST_CHECK_THROW(wvs::parse_json("{\"method\": "), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(nan_is_not_json_so_a_nan_depth_cannot_slip_through) {
  // JSON has no NaN literal; a NaN written by a sloppy producer is a parse error, named.
  BOOST_CHECK_THROW(wvs::parse_json("{\"Z\": NaN}"), wvs::InvalidInput);
  // A number beyond the range of a double is nlohmann's out_of_range, not a parse_error: it escaped
  // untyped until the step fuzzer found it (tests/fuzz/regressions/step/).
  BOOST_CHECK_THROW(wvs::parse_json("{\"Z\": 1e999}"), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(desired_interaction_needs_no_current_depth) {
  auto r = example();
  r["interaction"] = "desired";
  for (auto& p : r["points"]) p.erase("Z");
  BOOST_CHECK_NO_THROW(wvs::evaluate_step(r));
}

BOOST_AUTO_TEST_CASE(the_gain_must_be_given_and_positive) {
  // A gain moves a robot: a request without it is refused, not given 0.5.
  auto r = example();
  r.erase("lambda");
  expect_field(r, "lambda");
  r["lambda"] = 0.0;
  expect_field(r, "lambda");
  r["lambda"] = "0.5";
  expect_field(r, "lambda");
  r["lambda"] = 0.5;
  BOOST_CHECK_NO_THROW(wvs::evaluate_step(r));
}

BOOST_AUTO_TEST_CASE(the_exact_weight_rate_is_taken_by_ibvs_and_refused_by_the_invariant_law) {
  auto r = example();
  r["exact_weight_rate"] = true;
  const nlohmann::json exact = wvs::evaluate_step(r);
  r["exact_weight_rate"] = false;
  const nlohmann::json approximate = wvs::evaluate_step(r);
  // Point 1 of the example is not measured and point 3 is near the border (gamma < 1), so W-dot
  // is not zero and Eq. (8) gives another velocity than Eq. (9): the option is not ignored.
  BOOST_TEST(exact["velocity"] != approximate["velocity"], exact["velocity"].dump() << " vs " << approximate["velocity"].dump());
  r["exact_weight_rate"] = "yes";
  expect_field(r, "exact_weight_rate");
  std::ifstream file(std::string(WVS_SOURCE_DIR) + "/examples/step-invariant.json");
  std::stringstream text;
  text << file.rdbuf();
  auto inv = wvs::parse_json(text.str());
  BOOST_CHECK_NO_THROW(wvs::evaluate_step(inv));
  inv["exact_weight_rate"] = true;
  expect_field(inv, "exact_weight_rate");
}

// The control options in a request (README, `wvs step`): the adaptive gain as an object, the
// smooth start with its time and initial value passed back and forth, the saturation, the dof
// mask and a user-defined L-hat; each changes the answer as it should, and nonsense is refused.
BOOST_AUTO_TEST_CASE(control_options_in_a_request_act_and_are_reported) {
  const nlohmann::json base = example();
  const auto velocity = [](const nlohmann::json& response) {
    wvs::Vector6d v;
    for (int k = 0; k < 6; ++k) v(k) = response.at("velocity")[static_cast<size_t>(k)].get<double>();
    return v;
  };
  const nlohmann::json plain = wvs::evaluate_step(base);
  const wvs::Vector6d v_plain = velocity(plain);
  BOOST_TEST(plain.at("diagnostics").at("gain").get<double>() == base.at("lambda").get<double>());
  BOOST_TEST(plain.at("diagnostics").at("saturation_scale").get<double>() == 1.0);

  nlohmann::json adaptive = base;
  adaptive["lambda"] = {{"at_zero", 4.0}, {"at_infinity", 0.4}, {"slope_at_zero", 30.0}};
  const double gain = wvs::evaluate_step(adaptive).at("diagnostics").at("gain").get<double>();
  BOOST_TEST(gain > 0.4);
  BOOST_TEST(gain < 4.0);

  // Smooth start: zero at t = 0; the initial value returned, passed back at t = 0.5 with the same
  // image, gives v (1 - exp(-mu t)).
  nlohmann::json start = base;
  start["smooth_start"] = {{"mu", 4.0}};
  start["t"] = 0.0;
  const nlohmann::json first = wvs::evaluate_step(start);
  BOOST_TEST(velocity(first).norm() == 0.0);
  nlohmann::json later = start;
  later["t"] = 0.5;
  later["smooth_start"]["initial"] = first.at("smooth_start_initial");
  // A few eps of |v|: two products and a sum.
  BOOST_TEST((velocity(wvs::evaluate_step(later)) - v_plain * (1.0 - std::exp(-2.0))).norm() <= 1e-15 * v_plain.norm());
  nlohmann::json no_initial = start;
  no_initial["t"] = 0.5;
  expect_field(no_initial, "smooth_start.initial");
  nlohmann::json t_alone = base;
  t_alone["t"] = 0.5;
  expect_field(t_alone, "t");

  nlohmann::json saturated = base;
  saturated["max_velocity"] = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) saturated["max_velocity"].push_back(0.5 * v_plain.cwiseAbs().maxCoeff());
  const nlohmann::json s = wvs::evaluate_step(saturated);
  BOOST_TEST(s.at("diagnostics").at("saturation_scale").get<double>() == 0.5);
  saturated["max_velocity"][2] = -1.0;
  expect_field(saturated, "max_velocity[2]");

  nlohmann::json masked = base;
  masked["controlled_dof"] = {true, true, true, true, true, false};
  BOOST_TEST(velocity(wvs::evaluate_step(masked))(5) == 0.0);
  masked["controlled_dof"][5] = 0;
  expect_field(masked, "controlled_dof[5]");

  nlohmann::json user = base;
  user["interaction"] = "user";
  expect_field(user, "interaction_matrix");
  user["interaction_matrix"] = nlohmann::json::array();
  for (size_t i = 0; i < 2 * base.at("points").size(); ++i) user["interaction_matrix"].push_back({-1, 0, 0, 0, -1, 0});
  BOOST_TEST(velocity(wvs::evaluate_step(user)).allFinite());
  user["interaction_matrix"].erase(0);
  expect_field(user, "user_interaction");  // 2n - 1 rows
  nlohmann::json unused = base;
  unused["interaction_matrix"] = {{1, 0, 0, 0, 0, 0}};
  expect_field(unused, "interaction_matrix");
}

BOOST_AUTO_TEST_CASE(a_bad_depth_reads_as_the_law_words_it) {
  // The law's words (core/src/image_based_law.cpp): "a finite depth > 0", the number in its
  // shortest form ("-1", not std::to_string's "-1.000000").
  nlohmann::json r = example();
  r["points"][3]["Z"] = -1.0;
  try {
    wvs::evaluate_step(r);
    BOOST_ERROR("a negative depth was accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(std::string(e.what()) == "points[3].Z: expected a finite depth > 0, got -1");
  }
}

BOOST_AUTO_TEST_CASE(a_request_beyond_the_size_bound_is_refused_before_it_is_parsed) {
  const std::size_t bound = wvs::RequestLimits::kMaxBytes;
  // Blanks around the example: valid JSON of any length, so only the size can refuse it.
  std::ifstream file(std::string(WVS_SOURCE_DIR) + "/examples/step-ibvs.json");
  std::stringstream text;
  text << file.rdbuf();
  const std::string at_bound = text.str() + std::string(bound - text.str().size(), ' ');
  BOOST_CHECK_NO_THROW(wvs::evaluate_step(wvs::parse_json(at_bound)));
  try {
    wvs::parse_json(at_bound + " ");
    BOOST_ERROR("a request of kMaxBytes + 1 bytes was parsed");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(std::string(e.what()) == "input: expected a request of at most 16777216 bytes, got 16777217 bytes");
  }
  // read_request stops reading one byte past the bound.
  std::istringstream stream(at_bound + std::string(bound, ' '));
  BOOST_CHECK_THROW(wvs::read_request(stream, "stream"), wvs::InvalidInput);
  BOOST_TEST(stream.tellg() == static_cast<std::streamoff>(bound + 1));
  std::istringstream short_stream(text.str());
  BOOST_TEST(wvs::read_request(short_stream, "stream") == example());
}

BOOST_AUTO_TEST_CASE(nesting_beyond_the_depth_bound_is_refused_while_parsing) {
  const auto nested = [](int depth) { return std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']'); };
  BOOST_CHECK_NO_THROW(wvs::parse_json(nested(wvs::RequestLimits::kMaxDepth)));
  for (const int depth : {wvs::RequestLimits::kMaxDepth + 1, 1000000}) {
    try {
      wvs::parse_json(nested(depth));
      BOOST_ERROR("a nesting of " << depth << " was parsed");
    } catch (const wvs::InvalidInput& e) {
      BOOST_TEST(std::string(e.what()) == "input: expected objects and arrays nested at most 16 deep, got deeper");
    }
  }
}

BOOST_AUTO_TEST_CASE(the_point_bound_is_answered_in_linear_memory_and_one_more_point_is_refused) {
  // kMaxPoints copies of the example's points: the law's memory is linear in n (C* = (W* L*)^+
  // was once built from a 2n x 2n identity: 320 GB at this n, a bad_alloc).
  nlohmann::json r = example();
  const nlohmann::json points = r["points"];
  r["points"] = nlohmann::json::array();
  for (std::size_t i = 0; i < wvs::RequestLimits::kMaxPoints; ++i) r["points"].push_back(points[i % points.size()]);
  const nlohmann::json response = wvs::evaluate_step(r);
  BOOST_TEST(response.at("weights").size() == wvs::RequestLimits::kMaxPoints);
  r["points"].push_back(points[0]);
  try {
    wvs::evaluate_step(r);
    BOOST_ERROR("kMaxPoints + 1 points were accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(std::string(e.what()) == "points: expected at most 100000 points, got 100001 points");
  }
}

BOOST_AUTO_TEST_SUITE_END()  // step_test
