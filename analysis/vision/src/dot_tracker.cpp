#include "wvs/vision/dot_tracker.hpp"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpImageTools.h>
#include <visp3/io/vpImageIo.h>
#include <visp3/robot/vpImageSimulator.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <string>

#include "wvs/check.hpp"

namespace wvs {
namespace {

using detail::kNaN;
/// Texels a side of a disc's texture: the disc (radius 3/8 of the side) is rendered at a few
/// to a few tens of pixels, so 128 texels keep the texture finer than the image.
constexpr int kTextureSide = 128;
/// The disc's radius over the patch's half side (the disc spans 3/4 of its white patch).
constexpr double kDiscFraction = 0.75;
/// Grey levels at or below this are the dot's (mid-grey between the black disc and the white page).
constexpr unsigned kDotGreyMax = 127;
/// A tracked dot may move this many pixels more than its own diameter between two images.
constexpr double kJumpSlack = 4.0;
/// Re-acquisition: the prediction must be this many pixels more than the dot's diameter inside the image.
constexpr double kReacquireMargin = 2.0;
/// Image noise: a seeded table of this many Gaussian draws (a power of two); each image adds the
/// window of it that starts at a random offset. A draw per pixel and image costs 12 ms a frame at
/// 640 x 480; the table keeps the noise under 0.5 ms, and a window shifts by a random offset, so
/// that two images share no pattern at the same pixels.
constexpr std::size_t kNoiseTable = std::size_t{1} << 20;

// A black disc on white, anti-aliased over one texel (coverage of the edge texel by a linear ramp).
vpImage<unsigned char> disc_texture() {
  vpImage<unsigned char> texture(kTextureSide, kTextureSide, 255);
  const double centre = 0.5 * (kTextureSide - 1);
  const double radius = kDiscFraction * 0.5 * kTextureSide;
  for (int i = 0; i < kTextureSide; ++i)
    for (int j = 0; j < kTextureSide; ++j) {
      const double d = std::hypot(i - centre, j - centre);
      const double white = std::clamp(d - radius + 0.5, 0.0, 1.0);
      texture[i][j] = static_cast<unsigned char>(std::lround(255.0 * white));
    }
  return texture;
}

vpHomogeneousMatrix to_visp(const Pose& cMo) {
  vpHomogeneousMatrix M;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) M[r][c] = cMo.R(r, c);
    M[r][3] = cMo.t(r);
  }
  return M;
}

vpColVector corner(const Eigen::Vector3d& X) {
  vpColVector v(3);
  for (unsigned k = 0; k < 3; ++k) v[k] = X(k);
  return v;
}

struct DotState {
  vpDot2 dot;
  bool live = false;  // tracked in the last image; false: lost (or never found)
  double diameter = 0.0;  // px, max(width, height) when last tracked
  Eigen::Vector2d last = Eigen::Vector2d::Constant(kNaN);
};

}  // namespace

struct RenderedDotTracker::Impl {
  VisionModel model;
  Eigen::Matrix3Xd o_points;
  Eigen::Matrix2Xd reference_pixels;
  int width = 0, height = 0;
  bool collect = false;
  vpImage<unsigned char> image;
  std::vector<vpImageSimulator> patches;
  std::vector<DotState> dots;
  std::vector<int> order;  // patches, farthest first
  VisionFrame frame;
  VisionSummary summary;
  double sum_sq_inside = 0.0, sum_sq_border = 0.0;
  bool first = true;
  std::mt19937 rng;
  std::vector<short> noise;  // round(sigma z), z ~ N(0, 1), kNoiseTable of them

  void render(const Camera& camera, const Pose& cMo);
  void track(const Camera& camera, const Pose& cMo);
  bool touches_border(const vpDot2& dot) const;
  std::optional<Eigen::Vector2d> predict(int i) const;
  bool reacquire(int i);
  void account(int i, TrackStatus previous);
};

