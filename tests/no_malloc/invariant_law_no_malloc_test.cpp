// InvariantLaw::compute allocates nothing once its workspace is built: this file is compiled
// with the core sources and EIGEN_RUNTIME_NO_MALLOC, so any Eigen heap allocation inside the
// law, its spaces or the task solver asserts.
#include <Eigen/Core>
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "wvs/invariant_law.hpp"

namespace wvs {
BOOST_AUTO_TEST_SUITE(invariant_law_no_malloc_test)
namespace {

// Eight points of a non-planar object, seen from a pose near the reference; one point not
// measured (NaN) so that the masked path runs too.
struct Scene {
  ReferenceFeatures reference;
  FeatureMeasurement measurement;
  Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
};

// Forbids Eigen heap allocations while alive; re-allows them even if the guarded code throws.
struct NoMallocGuard {
  NoMallocGuard() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocGuard() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocGuard(const NoMallocGuard&) = delete;
  NoMallocGuard& operator=(const NoMallocGuard&) = delete;
};

Scene make_scene() {
  Eigen::Matrix3Xd o_P(3, 8);
  o_P << -0.1, 0.1, 0.1, -0.1, 0.0, 0.05, -0.08, 0.12,  //
      -0.1, -0.1, 0.1, 0.1, 0.02, -0.06, 0.04, 0.0,    //
      0.0, 0.05, -0.05, 0.1, -0.1, 0.08, 0.03, -0.02;
  Scene scene;
  scene.camera.intrinsics.fx = 620.0;
  scene.camera.intrinsics.skew = 3.0;
  const Pose cdMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero());
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, 1.1), Eigen::Vector3d(0.03, 0.02, 0.1));
  Camera reference_camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  scene.reference.camera = reference_camera;
  scene.reference.pixels.resize(2, 8);
  scene.reference.depths.resize(8);
  scene.measurement = FeatureMeasurement::of_size(8);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d cd_P = cdMo * Eigen::Vector3d(o_P.col(i));
    scene.reference.pixels.col(i) = reference_camera.project(cd_P);
    scene.reference.depths(i) = cd_P.z();
    if (i == 5) continue;  // not measured: pixels stay NaN
    const Eigen::Vector3d c_P = cMo * Eigen::Vector3d(o_P.col(i));
    scene.measurement.measured(i) = true;
    scene.measurement.pixels.col(i) = scene.camera.project(c_P);
    scene.measurement.depths(i) = c_P.z();
  }
  return scene;
}

BOOST_AUTO_TEST_CASE(invariant_law_compute_allocates_nothing_for_every_option_combination) {
  const Scene scene = make_scene();
  const Eigen::VectorXd s_star_dot = Eigen::VectorXd::Constant(24, 1e-3);
  int combinations = 0;
  // The vectorised per-point passes (kAuto: L-hat current and desired, invariant_point_kernel.hpp)
  // and the scalar stages (kReference).
  for (const auto kernel : {PointKernel::kAuto, PointKernel::kGeneric, PointKernel::kReference})
    for (const bool weighting : {true, false})
      for (const auto interaction :
           {InteractionEstimate::kCurrent, InteractionEstimate::kDesired, InteractionEstimate::kMean})
        for (const auto gain : {GainMatrix::kRecomputed, GainMatrix::kFixedAtReference})
          for (const bool full : {true, false})
            for (const bool feed_forward : {false, true}) {
              InvariantLawOptions options;
              options.point_kernel = kernel;
              options.weighting = weighting;
              options.interaction = interaction;
              options.gain_matrix = gain;
              options.full_diagnostics = full;
              const InvariantLaw law(options, scene.reference);
              auto ws = law.make_workspace();
              {
                const NoMallocGuard guard;
                if (feed_forward)
                  law.compute(scene.camera, scene.measurement, ws, s_star_dot);
                else
                  law.compute(scene.camera, scene.measurement, ws);
              }
              BOOST_TEST(ws.output.v_c.allFinite());
              BOOST_TEST(ws.output.v_c.norm() > 0.0);
              ++combinations;
            }
  BOOST_TEST(combinations == 144);
}

