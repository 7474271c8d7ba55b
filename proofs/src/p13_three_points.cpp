// Proposition 13: with only three points carrying weight, W L is square (6 x 6) and the weights
// cancel out of (W L)^+ W: the weighting has no effect until a weight reaches zero.
#include <algorithm>
#include <cmath>
#include <random>

#include "common.hpp"
#include "propositions.hpp"
#include "wvs/image_based_law.hpp"

namespace wvs::proofs {
namespace {
// Below this the weighted rows are numerically lost: the solver works on the normal equations
// (A^T A), whose condition is cond(W L)^2, and it treats singular values below 1e-9 of the largest
// as zero. Mathematically the claim holds down to any positive weight.
constexpr double kSmallestWeight = 1e-3;
}  // namespace

Proposition three_points_weighting_has_no_effect(int points) {
  Proposition p;
  p.title = points == 3 ? "Three weighted points: the weights do nothing" : "FOUR weighted points: the weights do nothing";
  p.equation = "Eq. (9), Sec. III-B";
  p.claim = "the continuity argument needs the weighted points to give rank 6 with room to spare: with three points "
            "W L is 6 x 6, (W L)^-1 W = L^-1, and the law does not change with the weights until one reaches zero";
  p.method = "closed form + random configurations: the weighted and the unweighted image-based laws (C recomputed, "
             "L-hat current) on the same measurement, as a point approaches the border";
  p.measure = "max ||v_weighted - v_unweighted|| / ||v_unweighted||";
  p.comparison = Comparison::kAtMost;
  // The solver works on the normal equations: error ~ cond(W L)^2 eps, with weights down to 1e-3
  // and cond(L) ~ 1e2 here, (1e5)^2 eps = 1e-6.
  p.bound = 1e-6;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> pix(60.0, 440.0), z(0.6, 1.6), t(0.0, 1.0);
  Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  camera.intrinsics = {500.0, 500.0, 0.0, 250.0, 250.0};
  double worst = 0.0, smallest_weight = 1.0;
  int configurations = 0;
  for (int trial = 0; trial < 100; ++trial) {
    ReferenceFeatures reference;
    reference.camera = camera;
    reference.pixels.resize(2, points);
    reference.depths.resize(points);
    for (int i = 0; i < points; ++i) {
      reference.pixels.col(i) = Eigen::Vector2d(pix(rng), pix(rng));
      reference.depths(i) = z(rng);
    }
    ImageBasedLawOptions weighted, unweighted;
    weighted.shape = {4.0, 4.0};
    unweighted.weighting = false;
    const ImageBasedLaw law_w(weighted, reference), law_u(unweighted, reference);
    auto ws_w = law_w.make_workspace();
    auto ws_u = law_u.make_workspace();
    FeatureMeasurement measurement = FeatureMeasurement::of_size(points);
    // The current image: the reference moved, and point 0 sliding towards the right border.
    const Eigen::Vector2d shift(pix(rng) - 250.0, pix(rng) - 250.0);
    for (int step = 0; step <= 20; ++step) {
      for (int i = 0; i < points; ++i) {
        measurement.pixels.col(i) = reference.pixels.col(i) + 0.1 * shift;
        measurement.measured(i) = true;
        measurement.depths(i) = reference.depths(i) * (1.0 + 0.1 * t(rng));
      }
      // Point 0 from the centre to 1e-3 px from the border.
      measurement.pixels(0, 0) = 500.0 - 250.0 * std::pow(10.0, -0.27 * step);
      const LawOutput& out_w = law_w.compute(camera, measurement, ws_w);
      const double weight = out_w.weights.minCoeff();
      if (weight < kSmallestWeight) break;  // see kSmallestWeight
      smallest_weight = std::min(smallest_weight, weight);
      const Vector6d v_w = out_w.v_c;
      const Vector6d v_u = law_u.compute(camera, measurement, ws_u).v_c;
      worst = std::max(worst, (v_w - v_u).norm() / v_u.norm());
      ++configurations;
    }
  }
  p.worst = worst;
  p.inputs = std::to_string(configurations) + " configurations of " + std::to_string(points) +
             " points (100 random references, point 0 sliding to the border), 500 x 500 px, bell n = m = 4";
  p.notes.push_back("Smallest positive weight reached: " + fmt(smallest_weight) + " (the slide stops below " +
                    fmt(kSmallestWeight) + ": the solver works on the normal equations, cond(W L)^2, and treats "
                    "singular values below 1e-9 of the largest as zero, so numerically a weight 'reaches zero' earlier "
                    "than exactly 0).");
  if (points == 3)
    p.notes.push_back("Reason: A = W L is 6 x 6 and invertible while every weight is positive, so v = A^-1 W (-lambda "
                      "(s - s*)) = -lambda L^-1 (s - s*) whatever W. At a zero weight the law drops to two points (rank "
                      "4): the jump is all at once. The invariant law needs six weighted points (L_q has rank <= 2n - 5).");
  return p;
}

}  // namespace wvs::proofs