RenderedDotTracker::RenderedDotTracker(const VisionModel& model, const Eigen::Matrix3Xd& o_points, const Pose& cdMo,
                                       const Camera& reference_camera, bool collect_samples)
    : impl_(std::make_unique<Impl>()) {
  model.validate();
  const Eigen::Vector2i size = VisionModel::image_size(reference_camera);
  Impl& s = *impl_;
  s.model = model;
  s.o_points = o_points;
  s.width = size.x();
  s.height = size.y();
  s.collect = collect_samples;
  // One row and one column more than the camera's image: vpImageSimulator::getImage never paints the
  // last row and column of the image it is given (its region of interest stops one pixel short),
  // which would leave a white frame where a dot should touch the border. The extra row and column stay
  // white, so the trackers see the camera's image; save_frame writes that image alone.
  s.image.resize(static_cast<unsigned>(s.height + 1), static_cast<unsigned>(s.width + 1), 255);
  s.rng.seed(model.seed);
  if (model.image_noise > 0.0) {
    std::normal_distribution<double> normal(0.0, model.image_noise);
    s.noise.resize(kNoiseTable);
    for (short& x : s.noise) x = static_cast<short>(std::clamp(std::lround(normal(s.rng)), -255L, 255L));
  }
  const int n = static_cast<int>(o_points.cols());
  const vpImage<unsigned char> texture = disc_texture();
  // The reference camera's centre and x axis in the object frame.
  const Pose oMcd = cdMo.inverse();
  const Eigen::Vector3d o_C = oMcd.t;
  const Eigen::Vector3d o_x = oMcd.R.col(0);
  const double half = model.dot_radius / kDiscFraction;
  s.reference_pixels.resize(2, n);
  s.patches.resize(static_cast<std::size_t>(n), vpImageSimulator(vpImageSimulator::GRAY_SCALED));
  s.dots.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d o_P = o_points.col(i);
    const Eigen::Vector3d cd_P = cdMo * o_P;
    s.reference_pixels.col(i) = reference_camera.project(cd_P);
    // Until it is first tracked, a dot's diameter is the reference one, 2 f r / Z*.
    s.dots[static_cast<std::size_t>(i)].diameter = 2.0 * reference_camera.intrinsics.fx * model.dot_radius / cd_P.z();
    // The patch faces the reference camera: normal towards its centre, first axis its x axis.
    const Eigen::Vector3d normal = (o_C - o_P).normalized();
    Eigen::Vector3d e1 = o_x - o_x.dot(normal) * normal;
    if (e1.norm() < 1e-6) e1 = normal.unitOrthogonal();
    e1.normalize();
    const Eigen::Vector3d e2 = e1.cross(normal);  // the image's v direction at the reference
    // ViSP's order: top left, top right, bottom right, bottom left of the texture.
    vpColVector X[4] = {corner(o_P - half * e1 - half * e2), corner(o_P + half * e1 - half * e2),
                        corner(o_P + half * e1 + half * e2), corner(o_P - half * e1 + half * e2)};
    vpImageSimulator& patch = s.patches[static_cast<std::size_t>(i)];
    patch.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    patch.init(texture, X);
  }
  s.order.resize(static_cast<std::size_t>(n));
  s.frame.true_pixels = Eigen::Matrix2Xd::Constant(2, n, kNaN);
  s.frame.measured_pixels = Eigen::Matrix2Xd::Constant(2, n, kNaN);
  s.frame.status.assign(static_cast<std::size_t>(n), TrackStatus::kLost);
  s.frame.border_distance = Eigen::VectorXd::Constant(n, kNaN);
}

RenderedDotTracker::~RenderedDotTracker() = default;