BOOST_AUTO_TEST_CASE(invariant_law_with_every_control_option_allocates_nothing) {
  // The options of control.hpp one at a time and all together (control.hpp), on both gain matrices.
  const Scene scene = make_scene();
  InvariantLawOptions desired;
  desired.weighting = false;
  const MatrixX6d L_user = InvariantLaw(desired, scene.reference).WL_star();
  const Eigen::VectorXd s_star_dot = Eigen::VectorXd::Constant(24, 1e-3);
  int combinations = 0;
  for (int option = 0; option < 6; ++option)
    for (const auto gain : {GainMatrix::kRecomputed, GainMatrix::kFixedAtReference})
      for (const bool full : {true, false}) {
        InvariantLawOptions options;
        options.gain_matrix = gain;
        options.full_diagnostics = full;
        if (option == 0 || option == 5) options.control.adaptive_gain = AdaptiveGain{4.0, 0.4, 30.0};
        if (option == 1 || option == 5) options.control.smooth_start = SmoothStart{4.0};
        if (option == 2 || option == 5) options.control.max_velocity = Vector6d::Constant(1e-3);
        if (option == 3 || option == 5) options.control.controlled_dof << true, true, false, true, true, false;
        if (option == 4 || option == 5) {
          options.interaction = InteractionEstimate::kUserDefined;
          options.user_interaction = L_user;
        }
        const InvariantLaw law(options, scene.reference);
        auto ws = law.make_workspace();
        {
          const NoMallocGuard guard;
          ws.control.t = 0.0;
          law.compute(scene.camera, scene.measurement, ws);
          ws.control.t = 0.1;
          law.compute(scene.camera, scene.measurement, ws, s_star_dot);
        }
        BOOST_TEST(ws.output.v_c.allFinite());
        BOOST_TEST(ws.output.v_c.norm() > 0.0);
        ++combinations;
      }
  BOOST_TEST(combinations == 24);
}

BOOST_AUTO_TEST_CASE(invariant_law_with_four_points_allocates_nothing_on_the_rank_deficient_path) {
  // Four points: W L_q has rank <= 3, so the real-time solve takes its minimum-norm branch.
  const Scene scene = make_scene();
  ReferenceFeatures reference = scene.reference;
  reference.pixels = scene.reference.pixels.leftCols(4);
  reference.depths = scene.reference.depths.head(4);
  FeatureMeasurement measurement = FeatureMeasurement::of_size(4);
  measurement.pixels = scene.measurement.pixels.leftCols(4);
  measurement.depths = scene.measurement.depths.head(4);
  measurement.measured = scene.measurement.measured.head(4);
  for (const bool weighting : {true, false})
    for (const auto interaction : {InteractionEstimate::kCurrent, InteractionEstimate::kDesired}) {
      InvariantLawOptions options;
      options.weighting = weighting;
      options.interaction = interaction;
      options.full_diagnostics = false;
      const InvariantLaw law(options, reference);
      auto ws = law.make_workspace();
      {
        const NoMallocGuard guard;
        law.compute(scene.camera, measurement, ws);
      }
      BOOST_TEST(ws.output.diagnostics.rank <= 3);
      BOOST_TEST(std::isnan(ws.output.diagnostics.smallest_singular_value));  // the pivots decided, not the fallback
      BOOST_TEST(ws.output.v_c.allFinite());
      BOOST_TEST(ws.output.v_c.norm() > 0.0);
    }
}

BOOST_AUTO_TEST_CASE(invariant_law_reference_rate_allocates_nothing) {
  const Scene scene = make_scene();
  const InvariantLaw law(InvariantLawOptions{}, scene.reference);
  auto ws = law.make_workspace();
  const LawOutput& out = law.compute(scene.camera, scene.measurement, ws);
  const Eigen::VectorXd weights = out.weights;
  const Eigen::VectorXd weights_rate = Eigen::VectorXd::Constant(8, 0.1);
  Eigen::VectorXd s_star_dot(24);
  {
    const NoMallocGuard guard;
    law.reference_rate(weights, weights_rate, ws, s_star_dot);
  }
  BOOST_TEST(s_star_dot.allFinite());
}

}  // namespace

BOOST_AUTO_TEST_SUITE_END()  // invariant_law_no_malloc_test
}  // namespace wvs
