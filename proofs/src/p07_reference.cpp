// Proposition 7: Eq. (16)-(17), q_i = q_i* at the reference pose for any K, K*, with weights.
#include <Eigen/Cholesky>
#include <algorithm>
#include <random>

#include "common.hpp"
#include "propositions.hpp"
#include "wvs/invariant_law.hpp"
#include "wvs/invariant_space.hpp"
#include "wvs/weight.hpp"

namespace wvs::proofs {
namespace {

// The weights gamma_uv of pixels in the image bounds, redistributed (Eq. 10).
Eigen::VectorXd weights_of(const Eigen::Matrix2Xd& pixels, const ImageBounds& bounds, const BellShape& shape) {
  Eigen::VectorXd gamma_uv(pixels.cols()), gamma(pixels.cols());
  for (Eigen::Index i = 0; i < pixels.cols(); ++i) gamma_uv(i) = point_weight(pixels.col(i), bounds, shape);
  redistribute_weights(gamma_uv, gamma);
  return gamma;
}

// q_i = T^-1 p_i of the space of `pixels` with weights `gamma`, with the upper or the lower factor.
Eigen::Matrix3Xd invariant(const Eigen::Matrix2Xd& pixels, const Eigen::VectorXd& gamma, bool upper) {
  const InvariantSpace space = make_invariant_space(pixels, gamma);
  const Eigen::Matrix3d T = upper ? space.T : Eigen::Matrix3d(space.S.llt().matrixL());
  const Eigen::Matrix3d T_inverse = T.inverse();
  Eigen::Matrix3Xd q(3, pixels.cols());
  for (Eigen::Index i = 0; i < pixels.cols(); ++i) q.col(i) = T_inverse * Eigen::Vector3d(pixels(0, i), pixels(1, i), 1.0);
  return q;
}

}  // namespace

Proposition invariant_points_agree_at_the_reference(ReferenceSpace variant) {
  Proposition p;
  p.title = variant == ReferenceSpace::kSameWeights  ? "q = q* at the reference, any K, K*"
            : variant == ReferenceSpace::kOwnWeights ? "q = q* at the reference (each image its OWN weights)"
                                                     : "q = q* at the reference (LOWER factor)";
  p.equation = "Eq. (16)-(17)";
  p.claim = "since the weights in (16) and (17) are the same, if xi = xi* then q_i = q_i* for all i, even if the "
            "intrinsic parameters change";
  p.method = "closed form + random K, K*, scenes and weights; and wvs::InvariantLaw at the reference with a zoomed camera";
  p.measure = "max |q_i - q_i*| (and max |s - s*|, |v_c| of the law)";
  p.comparison = Comparison::kAtMost;
  p.bound = 1e-9;  // q = O(1); cond(S) up to ~1e6 with weights near 0.01, times eps
  std::mt19937 rng(17);
  const BellShape shape{4.0, 4.0};
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  double worst = 0.0;
  int trials = 0;
  while (trials < 300) {
    const int n = 4 + trials % 9;
    const Intrinsics K = random_intrinsics(rng), K_star = random_intrinsics(rng);
    // Points well inside both images (weights >= ~0.01, so that S is well conditioned; the claim
    // does not need it), drawn one by one.
    const ImageBounds central{75.0, 425.0, 75.0, 425.0};
    std::uniform_real_distribution<double> xy(-0.3, 0.3);
    Eigen::Matrix2Xd m(2, n), pixels(2, n), pixels_star(2, n);
    for (int i = 0; i < n; ++i) {
      do {
        m.col(i) = Eigen::Vector2d(xy(rng), xy(rng));
        pixels.col(i) = K.pixel(m.col(i));
        pixels_star.col(i) = K_star.pixel(m.col(i));
      } while (!central.contains(pixels.col(i)) || !central.contains(pixels_star.col(i)));
    }
    // The paper: the weights of the current image, used for both spaces.
    const Eigen::VectorXd gamma = weights_of(pixels, camera.bounds, shape);
    const Eigen::VectorXd gamma_star =
        variant == ReferenceSpace::kOwnWeights ? weights_of(pixels_star, camera.bounds, shape) : gamma;
    const bool upper = variant != ReferenceSpace::kLowerFactor;
    const Eigen::Matrix3Xd q = invariant(pixels, gamma, upper), q_star = invariant(pixels_star, gamma_star, upper);
    worst = std::max(worst, (q - q_star).cwiseAbs().maxCoeff());
    ++trials;
  }
  // The law itself, at the reference pose of an eight-point object, with a camera that has zoomed.
  double law_error = 0.0, law_speed = 0.0;
  if (variant == ReferenceSpace::kSameWeights) {
    Eigen::Matrix3Xd c_P = random_points(rng, 8);
    c_P.topRows<2>() *= 0.4;  // within +-0.12 m at 0.7..1.5 m: inside both images
    Camera reference_camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
    reference_camera.intrinsics = {500.0, 500.0, 0.0, 250.0, 250.0};
    Camera zoomed = Camera::centred(500.0, 500.0, 500.0, 500.0);  // the bounds; K below
    zoomed.intrinsics = {800.0, 780.0, 5.0, 240.0, 262.0};
    ReferenceFeatures reference;
    reference.camera = reference_camera;
    reference.pixels.resize(2, 8);
    reference.depths = c_P.row(2).transpose();
    FeatureMeasurement measurement = FeatureMeasurement::of_size(8);
    for (int i = 0; i < 8; ++i) {
      reference.pixels.col(i) = reference_camera.project(c_P.col(i));
      measurement.pixels.col(i) = zoomed.project(c_P.col(i));
      measurement.measured(i) = zoomed.sees(c_P.col(i));
      measurement.depths(i) = c_P(2, i);
    }
    InvariantLawOptions options;
    options.shape = shape;
    const InvariantLaw law(options, reference);
    InvariantLaw::Workspace ws = law.make_workspace();
    const LawOutput& out = law.compute(zoomed, measurement, ws);
    law_error = out.feature_error.cwiseAbs().maxCoeff();
    law_speed = out.v_c.cwiseAbs().maxCoeff();
    worst = std::max({worst, law_error, law_speed});
  }
  p.worst = worst;
  p.inputs = std::to_string(trials) + " random pairs K, K* (f 300..1500 px, skew, principal point), 4..12 points in "
             "[75, 425]^2 px of both 500 x 500 images, bell n = m = 4 weights of the current image (Eq. 10)";
  if (variant == ReferenceSpace::kSameWeights) {
    p.notes.push_back("Reason: p_i = K m_i and p_i* = K* m_i at xi = xi*; with the same gamma_i, T_p = K T_m and "
                      "T_p* = K* T_m (Eq. 15, same S_m), so q_i = T_m^-1 m_i = q_i*.");
    p.notes.push_back("wvs::InvariantLaw at the reference (8 points, K* f = 500 px, current f = 800/780 px with skew and "
                      "a shifted principal point): max |s - s*| = " + fmt(law_error) + ", max |v_c| = " + fmt(law_speed) + ".");
  }
  return p;
}

}  // namespace wvs::proofs
