// The visibility QP law allocates nothing (no Eigen heap allocation) on its path where the
// unconstrained twist satisfies every barrier: its source and core's are compiled into this test
// with EIGEN_RUNTIME_NO_MALLOC. When the QP solver runs, vpQuadProg allocates (its vpMatrix
// temporaries and active set), which this guard cannot see (they are not Eigen's).
#include <boost/test/unit_test.hpp>

#include "../../scene.hpp"
#include "wvs/arena/visibility_qp_law.hpp"

namespace {

struct Scene {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, wvs::test::reference_pose(), o_P);
  wvs::FeatureMeasurement shifted(double dx) const {
    wvs::Pose p = wvs::test::reference_pose();
    p.t.x() += dx;
    return wvs::test::measure(camera, p, o_P);
  }
};

wvs::VisibilityQpLawOptions options(bool weighting, double eps) {
  wvs::VisibilityQpLawOptions o;
  o.law.weighting = weighting;
  o.law.lambda = 0.1;
  o.regularization = eps;
  o.visibility.margin = 30.0;
  o.visibility.band = 60.0;
  return o;
}

}  // namespace

BOOST_FIXTURE_TEST_CASE(the_qp_law_allocates_nothing_when_no_barrier_binds, Scene) {
  for (bool weighting : {false, true})
    for (double eps : {0.0, 1e-8})
      for (double dx : {0.03, 0.24}) {  // no point in the band; points in the band, no barrier binding
        const wvs::VisibilityQpLaw law(options(weighting, eps), reference);
        auto ws = law.make_workspace();
        const auto m = shifted(dx);
        Eigen::internal::set_is_malloc_allowed(false);
        law.compute(camera, m, ws);
        Eigen::internal::set_is_malloc_allowed(true);
        BOOST_TEST(!ws.qp.solved_qp);
        BOOST_TEST(ws.output.v_c.allFinite());
      }
}

BOOST_AUTO_TEST_CASE(the_guard_is_live_in_this_build) {
  // Negative control: an Eigen heap allocation under the guard throws here, so the test above
  // would fail on one inside the law (vpQuadProg's own new[] are not Eigen's and not seen: the QP
  // path allocates, as visibility_qp_law.hpp says).
  Eigen::internal::set_is_malloc_allowed(false);
  bool threw = false;
  try {
    Eigen::VectorXd allocated(64);
    allocated.setZero();
  } catch (const wvs::test::EigenAssertion&) {
    threw = true;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  BOOST_TEST(threw);
}
