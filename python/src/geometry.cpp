// The camera (camera.hpp), rigid motions (pose.hpp), the weights of Section III-A and their
// derivatives (weight.hpp) and the point interaction matrix (interaction.hpp).
#include "bindings.hpp"
#include "wvs/camera.hpp"
#include "wvs/check.hpp"
#include "wvs/interaction.hpp"
#include "wvs/pose.hpp"
#include "wvs/weight.hpp"

namespace wvs::python {
namespace {

bool is_scalar(py::handle x) { return py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x); }

// gamma and d gamma / dx of wvs::bell, elementwise over an array (or one number).
py::object bell_values(py::handle x, double x_min, double x_max, const BellShape& shape) {
  shape.validate();
  if (is_scalar(x)) {
    const BellValue b = bell(x.cast<double>(), x_min, x_max, shape);
    return py::make_tuple(b.value, b.derivative);
  }
  const DoubleArray xs = DoubleArray::ensure(x);
  if (!xs) throw InvalidInput("x", "a number or an array of numbers", py::repr(x).cast<std::string>());
  py::array_t<double> value(std::vector<py::ssize_t>(xs.shape(), xs.shape() + xs.ndim()));
  py::array_t<double> derivative(std::vector<py::ssize_t>(xs.shape(), xs.shape() + xs.ndim()));
  const double* in = xs.data();
  double* v = value.mutable_data();
  double* d = derivative.mutable_data();
  for (py::ssize_t k = 0; k < xs.size(); ++k) {
    const BellValue b = bell(in[k], x_min, x_max, shape);
    v[k] = b.value;
    d[k] = b.derivative;
  }
  return py::make_tuple(value, derivative);
}

// gamma_uv and its gradient for each row of an (n, 2) array of pixels.
py::tuple point_weights(const DoubleArray& pixels, const ImageBounds& bounds, const BellShape& shape) {
  shape.validate();
  bounds.validate();
  const auto p = points_view<2>(pixels, "pixels");
  py::array_t<double> weights(p.cols());
  py::array_t<double> gradients({p.cols(), Eigen::Index{2}});
  auto w = weights.mutable_unchecked<1>();
  auto g = gradients.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    Eigen::Vector2d J_gamma_p;
    w(i) = point_weight(p.col(i), bounds, shape, J_gamma_p);
    g(i, 0) = J_gamma_p.x();
    g(i, 1) = J_gamma_p.y();
  }
  return py::make_tuple(weights, gradients);
}

}  // namespace

