// wvs::vision (dot_tracker.hpp): rendered discs tracked by vpDot2, against their true projections.
#include "wvs/vision/dot_tracker.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>

namespace wvs {
BOOST_AUTO_TEST_SUITE(dot_tracker_test)
namespace {

// ViSP's tutorial set-up (tutorial-ibvs-4pts-image-tracking): four dots on a 20 cm square,
// 640 x 480, K = (840, 840, 320, 240), the reference 0.75 m in front.
struct TutorialScene {
  Camera camera;
  Eigen::Matrix3Xd o_points{3, 4};
  Pose cdMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0, 0, 0.75), Eigen::Vector3d::Zero());
  VisionModel model;

  TutorialScene() {
    camera.intrinsics = {840.0, 840.0, 0.0, 320.0, 240.0};
    camera.bounds = {0.0, 640.0, 0.0, 480.0};
    o_points << -0.1, 0.1, 0.1, -0.1,  //
        -0.1, -0.1, 0.1, 0.1,          //
        0.0, 0.0, 0.0, 0.0;
  }
};

Pose pose(double x, double y, double z, double rx, double ry, double rz) {
  return Pose::from_translation_rotation_vector(Eigen::Vector3d(x, y, z), Eigen::Vector3d(rx, ry, rz));
}

BOOST_AUTO_TEST_CASE(a_dot_far_from_the_border_is_tracked_within_three_tenths_of_a_pixel_of_its_projection) {
  TutorialScene scene;
  RenderedDotTracker tracker(scene.model, scene.o_points, scene.cdMo, scene.camera);
  // A path of small steps around the reference (the trackers follow it frame to frame), tilted
  // up to 0.3 rad so that the discs are seen as ellipses.
  double worst = 0.0;
  for (int k = 0; k <= 60; ++k) {
    const double s = k / 60.0;
    const Pose cMo = pose(0.05 * s, -0.04 * s, 0.75 + 0.25 * s, 0.3 * s, -0.2 * s, 0.5 * s);
    const VisionFrame& frame = tracker.measure(scene.camera, cMo);
    for (int i = 0; i < 4; ++i) {
      BOOST_REQUIRE_MESSAGE(frame.status[static_cast<std::size_t>(i)] == TrackStatus::kTracked,
                            "point " << i << " at step " << k << ": " << track_status_name(frame.status[static_cast<std::size_t>(i)]));
      BOOST_REQUIRE_GT(frame.border_distance(i), 50.0);
      worst = std::max(worst, frame.error(i));
    }
  }
  BOOST_TEST_MESSAGE("worst tracking error inside: " << worst << " px");
  // 0.3 px: vpDot2's centroid is that of the whole pixels darker than mid-grey, so it moves in
  // steps as the disc (8 to 11 px radius here) slides over the grid (measured: 0.20 px at worst,
  // 0.03 px at the reference); perspective adds ~r^2 tan(tilt) / Z, below 0.01 px here.
  BOOST_TEST(worst < 0.3);
  BOOST_TEST(tracker.summary().frames == 61);
  BOOST_TEST(tracker.summary().lost_events == 0);
  BOOST_TEST(tracker.summary().max_inside == worst);
}

BOOST_AUTO_TEST_CASE(a_dot_crossing_the_border_is_reported_cut_then_lost_and_never_read_after) {
  TutorialScene scene;
  RenderedDotTracker tracker(scene.model, scene.o_points, scene.cdMo, scene.camera);
  // The camera moves along +x: the dots move left, point 0 (u = 208 at the reference) crosses u = 0.
  bool seen_cut = false, seen_lost = false;
  double cut_error = 0.0;
  for (int k = 0; k <= 160; ++k) {
    const Pose cMo = pose(-0.3 * k / 160.0 + 0.0, 0.0, 0.75, 0.0, 0.0, 0.0) * Pose::identity();
    const VisionFrame& frame = tracker.measure(scene.camera, cMo);
    const TrackStatus status = frame.status[0];
    if (status == TrackStatus::kCut) {
      BOOST_REQUIRE_MESSAGE(!seen_lost, "cut again after lost at step " << k);
      seen_cut = true;
      cut_error = std::max(cut_error, frame.error(0));
      // The centroid of the visible part: pulled inwards (u larger than the true centre's).
      BOOST_TEST(frame.measured_pixels(0, 0) > frame.true_pixels(0, 0));
    }
    if (status == TrackStatus::kLost) {
      BOOST_REQUIRE_MESSAGE(seen_cut, "lost at step " << k << " without being cut first");
      seen_lost = true;
    }
    if (seen_lost) {
      // Never read again while it stays out: not measured, no pixel.
      BOOST_REQUIRE_MESSAGE(status == TrackStatus::kLost, "step " << k << ": " << track_status_name(status));
      BOOST_TEST(std::isnan(frame.measured_pixels(0, 0)));
    }
    // The other dots stay inside and tracked.
    for (int i = 1; i < 4; ++i)
      if (frame.border_distance(i) > 20.0) BOOST_TEST((frame.status[static_cast<std::size_t>(i)] == TrackStatus::kTracked));
  }
  BOOST_TEST(seen_cut);
  BOOST_TEST(seen_lost);
  BOOST_TEST(tracker.summary().lost_events >= 1);
  // The negative control of the sub-pixel test above: at the border the error is not sub-pixel.
  BOOST_TEST_MESSAGE("largest error while cut: " << cut_error << " px");
  BOOST_TEST(cut_error > 1.0);
  BOOST_TEST(tracker.summary().max_border == cut_error);
}

