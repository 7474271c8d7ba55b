// wvs::visp::Servo allocates nothing per computeControlLaw() but the vpColVector it returns: the
// core sources and servo.cpp are compiled into this test with EIGEN_RUNTIME_NO_MALLOC (any Eigen
// heap allocation throws), and every malloc / calloc / realloc of the process is counted (glibc:
// the definitions below take the place of the C library's, which they call), which sees ViSP's
// allocations too.
#include <boost/test/unit_test.hpp>
#include <cstddef>
#include <vector>

#include <visp3/visual_features/vpFeatureBuilder.h>

#include "wvs/visp/servo.hpp"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
}

namespace {
bool counting = false;
long allocations = 0;
}  // namespace

extern "C" void* malloc(size_t size) {
  if (counting) ++allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t count, size_t size) {
  if (counting) ++allocations;
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* p, size_t size) {
  if (counting) ++allocations;
  return __libc_realloc(p, size);
}

namespace {

struct Scene {
  std::vector<vpPoint> points;
  std::vector<vpFeaturePoint> s, s_star;
  Scene() {
    const double o_P[5][3] = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}, {0.02, 0.03, 0.05}};
    for (const auto& P : o_P) {
      points.emplace_back();
      points.back().setWorldCoordinates(P[0], P[1], P[2]);
    }
    s.resize(points.size());
    s_star.resize(points.size());
    track(vpHomogeneousMatrix(0, 0, 0.75, 0, 0, 0), s_star);
    track(vpHomogeneousMatrix(0.03, -0.02, 0.8, 0.05, 0.02, 0.1), s);
  }
  void track(const vpHomogeneousMatrix& cMo, std::vector<vpFeaturePoint>& features) {
    for (size_t i = 0; i < points.size(); ++i) {
      points[i].track(cMo);
      vpFeatureBuilder::create(features[i], points[i]);
    }
  }
};

// The allocations of one call, and the Eigen guard on inside it.
template <class Call>
long allocations_of(Call&& call) {
  Eigen::internal::set_is_malloc_allowed(false);
  allocations = 0;
  counting = true;
  call();
  counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  return allocations;
}

}  // namespace

BOOST_AUTO_TEST_CASE(compute_control_law_allocates_only_the_returned_vpcolvector) {
  for (bool weighting : {false, true})
    for (auto type : {vpServo::CURRENT, vpServo::DESIRED, vpServo::MEAN})
      for (bool smooth : {false, true})
        for (bool continuous : {false, true}) {
          BOOST_TEST_CONTEXT("weighting " << weighting << ", type " << type << ", smooth start " << smooth
                                          << ", continuous inverse " << continuous) {
            Scene scene;
            wvs::visp::Servo task;
            task.setInteractionMatrixType(type);
            task.setLambda(4, 0.4, 30);
            if (weighting) task.setWeighting(vpCameraParameters(800, 800, 320, 240), 640, 480, wvs::BellShape{4, 4});
            task.setContinuousInverse(continuous && weighting);
            for (size_t i = 0; i < scene.s.size(); ++i) task.addFeature(scene.s[i], scene.s_star[i]);
            task.setVisible(4, false);
            auto call = [&] { return smooth ? task.computeControlLaw(0.04) : task.computeControlLaw(); };
            call();  // builds the law and its workspace
            scene.track(vpHomogeneousMatrix(0.02, -0.01, 0.78, 0.04, 0.01, 0.08), scene.s);
            double vx = 0.0;
            // ViSP's vpColVector(6): one realloc for its 6 doubles, one for its row pointer.
            BOOST_TEST(allocations_of([&] { vx = call()[0]; }) == 2);
            BOOST_TEST(std::isfinite(vx));
            // The point comes back: still nothing more (the visibility is a mask, not a rebuild).
            task.setVisible(4, true);
            BOOST_TEST(allocations_of([&] { vx = call()[0]; }) == 2);
          }
        }
}

BOOST_AUTO_TEST_CASE(the_allocation_count_can_fail) {
  // Negative controls: a change of configuration rebuilds the law (allocations), and the Eigen
  // guard throws on an Eigen allocation.
  Scene scene;
  wvs::visp::Servo task;
  task.setLambda(0.5);
  for (size_t i = 0; i < scene.s.size(); ++i) task.addFeature(scene.s[i], scene.s_star[i]);
  task.computeControlLaw();
  task.setLambda(0.6);
  allocations = 0;
  counting = true;
  task.computeControlLaw();
  counting = false;
  BOOST_TEST(allocations > 2);
  Eigen::internal::set_is_malloc_allowed(false);
  BOOST_CHECK_THROW(Eigen::VectorXd(100).setZero(), std::logic_error);
  Eigen::internal::set_is_malloc_allowed(true);
}