void RenderedDotTracker::Impl::render(const Camera& camera, const Pose& cMo) {
  std::fill(image.bitmap, image.bitmap + image.getSize(), static_cast<unsigned char>(255));
  const Intrinsics& K = camera.intrinsics;
  const vpCameraParameters cam(K.fx, K.fy, K.u0, K.v0);
  const vpHomogeneousMatrix cMo_visp = to_visp(cMo);
  const int n = static_cast<int>(o_points.cols());
  Eigen::VectorXd depth(n);
  for (int i = 0; i < n; ++i) depth(i) = (cMo * Eigen::Vector3d(o_points.col(i))).z();
  std::iota(order.begin(), order.end(), 0);
  // Painter's order: a nearer patch is drawn over a farther one.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth(a) > depth(b); });
  for (int i : order) {
    if (!(depth(i) > 0.0)) continue;
    vpImageSimulator& patch = patches[static_cast<std::size_t>(i)];
    patch.setCameraPosition(cMo_visp);
    patch.getImage(image, cam);
  }
  if (!noise.empty()) {
    const std::size_t offset = std::uniform_int_distribution<std::size_t>(0, kNoiseTable - 1)(rng);
    unsigned char* p = image.bitmap;
    for (std::size_t k = 0; k < image.getSize(); ++k)
      p[k] = static_cast<unsigned char>(std::clamp(p[k] + noise[(offset + k) & (kNoiseTable - 1)], 0, 255));
  }
}

bool RenderedDotTracker::Impl::touches_border(const vpDot2& dot) const {
  const vpRect box = dot.getBBox();
  return box.getLeft() <= 0.0 || box.getTop() <= 0.0 || box.getRight() >= width - 1.0 || box.getBottom() >= height - 1.0;
}

// The lost point's position from the map of reference pixels to the current centroids of the
// points tracked fully inside: affine in least squares from three of them or more, a similarity
// (scale, rotation, translation) from two; none from fewer.
std::optional<Eigen::Vector2d> RenderedDotTracker::Impl::predict(int i) const {
  std::vector<int> anchors;
  for (int k = 0; k < static_cast<int>(dots.size()); ++k)
    if (frame.status[static_cast<std::size_t>(k)] == TrackStatus::kTracked ||
        frame.status[static_cast<std::size_t>(k)] == TrackStatus::kReacquired)
      anchors.push_back(k);
  if (anchors.size() < 2) return std::nullopt;
  Eigen::Vector2d p;
  if (anchors.size() == 2) {
    // As complex numbers: w = a z + b through the two anchors.
    using C = std::complex<double>;
    const auto z = [&](int k) { return C(reference_pixels(0, k), reference_pixels(1, k)); };
    const auto w = [&](int k) { return C(frame.measured_pixels(0, k), frame.measured_pixels(1, k)); };
    const C a = (w(anchors[0]) - w(anchors[1])) / (z(anchors[0]) - z(anchors[1]));
    const C q = a * (z(i) - z(anchors[0])) + w(anchors[0]);
    p = Eigen::Vector2d(q.real(), q.imag());
  } else {
    Eigen::MatrixXd A(anchors.size(), 3);
    Eigen::MatrixXd B(anchors.size(), 2);
    for (std::size_t r = 0; r < anchors.size(); ++r) {
      A.row(static_cast<Eigen::Index>(r)) << reference_pixels(0, anchors[r]), reference_pixels(1, anchors[r]), 1.0;
      B.row(static_cast<Eigen::Index>(r)) = frame.measured_pixels.col(anchors[r]).transpose();
    }
    const Eigen::MatrixXd map = A.colPivHouseholderQr().solve(B);  // 3 x 2
    p = (Eigen::RowVector3d(reference_pixels(0, i), reference_pixels(1, i), 1.0) * map).transpose();
  }
  if (!p.allFinite()) return std::nullopt;
  return p;
}

