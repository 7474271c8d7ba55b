// The image-based law allocates nothing once its workspace is built: the core sources are
// compiled into this test with EIGEN_RUNTIME_NO_MALLOC, so any Eigen heap allocation asserts.
#include <boost/test/unit_test.hpp>

#include "../scene.hpp"
#include "wvs/image_based_law.hpp"

BOOST_AUTO_TEST_CASE(image_based_law_allocates_nothing_per_iteration) {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const auto reference = wvs::test::reference_features(camera, wvs::test::reference_pose(), o_P);
  wvs::Pose cMo = wvs::test::reference_pose();
  cMo.t.x() += 0.03;
  for (bool weighting : {true, false})
    for (auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired,
                             wvs::InteractionEstimate::kMean})
      for (auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference})
        for (bool full : {true, false})
          for (bool exact : {false, true}) {  // exact: Eq. (8) with its D (with weighting)
            wvs::ImageBasedLawOptions options;
            options.weighting = weighting;
            options.interaction = interaction;
            options.gain_matrix = gain;
            options.full_diagnostics = full;
            options.exact_weight_rate = exact;
            const wvs::ImageBasedLaw law(options, reference);
            auto ws = law.make_workspace();
            auto m = wvs::FeatureMeasurement::of_size(law.size());
            wvs::test::measure(camera, cMo, o_P, m);
            Eigen::VectorXd s_star_dot = Eigen::VectorXd::Constant(2 * law.size(), 1e-3);
            Eigen::internal::set_is_malloc_allowed(false);
            law.compute(camera, m, ws);
            law.compute(camera, m, ws, s_star_dot);
            Eigen::internal::set_is_malloc_allowed(true);
            BOOST_CHECK(ws.output.v_c.allFinite());
          }
}

BOOST_AUTO_TEST_CASE(the_no_malloc_guard_is_armed) {
  // Proves the test above can fail: an allocation under the guard is caught.
  Eigen::internal::set_is_malloc_allowed(false);
  bool caught = false;
  try {
    Eigen::VectorXd v(100);
    v.setZero();
  } catch (const wvs::test::EigenAssertion&) {
    caught = true;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  BOOST_CHECK(caught);
}
