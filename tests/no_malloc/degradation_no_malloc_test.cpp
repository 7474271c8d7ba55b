// Graceful degradation and the continuous inverse allocate nothing once the workspaces exist:
// compiled with the core sources and EIGEN_RUNTIME_NO_MALLOC (see tests/CMakeLists.txt), so any
// Eigen heap allocation in the laws' degraded, blended and fallback paths, or in ContinuousInverse,
// asserts.
#include <Eigen/Core>
#include <boost/test/unit_test.hpp>

#include "wvs/continuous_inverse.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"

namespace wvs {
BOOST_AUTO_TEST_SUITE(degradation_no_malloc_test)
namespace {

struct NoMallocGuard {
  NoMallocGuard() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocGuard() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocGuard(const NoMallocGuard&) = delete;
  NoMallocGuard& operator=(const NoMallocGuard&) = delete;
};

struct Scene {
  ReferenceFeatures reference;
  FeatureMeasurement measurement;
  Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
};

Scene make_scene() {
  Eigen::Matrix3Xd o_P(3, 8);
  o_P << -0.1, 0.1, 0.1, -0.1, 0.0, 0.05, -0.08, 0.12,  //
      -0.1, -0.1, 0.1, 0.1, 0.02, -0.06, 0.04, 0.0,    //
      0.0, 0.05, -0.05, 0.1, -0.1, 0.08, 0.03, -0.02;
  Scene scene;
  const Pose cdMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero());
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, 1.1), Eigen::Vector3d(0.03, 0.02, 0.1));
  scene.reference.camera = scene.camera;
  scene.reference.pixels.resize(2, 8);
  scene.reference.depths.resize(8);
  scene.measurement = FeatureMeasurement::of_size(8);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d cd_P = cdMo * Eigen::Vector3d(o_P.col(i));
    scene.reference.pixels.col(i) = scene.camera.project(cd_P);
    scene.reference.depths(i) = cd_P.z();
    const Eigen::Vector3d c_P = cMo * Eigen::Vector3d(o_P.col(i));
    scene.measurement.measured(i) = true;
    scene.measurement.pixels.col(i) = scene.camera.project(c_P);
    scene.measurement.depths(i) = c_P.z();
  }
  return scene;
}

// The measurement with only the first `kept` points; the last of them slid to u = u_last.
FeatureMeasurement keep_first(const Scene& scene, int kept, double u_last) {
  FeatureMeasurement m = scene.measurement;
  m.measured.tail(8 - kept).setConstant(false);
  m.pixels(0, kept - 1) = u_last;
  return m;
}

template <class Law, class Options>
void run_all_paths(const Scene& scene, const Options& options, int& blended) {
  const Law law(options, scene.reference);
  auto ws = law.make_workspace();
  // Six kept: the sixth point fades through the blend's rank band (LawOptions::blend_weight_*).
  for (const int kept : {8, 6, 3, 2, 1})
    for (double u_last = 430.0; u_last < 500.0; u_last += 1.0) {
      // Its weight is 0 or nearly there, no point left, and the law stops: with BellShape{} = (4, 4)
      // the exponent |u - 250|^8 / (u (500 - u))^4 passes 700 (gamma < 1e-304) at u = 479.
      if (kept == 1 && u_last > 475.0) continue;
      const FeatureMeasurement m = keep_first(scene, kept, u_last);
      {
        const NoMallocGuard guard;
        law.compute(scene.camera, m, ws);
      }
      BOOST_TEST(ws.output.v_c.allFinite());
      if (ws.output.diagnostics.mode == LawMode::kBlended) ++blended;
    }
}

BOOST_AUTO_TEST_CASE(degraded_blended_and_continuous_paths_allocate_nothing) {
  const Scene scene = make_scene();
  int blended = 0;
  for (const auto inverse : {TaskInverse::kPseudo, TaskInverse::kContinuous})
    for (const bool full : {true, false})
      for (const auto interaction : {InteractionEstimate::kCurrent, InteractionEstimate::kDesired, InteractionEstimate::kMean}) {
        ImageBasedLawOptions image;
        image.inverse = inverse;
        image.full_diagnostics = full;
        image.interaction = interaction;
        run_all_paths<ImageBasedLaw>(scene, image, blended);
        InvariantLawOptions invariant;
        invariant.inverse = inverse;
        invariant.full_diagnostics = full;
        invariant.interaction = interaction;
        run_all_paths<InvariantLaw>(scene, invariant, blended);
      }
  BOOST_TEST(blended > 0);  // the blend ran under the guard
}

BOOST_AUTO_TEST_CASE(continuous_inverse_compute_apply_and_matrix_allocate_nothing) {
  const int n = 14;
  MatrixX6d J = MatrixX6d::Random(2 * n, 6);
  // Points 0 and 1 with proportional rows: the subsets holding both but too few others are
  // rank-deficient or near singular, so the damped eigendecomposition runs too.
  J.middleRows<2>(0) = (1.0 + 1e-4) * J.middleRows<2>(2);
  Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(n, 0.05, 0.95);  // 14 in transition, cap 12: rounding runs
  const Eigen::VectorXd y = Eigen::VectorXd::Random(2 * n);
  for (const double damping : {0.0, 1e-2}) {
    ContinuousInverse inverse(n, 2, 12, damping, true);
    Matrix6Xd M(6, 2 * n);
    Vector6d x;
    {
      const NoMallocGuard guard;
      inverse.compute(J, h);
      inverse.apply(J, y, x);
      inverse.matrix(J, M);
    }
    BOOST_TEST(inverse.summary().approximated());
    BOOST_TEST(inverse.summary().terms == 4096);
    if (damping > 0.0) BOOST_TEST(inverse.summary().damped_terms > 0);
    BOOST_TEST(x.allFinite());
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE_END()  // degradation_no_malloc_test
}  // namespace wvs