bool RenderedDotTracker::Impl::reacquire(int i) {
  DotState& state = dots[static_cast<std::size_t>(i)];
  const std::optional<Eigen::Vector2d> predicted = predict(i);
  if (!predicted) return false;
  const double diameter = std::max(state.diameter, 3.0);
  const double margin = diameter + kReacquireMargin;
  const Eigen::Vector2d p = *predicted;
  if (!(p.x() >= margin && p.x() <= width - 1.0 - margin && p.y() >= margin && p.y() <= height - 1.0 - margin))
    return false;
  // The darkest pixel of the window around the prediction.
  const int u0 = static_cast<int>(std::lround(p.x())), v0 = static_cast<int>(std::lround(p.y()));
  const int half = static_cast<int>(std::ceil(diameter));
  int best_u = u0, best_v = v0;
  unsigned char best = 255;
  for (int v = std::max(0, v0 - half); v <= std::min(height - 1, v0 + half); ++v)
    for (int u = std::max(0, u0 - half); u <= std::min(width - 1, u0 + half); ++u)
      if (image[v][u] < best) {
        best = image[v][u];
        best_u = u;
        best_v = v;
      }
  if (best > kDotGreyMax) return false;
  vpDot2 candidate;
  candidate.setGraphics(false);
  candidate.setEllipsoidShapePrecision(0.0);  // a dot seen at an angle, or partly occluded, is kept
  try {
    candidate.initTracking(image, vpImagePoint(best_v, best_u), 0, kDotGreyMax);
  } catch (const vpException&) {
    return false;
  }
  const Eigen::Vector2d cog(candidate.getCog().get_u(), candidate.getCog().get_v());
  if (touches_border(candidate) || candidate.getArea() < model.min_area || (cog - p).norm() > diameter + kJumpSlack)
    return false;
  for (int k = 0; k < static_cast<int>(dots.size()); ++k)
    if (k != i && is_measured(frame.status[static_cast<std::size_t>(k)]) &&
        (frame.measured_pixels.col(k) - cog).norm() < 0.5 * diameter)
      return false;  // that is another point's dot
  state.dot = candidate;
  return true;
}

void RenderedDotTracker::Impl::account(int i, TrackStatus previous) {
  const std::size_t k = static_cast<std::size_t>(i);
  const TrackStatus status = frame.status[k];
  if (is_measured(previous) && !is_measured(status) && !first) {
    ++summary.lost_events;
    frame.event = true;
  }
  if (status == TrackStatus::kReacquired) {
    ++summary.reacquired_events;
    frame.event = true;
  }
  if (!is_measured(status)) return;
  const double e = frame.error(i);
  if (status == TrackStatus::kCut) {
    sum_sq_border += e * e;
    summary.max_border = std::max(summary.max_border, e);
    ++summary.samples_border;
    summary.rms_border = std::sqrt(sum_sq_border / static_cast<double>(summary.samples_border));
  } else {
    sum_sq_inside += e * e;
    summary.max_inside = std::max(summary.max_inside, e);
    ++summary.samples_inside;
    summary.rms_inside = std::sqrt(sum_sq_inside / static_cast<double>(summary.samples_inside));
  }
  if (collect) summary.samples.push_back({frame.border_distance(i), e, status});
}