void bind_geometry(py::module_& m) {
  OptionsBinder<BellShape>(m, "BellShape",
                           "Shape n, m of the bell weight of Section III-A:\n"
                           "gamma(x) = exp(-(x - x_med)^(2n) / ((x - x_min)^m (x_max - x)^m)). Defaults n = m = 4,\n"
                           "the integer pair meeting Eq. (2) for the paper's alpha = 0.1, beta = 0.2.\n"
                           "BellShape(n, m) positional, or keywords.")
      .field("n", &BellShape::n, "exponent of the distance to the centre (> 0)")
      .field("m", &BellShape::m, "exponent of the distance to the borders (> 0)")
      .finish()
      .def(py::init([](double n_, double m_) { return BellShape{n_, m_}; }), py::arg("n"), py::arg("m"),
           "BellShape(n, m), positional as in the paper's gamma(x; n, m).")
      .def("validate", &BellShape::validate, "Raises wvs.InvalidInput naming n or m if not finite and positive.");

  OptionsBinder<Intrinsics>(m, "Intrinsics",
                            "Pinhole intrinsics K = [fx s u0; 0 fy v0; 0 0 1], pixels. NaN until given: "
                            "no default camera.")
      .field("fx", &Intrinsics::fx, "focal length along u (pixels, > 0)")
      .field("fy", &Intrinsics::fy, "focal length along v (pixels, > 0)")
      .field("skew", &Intrinsics::skew, "skew s (pixels)")
      .field("u0", &Intrinsics::u0, "principal point u (pixels)")
      .field("v0", &Intrinsics::v0, "principal point v (pixels)")
      .finish()
      .def("validate", &Intrinsics::validate, "Raises wvs.InvalidInput naming the bad field.")
      .def("K", &Intrinsics::K, "K as a 3 x 3 array.")
      .def("K_inverse", &Intrinsics::K_inverse, "K^-1 as a 3 x 3 array.")
      .def_static("from_matrix", &Intrinsics::from_matrix, py::arg("K"),
                  "From a 3 x 3 K; raises wvs.InvalidInput if K is not upper triangular with K[2, 2] = 1, "
                  "or not invertible.");

  OptionsBinder<ImageBounds>(m, "ImageBounds",
                             "The image rectangle in pixels; a point is measured strictly inside it.")
      .field("u_min", &ImageBounds::u_min, "pixels")
      .field("u_max", &ImageBounds::u_max, "pixels, > u_min")
      .field("v_min", &ImageBounds::v_min, "pixels")
      .field("v_max", &ImageBounds::v_max, "pixels, > v_min")
      .finish()
      .def("validate", &ImageBounds::validate, "Raises wvs.InvalidInput naming the bad field.")
      .def("contains", [](const ImageBounds& b, const Eigen::Vector2d& p) { return b.contains(p); }, py::arg("p"),
           "True if the pixel (u, v) is strictly inside.");

  OptionsBinder<Camera>(m, "Camera",
                        "A pinhole camera: intrinsics and image bounds. No default camera: a Camera() not "
                        "given both fails validate(), and every law refuses it.")
      .field("intrinsics", &Camera::intrinsics, "wvs.Intrinsics")
      .field("bounds", &Camera::bounds, "wvs.ImageBounds")
      .finish()
      .def_static(
          "from_matrix",
          [](const Eigen::Matrix3d& K, double width, double height) {
            Camera camera{Intrinsics::from_matrix(K), ImageBounds{0.0, width, 0.0, height}};
            camera.validate();
            return camera;
          },
          py::arg("K"), py::arg("width"), py::arg("height"),
          "The camera of a `wvs step` request: K (3 x 3) and the image [0, width] x [0, height].")
      .def_static("centred", &Camera::centred, py::arg("fx"), py::arg("fy"), py::arg("width"), py::arg("height"),
                  "No skew, the principal point at the image centre, the image [0, width] x [0, height] "
                  "(pixels).")
      .def("validate", &Camera::validate, "Raises wvs.InvalidInput naming the bad field.")
      .def(
          "project", [](const Camera& c, const Eigen::Vector3d& c_P) { return Eigen::Vector2d(c.project(c_P)); },
          py::arg("c_P"), "Pixel (u, v) of a point given in the camera frame (metres), z > 0.")
      .def(
          "sees", [](const Camera& c, const Eigen::Vector3d& c_P) { return c.sees(c_P); }, py::arg("c_P"),
          "True if the point is in front of the camera and projects strictly inside the image.");

  py::class_<Pose>(m, "Pose",
                   "A rigid motion aMb = (R, t): a_P = R b_P + t (ViSP's naming: cMo is the pose of o in c).")
      .def(py::init([](const Eigen::Matrix3d& R, const Eigen::Vector3d& t) { return Pose{R, t}; }),
           py::arg("R") = Eigen::Matrix3d::Identity(), py::arg("t") = Eigen::Vector3d::Zero())
      .def_readwrite("R", &Pose::R, "rotation, 3 x 3")
      .def_readwrite("t", &Pose::t, "translation, metres")
      .def_static("from_translation_rotation_vector", &Pose::from_translation_rotation_vector, py::arg("t"),
                  py::arg("theta_u"), "From a translation (m) and a rotation vector theta*u (rad), as vpPoseVector.")
      .def("inverse", &Pose::inverse)
      .def("rotation_vector", &Pose::rotation_vector, "theta*u of R, theta in [0, pi].")
      .def("__mul__", [](const Pose& a, const Pose& b) { return a * b; })
      .def("transform", [](const Pose& a, const Eigen::Vector3d& p) { return Eigen::Vector3d(a * p); }, py::arg("p"),
           "a_P = R b_P + t.")
      .def("__repr__", [](const Pose& p) {
        return "Pose(t=" + py::repr(py::cast(Eigen::Vector3d(p.t))).cast<std::string>() + ", theta_u=" +
               py::repr(py::cast(Eigen::Vector3d(p.rotation_vector()))).cast<std::string>() + ")";
      });
  m.def("exp_se3", [](const Vector6d& xi) { return exp_se3(xi); }, py::arg("xi"),
        "Exponential map of se(3): the displacement of the constant twist (v, w) over unit time.");
  m.def("log_se3", &log_se3, py::arg("aMb"), "Inverse of exp_se3 (rotation angle below pi).");
  m.def("integrate_camera_twist",
        [](const Pose& cMo, const Vector6d& v_c, double dt) { return integrate_camera_twist(cMo, v_c, dt); },
        py::arg("cMo"), py::arg("v_c"), py::arg("dt"),
        "cMo after the camera-frame twist v_c (m/s, rad/s) held for dt seconds (vpExponentialMap::direct).");

  m.def("bell", &bell_values, py::arg("x"), py::arg("x_min"), py::arg("x_max"), py::arg("shape") = BellShape{},
        "The weight gamma(x) of Section III-A and its derivative d gamma / dx over (x_min, x_max):\n"
        "(value, derivative), numbers for a number, arrays of x's shape for an array. 0 outside.");
  m.def("point_weights", &point_weights, py::arg("pixels"), py::arg("bounds"), py::arg("shape") = BellShape{},
        "gamma_uv = gamma(u) gamma(v) of each row of an (n, 2) array of pixels and its gradient with\n"
        "respect to (u, v): (weights (n,), gradients (n, 2)).");
  m.def(
      "redistribute_weights",
      [](const DoubleArray& gamma_uv) {
        const auto w = vector_view(gamma_uv, "gamma_uv");
        Eigen::VectorXd gamma(w.size());
        redistribute_weights(w, gamma);
        return to_numpy(gamma);
      },
      py::arg("gamma_uv"),
      "Eq. (10): gamma_i = sqrt(n / sum_j gamma_uv_j^2) gamma_uv_i, so that sum gamma_i^2 = n.\n"
      "Raises wvs.InsufficientFeatures if every weight is zero.");
  m.def(
      "point_interaction_matrix",
      [](double x, double y, double Z) {
        detail::require_positive("Z", Z);
        return Matrix26d(point_interaction_matrix(x, y, Z));
      },
      py::arg("x"), py::arg("y"), py::arg("Z"),
      "L_m (2 x 6) of a point in normalized coordinates (x, y) at depth Z > 0 (Chaumette & Hutchinson 2006).");
}

}  // namespace wvs::python