BOOST_AUTO_TEST_CASE(a_lost_dot_that_comes_back_fully_inside_is_reacquired) {
  TutorialScene scene;
  RenderedDotTracker tracker(scene.model, scene.o_points, scene.cdMo, scene.camera);
  // Out along +x, then back to the reference.
  int lost_at = -1, reacquired_at = -1;
  for (int k = 0; k <= 320; ++k) {
    const double s = k <= 160 ? k / 160.0 : (320 - k) / 160.0;
    const VisionFrame& frame = tracker.measure(scene.camera, pose(-0.3 * s, 0.0, 0.75, 0.0, 0.0, 0.0));
    if (frame.status[0] == TrackStatus::kLost && lost_at < 0) lost_at = k;
    if (frame.status[0] == TrackStatus::kReacquired) {
      reacquired_at = k;
      // Only fully inside, by its diameter and more (the policy), and at its own dot.
      BOOST_TEST(frame.border_distance(0) > 10.0);
      BOOST_TEST(frame.error(0) < 0.3);  // the sub-pixel bound of the first test
    }
  }
  BOOST_TEST(lost_at > 0);
  BOOST_TEST(reacquired_at > 160);
  BOOST_TEST(tracker.summary().reacquired_events == 2);  // points 0 and 3 (both at u = 208) leave and come back
}

BOOST_AUTO_TEST_CASE(the_image_is_white_with_black_discs_at_the_projections) {
  TutorialScene scene;
  RenderedDotTracker tracker(scene.model, scene.o_points, scene.cdMo, scene.camera);
  tracker.render(scene.camera, scene.cdMo);
  // Disc centres (u = 320 -+ 112, v = 240 -+ 112) black, the image centre and corners white.
  BOOST_TEST(tracker.pixel(128, 208) < 10);
  BOOST_TEST(tracker.pixel(352, 432) < 10);
  BOOST_TEST(tracker.pixel(240, 320) == 255);
  BOOST_TEST(tracker.pixel(0, 0) == 255);
  // A disc radius of 0.01 m at 0.75 m is 11.2 px: 10 px off the centre is still dark, 13 px is white.
  BOOST_TEST(tracker.pixel(128, 218) < 128);
  BOOST_TEST(tracker.pixel(128, 221) > 200);
}

BOOST_AUTO_TEST_CASE(a_disc_on_the_last_column_and_row_of_the_image_is_painted_there) {
  // vpImageSimulator leaves the last row and column of its image unpainted; the renderer gives it
  // one more of each. Point 2 (0.1, 0.1) moved onto the corner pixel (639, 479).
  TutorialScene scene;
  RenderedDotTracker tracker(scene.model, scene.o_points, scene.cdMo, scene.camera);
  const double z = 0.75;
  tracker.render(scene.camera, pose(319.0 * z / 840.0 - 0.1, 239.0 * z / 840.0 - 0.1, z, 0.0, 0.0, 0.0));
  BOOST_TEST(tracker.pixel(479, 639) < 10);
  BOOST_TEST(tracker.pixel(479, 635) < 10);
  BOOST_TEST(tracker.pixel(475, 639) < 10);
}

BOOST_AUTO_TEST_CASE(a_bad_vision_section_or_image_is_refused_naming_the_field) {
  TutorialScene scene;
  VisionModel bad = scene.model;
  bad.dot_radius = -1.0;
  BOOST_CHECK_EXCEPTION(RenderedDotTracker(bad, scene.o_points, scene.cdMo, scene.camera), InvalidInput,
                        [](const InvalidInput& e) { return e.field() == "vision.dot_radius"; });
  Camera odd = scene.camera;
  odd.bounds.u_max = 640.5;
  BOOST_CHECK_EXCEPTION(RenderedDotTracker(scene.model, scene.o_points, scene.cdMo, odd), InvalidInput,
                        [](const InvalidInput& e) { return e.field() == "camera.width"; });
}

}  // namespace

BOOST_AUTO_TEST_SUITE_END()  // dot_tracker_test
}  // namespace wvs
