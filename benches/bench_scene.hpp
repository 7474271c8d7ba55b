#pragma once
/// @file bench_scene.hpp
/// The inputs every benchmark of a law shares: n points of a non-planar object spread over the
/// image of the current camera (one point in four within 8-18 pixels of a border, where the weight
/// of Section III-A is small but positive), all measured, with their true depths, and the reference
/// image of the same points taken 6 cm further back, slightly turned and shifted. Deterministic
/// (Halton sequences), so wvs and ViSP time the very same numbers. C++17 (the ViSP file includes it).

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>

#include "wvs/camera.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/pose.hpp"

namespace wvs::bench {

/// The numbers of points every law is timed at.
inline constexpr int kSizes[] = {4, 16, 64, 256, 1024};

/// Element i (i >= 1) of the van der Corput sequence in base b, in [0, 1).
inline double halton(int i, int base) {
  double f = 1.0, r = 0.0;
  for (int k = i; k > 0; k /= base) {
    f /= base;
    r += f * (k % base);
  }
  return r;
}

struct Scene {
  Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);  ///< the paper's camera: fx = fy = 500, 500 x 500 pixels
  Eigen::Matrix3Xd c_P;             ///< the points in the current camera frame, metres
  ReferenceFeatures reference;      ///< the same points seen from cdMc
  FeatureMeasurement measurement;   ///< every point measured, true depths
};

/// @throws std::logic_error if a point falls outside either image (a bug in the layout below).
inline Scene make_scene(int n) {
  Scene scene;
  scene.c_P.resize(3, n);
  const Intrinsics& K = scene.camera.intrinsics;
  for (int i = 0; i < n; ++i) {
    const double a = halton(i + 1, 2), b = halton(i + 1, 3), c = halton(i + 1, 5);
    Eigen::Vector2d p;
    if (i % 4 == 3) {
      // Near one of the four borders, 8 to 18 pixels from it.
      const double d = 8.0 + 10.0 * c, along = 40.0 + 420.0 * a;
      switch ((i / 4) % 4) {
        case 0: p = {d, along}; break;
        case 1: p = {500.0 - d, along}; break;
        case 2: p = {along, d}; break;
        default: p = {along, 500.0 - d}; break;
      }
    } else {
      p = {40.0 + 420.0 * a, 40.0 + 420.0 * b};
    }
    // Depths 0.85 to 1.25 m, on no plane.
    const double Z = 0.85 + 0.3 * c + 0.1 * std::sin(7.0 * a + 3.0 * b);
    const Eigen::Vector2d m = K.normalized(p);
    scene.c_P.col(i) = Eigen::Vector3d(m.x() * Z, m.y() * Z, Z);
  }
  // The reference camera: 6 cm behind the current one, turned and shifted a little.
  const Pose cdMc =
      Pose::from_translation_rotation_vector(Eigen::Vector3d(0.004, -0.003, 0.06), Eigen::Vector3d(0.004, -0.003, 0.008));
  scene.reference.camera = scene.camera;
  scene.reference.pixels.resize(2, n);
  scene.reference.depths.resize(n);
  scene.measurement = FeatureMeasurement::of_size(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d cd_P = cdMc * scene.c_P.col(i);
    if (!scene.camera.sees(cd_P) || !scene.camera.sees(scene.c_P.col(i)))
      throw std::logic_error("bench scene: point " + std::to_string(i) + " is outside an image");
    scene.reference.pixels.col(i) = scene.camera.project(cd_P);
    scene.reference.depths(i) = cd_P.z();
    scene.measurement.pixels.col(i) = scene.camera.project(scene.c_P.col(i));
    scene.measurement.depths(i) = scene.c_P(2, i);
    scene.measurement.measured(i) = true;
  }
  return scene;
}

}  // namespace wvs::bench
