// Tests of wvs/io/step.hpp with "method": "invariant" (Section IV) and "reference_camera".
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <fstream>
#include <sstream>

#include "wvs/io/step.hpp"
#include "wvs/camera.hpp"
#include "wvs/errors.hpp"
#include "wvs/pose.hpp"

BOOST_AUTO_TEST_SUITE(step_invariant_test)

namespace {

using nlohmann::json;

json invariant_example() {
  std::ifstream file(std::string(WVS_SOURCE_DIR) + "/examples/step-invariant.json");
  std::stringstream text;
  text << file.rdbuf();
  return wvs::parse_json(text.str());
}

json camera_json(const wvs::Intrinsics& K) {
  return {{"K", {{K.fx, K.skew, K.u0}, {0.0, K.fy, K.v0}, {0.0, 0.0, 1.0}}}, {"width", 500}, {"height", 500}};
}

double max_velocity_difference(const json& a, const json& b) {
  double diff = 0.0;
  for (int k = 0; k < 6; ++k) diff = std::max(diff, std::abs(a.at("velocity")[k].get<double>() - b.at("velocity")[k].get<double>()));
  return diff;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_shipped_invariant_example_answers_with_three_error_rows_per_point) {
  const json response = wvs::evaluate_step(invariant_example());
  BOOST_REQUIRE_EQUAL(response.at("velocity").size(), 6u);
  for (const auto& x : response.at("velocity")) BOOST_CHECK(x.is_number());
  BOOST_CHECK_EQUAL(response.at("weights").size(), 8u);
  BOOST_CHECK_EQUAL(response.at("error").size(), 24u);  // q - q*, three rows per point
  for (int k = 3; k < 6; ++k) BOOST_CHECK(response.at("error")[k].is_null());  // point 1 is not measured
  BOOST_CHECK_EQUAL(response.at("diagnostics").at("measured_points").get<int>(), 7);
  BOOST_CHECK_EQUAL(response.at("diagnostics").at("rank").get<int>(), 6);
  BOOST_CHECK(response.at("diagnostics").at("S_condition_number").is_number());
}

BOOST_AUTO_TEST_CASE(invariant_step_with_desired_interaction_ignores_the_current_intrinsics) {
  // The law of Section IV itself. The shipped example's sixth-strongest point has weight 0.0066
  // (its invariant task: condition number 1.5e3), below the blend's rank band [0.01, 0.1]: with
  // graceful degradation (the default) it is served by the weighted image-based law, which reads K
  // (checked at the end).
  json request = invariant_example();
  request["degradation"] = "off";
  const json before = wvs::evaluate_step(request);
  request["camera"]["K"] = {{700.0, -4.0, 230.0}, {0.0, 650.0, 270.0}, {0.0, 0.0, 1.0}};
  const json after = wvs::evaluate_step(request);
  BOOST_CHECK_EQUAL(max_velocity_difference(before, after), 0.0);
  // K* enters L-hat desired (m* = K*^-1 p*): another reference camera, another velocity.
  json other_reference = invariant_example();
  other_reference["degradation"] = "off";
  other_reference["reference_camera"]["K"] = {{700.0, -4.0, 230.0}, {0.0, 650.0, 270.0}, {0.0, 0.0, 1.0}};
  BOOST_CHECK_GT(max_velocity_difference(before, wvs::evaluate_step(other_reference)), 1e-6);
  // With the current interaction matrix K is used, and the velocity changes.
  request["interaction"] = "current";
  const json current = wvs::evaluate_step(request);
  BOOST_CHECK_GT(max_velocity_difference(before, current), 1e-6);
  // Graceful (the default): the weighted image-based law on this example, and K changes the twist.
  json graceful = invariant_example();
  const json graceful_before = wvs::evaluate_step(graceful);
  BOOST_CHECK_EQUAL(graceful_before.at("diagnostics").at("mode").get<std::string>(), "image_based");
  graceful["camera"]["K"] = {{700.0, -4.0, 230.0}, {0.0, 650.0, 270.0}, {0.0, 0.0, 1.0}};
  BOOST_CHECK_GT(max_velocity_difference(graceful_before, wvs::evaluate_step(graceful)), 1e-6);
}

BOOST_AUTO_TEST_CASE(invariant_step_at_the_reference_pose_gives_zero_velocity_although_K_differs_from_K_star) {
  // Eight points of a non-planar object; the reference image taken with K*, the current one with
  // another K at the same pose: q = q* (Eq. 16-17), v = 0.
  const double o_P[8][3] = {{-0.1, -0.1, 0.0}, {0.1, -0.1, 0.0},  {0.1, 0.1, 0.0},   {-0.1, 0.1, 0.0},
                            {-0.05, -0.06, 0.15}, {0.07, -0.04, 0.1}, {0.06, 0.08, 0.12}, {-0.08, 0.05, 0.08}};
  const wvs::Pose cdMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.01, -0.02, 1.0), Eigen::Vector3d(0.05, -0.03, 0.02));
  wvs::Camera reference_camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
  reference_camera.intrinsics = {600.0, 600.0, 0.0, 250.0, 250.0};
  wvs::Camera camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);  // the bounds; K below
  camera.intrinsics = {820.0, 790.0, 3.0, 240.0, 262.0};
  json points = json::array();
  for (const auto& P : o_P) {
    const Eigen::Vector3d c_P = cdMo * Eigen::Vector3d(P[0], P[1], P[2]);
    const Eigen::Vector2d p = camera.project(c_P);
    const Eigen::Vector2d p_ref = reference_camera.project(c_P);
    points.push_back({{"u", p.x()}, {"v", p.y()}, {"Z", c_P.z()}, {"u_ref", p_ref.x()}, {"v_ref", p_ref.y()}, {"Z_ref", c_P.z()}});
  }
  for (const char* interaction : {"current", "desired", "mean"})
    for (const bool weighting : {true, false}) {
      const json request = {{"method", "invariant"},
                            {"lambda", 0.5},
                            {"interaction", interaction},
                            {"weighting", {{"enabled", weighting}}},
                            {"camera", camera_json(camera.intrinsics)},
                            {"reference_camera", camera_json(reference_camera.intrinsics)},
                            {"points", points}};
      const json response = wvs::evaluate_step(request);
      double v_max = 0.0;
      for (const auto& x : response.at("velocity")) v_max = std::max(v_max, std::abs(x.get<double>()));
      BOOST_TEST_CONTEXT(interaction << " weighting " << weighting << ": v = " << response.at("velocity").dump()) {
        BOOST_TEST(v_max <= 1e-10);  // rounding of q, amplified by |L^+|
      }
      // q* does not depend on K* either (Eq. 17): without "reference_camera" the reference
      // pixels are read with K, and v is still 0 at the reference pose (K* only enters L*).
      json without = request;
      without.erase("reference_camera");
      BOOST_TEST(max_velocity_difference(wvs::evaluate_step(without), response) <= 1e-10);  // as above
    }
}

