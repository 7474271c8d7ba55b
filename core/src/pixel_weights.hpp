#pragma once
// Implementation detail of core/src (not installed): the weights of Section III-A read from the
// pixels as a measurement holds them, for the image-based law's vectorised path.

#include <Eigen/Core>

#include "wvs/camera.hpp"
#include "wvs/point_kernel.hpp"
#include "wvs/weight.hpp"

namespace wvs::detail {

/// point_weights (weight.hpp) of the points (pixels(0, i), pixels(1, i)), bit for bit, for
/// every shape. For integer exponents the lanes read the 2 x n pixels in place (lanes::load_pairs)
/// instead of from two contiguous copies; `u` and `v` (of gamma's size) are scratch for the
/// others, which copy the rows there and call point_weights.
void point_weights_of_pixels(const Eigen::Matrix2Xd& pixels, const ImageBounds& bounds, const BellShape& shape,
                             Eigen::Ref<Eigen::VectorXd> gamma, PointKernel kernel, Eigen::Ref<Eigen::VectorXd> u,
                             Eigen::Ref<Eigen::VectorXd> v);

}  // namespace wvs::detail