void RenderedDotTracker::Impl::track(const Camera& camera, const Pose& cMo) {
  const int n = static_cast<int>(o_points.cols());
  frame.event = false;
  const std::vector<TrackStatus> previous = frame.status;
  // True projections and their distance to the border.
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c_P = cMo * Eigen::Vector3d(o_points.col(i));
    if (c_P.z() > 0.0) {
      const Eigen::Vector2d p = camera.project(c_P);
      frame.true_pixels.col(i) = p;
      frame.border_distance(i) = std::min({p.x(), width - 1.0 - p.x(), p.y(), height - 1.0 - p.y()});
    } else {
      frame.true_pixels.col(i).setConstant(kNaN);
      frame.border_distance(i) = kNaN;
    }
  }
  // Points tracked in the last image: vpDot2 follows them. First image: initialised at the
  // projected centre when it is inside the image and on a dark pixel.
  for (int i = 0; i < n; ++i) {
    DotState& state = dots[static_cast<std::size_t>(i)];
    TrackStatus& status = frame.status[static_cast<std::size_t>(i)];
    bool ok = false;
    if (first) {
      const Eigen::Vector2d p = frame.true_pixels.col(i);
      if (p.allFinite() && p.x() >= 0.0 && p.y() >= 0.0 && p.x() <= width - 1.0 && p.y() <= height - 1.0 &&
          image[static_cast<unsigned>(std::lround(p.y()))][static_cast<unsigned>(std::lround(p.x()))] <= kDotGreyMax) {
        state.dot.setGraphics(false);
        state.dot.setEllipsoidShapePrecision(0.0);
        try {
          state.dot.initTracking(image, vpImagePoint(std::round(p.y()), std::round(p.x())), 0, kDotGreyMax);
          ok = true;
        } catch (const vpException&) {
          ok = false;
        }
      }
    } else if (state.live) {
      try {
        state.dot.track(image);
        ok = true;
      } catch (const vpException&) {
        ok = false;
      }
      if (ok) {
        const Eigen::Vector2d cog(state.dot.getCog().get_u(), state.dot.getCog().get_v());
        ok = (cog - state.last).norm() <= state.diameter + kJumpSlack;
      }
    }
    if (ok && state.dot.getArea() < model.min_area) ok = false;
    state.live = ok;
    status = ok ? (touches_border(state.dot) ? TrackStatus::kCut : TrackStatus::kTracked) : TrackStatus::kLost;
    if (ok) {
      state.last = Eigen::Vector2d(state.dot.getCog().get_u(), state.dot.getCog().get_v());
      if (status == TrackStatus::kTracked) state.diameter = std::max(state.dot.getWidth(), state.dot.getHeight());
      frame.measured_pixels.col(i) = state.last;
    } else {
      frame.measured_pixels.col(i).setConstant(kNaN);
    }
  }
  // Lost points: the re-acquisition policy, from the points just tracked.
  if (!first)
    for (int i = 0; i < n; ++i) {
      DotState& state = dots[static_cast<std::size_t>(i)];
      if (state.live) continue;
      if (!reacquire(i)) continue;
      state.live = true;
      state.last = Eigen::Vector2d(state.dot.getCog().get_u(), state.dot.getCog().get_v());
      state.diameter = std::max(state.dot.getWidth(), state.dot.getHeight());
      frame.status[static_cast<std::size_t>(i)] = TrackStatus::kReacquired;
      frame.measured_pixels.col(i) = state.last;
    }
  for (int i = 0; i < n; ++i) account(i, previous[static_cast<std::size_t>(i)]);
  first = false;
  ++summary.frames;
}

const VisionFrame& RenderedDotTracker::measure(const Camera& camera, const Pose& cMo) {
  impl_->render(camera, cMo);
  impl_->track(camera, cMo);
  return impl_->frame;
}

void RenderedDotTracker::render(const Camera& camera, const Pose& cMo) { impl_->render(camera, cMo); }

unsigned char RenderedDotTracker::pixel(int row, int column) const {
  return impl_->image[static_cast<unsigned>(row)][static_cast<unsigned>(column)];
}

void RenderedDotTracker::save_frame(const std::filesystem::path& png) {
  std::error_code error;
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path(), error);
  try {
    vpImage<unsigned char> camera_image;
    vpImageTools::crop(impl_->image, 0, 0, static_cast<unsigned>(impl_->height), static_cast<unsigned>(impl_->width),
                       camera_image);
    vpImageIo::write(camera_image, png.string());
  } catch (const vpException& e) {
    throw InvalidInput(png.string(), "a PNG file that can be written", e.getStringMessage());
  }
  impl_->summary.saved_frames.push_back(png);
}

const VisionSummary& RenderedDotTracker::summary() const { return impl_->summary; }

}  // namespace wvs