BOOST_AUTO_TEST_CASE(invariant_step_names_the_bad_reference_camera_field) {
  json request = invariant_example();
  request["reference_camera"]["K"][0][0] = -1.0;
  try {
    wvs::evaluate_step(request);
    BOOST_ERROR("no error for reference_camera.K");
  } catch (const wvs::InvalidInput& e) {
    BOOST_CHECK_MESSAGE(e.field().rfind("reference_camera", 0) == 0, "got field " << e.field());
  }
  // Fewer than three measured points: the invariant space does not exist.
  request = invariant_example();
  for (int i = 2; i < 8; ++i) request["points"][i]["u"] = request["points"][i]["v"] = nullptr;
  request["degradation"] = "off";
  BOOST_CHECK_THROW(wvs::evaluate_step(request), wvs::InsufficientFeatures);
  // Graceful (the default): the weighted image-based law on the two points.
  request.erase("degradation");
  const json fallback = wvs::evaluate_step(request);
  BOOST_TEST(fallback["diagnostics"]["mode"] == "image_based");
  BOOST_TEST(fallback["diagnostics"]["invariant_blend"] == 0.0);
}

BOOST_AUTO_TEST_CASE(a_subnormal_reference_depth_is_refused_by_name_on_both_laws_and_gains) {
  // Z* = 1.1e-319 is > 0 and finite, and 1 / Z* is infinite: W* L* had infinite entries, whose
  // JacobiSVD crashed the law's constructor (a fuzzer's find, tests/fuzz/regressions/step/
  // subnormal-reference-depth.json). Refused as bad input naming the point.
  for (const char* method : {"invariant", "ibvs"})
    for (const char* gain : {"fixed_at_reference", "recomputed"}) {
      json request = invariant_example();
      request["method"] = method;
      request["gain_matrix"] = gain;
      request["points"][3]["Z_ref"] = 1.1e-319;
      BOOST_TEST_CONTEXT(method << ", C " << gain) {
        try {
          wvs::evaluate_step(request);
          BOOST_ERROR("no error");
        } catch (const wvs::InvalidInput& e) {
          BOOST_CHECK_EQUAL(e.field(), "points[3].Z_ref");
        }
      }
    }
}

BOOST_AUTO_TEST_CASE(the_shipped_invariant_example_with_a_user_defined_L_hat_and_no_depths_is_served_by_the_fallback) {
  // "interaction": "user" reads no depth; the example's sixth weight, 0.0066, is below the blend's
  // rank band: the weighted image-based law serves it, with the constant L(s*, Z*) (the user's L-hat
  // is the invariant task's and has three rows per point), so it is the "desired" request's twist.
  json user = invariant_example();
  user["interaction"] = "user";
  json L = json::array();
  for (int i = 0; i < 24; ++i) {
    json row = json::array();
    for (int j = 0; j < 6; ++j) row.push_back(i % 6 == j ? 1.0 : 0.01 * (i - j));  // any finite, full-rank L-hat
    L.push_back(row);
  }
  user["interaction_matrix"] = L;
  for (auto& point : user["points"]) point.erase("Z");
  const json response = wvs::evaluate_step(user);  // threw "A: expected finite entries in W L-hat, got -nan"
  BOOST_TEST(response.at("diagnostics").at("mode").get<std::string>() == "image_based");
  json desired = user;
  desired["interaction"] = "desired";
  desired.erase("interaction_matrix");
  const json reference = wvs::evaluate_step(desired);
  BOOST_TEST(max_velocity_difference(response, reference) == 0.0);  // one law, one computation
  double v_max = 0.0;
  for (const auto& x : response.at("velocity")) v_max = std::max(v_max, std::abs(x.get<double>()));
  BOOST_TEST(v_max > 1e-4);  // a twist, not a zero from a law that did nothing
}

BOOST_AUTO_TEST_SUITE_END()  // step_invariant_test
