// The image-based law allocates nothing once its workspace is built: the core sources are
// compiled into this test with EIGEN_RUNTIME_NO_MALLOC, so any Eigen heap allocation asserts.
#include <boost/test/unit_test.hpp>
#include <vector>

#include "../scene.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/point_kernel.hpp"

BOOST_AUTO_TEST_SUITE(image_based_law_no_malloc_test)

namespace {

// Every per-point path this CPU runs: the scalar loop and the vectorised kernels.
std::vector<wvs::PointKernel> kernels() {
  std::vector<wvs::PointKernel> all = {wvs::PointKernel::kReference, wvs::PointKernel::kGeneric};
  if (wvs::avx2_supported()) all.push_back(wvs::PointKernel::kAvx2);
  return all;
}

// The paper's camera, a non-planar object and its reference, the camera 3 cm off the reference.
struct Scene {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, wvs::test::reference_pose(), o_P);
  const wvs::Pose cMo = [] {
    wvs::Pose p = wvs::test::reference_pose();
    p.t.x() += 0.03;
    return p;
  }();
};

}  // namespace

BOOST_FIXTURE_TEST_CASE(image_based_law_allocates_nothing_per_iteration, Scene) {
  for (const auto kernel : kernels())
  for (bool weighting : {true, false})
    for (auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired,
                             wvs::InteractionEstimate::kMean})
      for (auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference})
        for (bool full : {true, false})
          for (bool exact : {false, true}) {  // exact: Eq. (8) with its D (with weighting)
            wvs::ImageBasedLawOptions options;
            options.point_kernel = kernel;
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

BOOST_FIXTURE_TEST_CASE(image_based_law_with_every_control_option_allocates_nothing_per_iteration, Scene) {
  // The options of control.hpp, one at a time and all together, on both gain matrices and with
  // Eq. (8): the adaptive gain, the smooth start (its state in the workspace), the saturation,
  // the dof mask and a user-defined L-hat.
  wvs::ImageBasedLawOptions desired;
  desired.interaction = wvs::InteractionEstimate::kDesired;
  const wvs::MatrixX6d L_user = wvs::ImageBasedLaw(desired, reference).WL_star();
  int combinations = 0;
  for (int option = 0; option < 6; ++option)
    for (auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference})
      for (bool exact : {false, true})
        for (bool full : {true, false}) {
          wvs::ImageBasedLawOptions options;
          options.gain_matrix = gain;
          options.exact_weight_rate = exact;
          options.full_diagnostics = full;
          if (option == 0 || option == 5) options.control.adaptive_gain = wvs::AdaptiveGain{4.0, 0.4, 30.0};
          if (option == 1 || option == 5) options.control.smooth_start = wvs::SmoothStart{4.0};
          if (option == 2 || option == 5) options.control.max_velocity = wvs::Vector6d::Constant(1e-3);
          if (option == 3 || option == 5) options.control.controlled_dof << true, true, false, true, true, false;
          if (option == 4 || option == 5) {
            options.interaction = wvs::InteractionEstimate::kUserDefined;
            options.user_interaction = L_user;
          }
          const wvs::ImageBasedLaw law(options, reference);
          auto ws = law.make_workspace();
          auto m = wvs::FeatureMeasurement::of_size(law.size());
          wvs::test::measure(camera, cMo, o_P, m);
          Eigen::VectorXd s_star_dot = Eigen::VectorXd::Constant(2 * law.size(), 1e-3);
          Eigen::internal::set_is_malloc_allowed(false);
          ws.control.t = 0.0;
          law.compute(camera, m, ws);
          ws.control.t = 0.1;
          law.compute(camera, m, ws, s_star_dot);
          Eigen::internal::set_is_malloc_allowed(true);
          BOOST_CHECK(ws.output.v_c.allFinite());
          ++combinations;
        }
  BOOST_TEST(combinations == 48);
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

BOOST_AUTO_TEST_SUITE_END()  // image_based_law_no_malloc_test
