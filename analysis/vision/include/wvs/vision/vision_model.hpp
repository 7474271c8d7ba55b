#pragma once
/// @file vision_model.hpp
/// Real pixels in the loop: the `vision:` section of a scenario (docs/vision.md). With it, each
/// camera image is rendered (ViSP's vpImageSimulator: one black disc per object point on a white
/// background) and the law reads what ViSP's vpDot2 trackers find in it, instead of the analytic
/// projection. This header is plain data and an interface, with no ViSP in it, so that a scenario
/// can hold a vision section (and be refused) in a build without ViSP; the renderer and the
/// trackers are wvs::vision (dot_tracker.hpp), built only where ViSP is found.

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "wvs/camera.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/pose.hpp"

namespace wvs {

/// What the tracker says about one point in one image. The codes are the CSV's `status<i>` column.
enum class TrackStatus : int {
  kTracked = 0,     ///< measured; the dot's bounding box does not touch the image border
  kCut = 1,         ///< measured, but the dot touches the border: its centroid is that of the visible part
  kLost = 2,        ///< not measured (lost now or earlier and not re-acquired): the law does not read it
  kReacquired = 3,  ///< measured again in this image after a loss (docs/vision.md: the re-acquisition policy)
};

inline std::string_view track_status_name(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTracked: return "tracked";
    case TrackStatus::kCut: return "cut";
    case TrackStatus::kLost: return "lost";
    case TrackStatus::kReacquired: return "reacquired";
  }
  return "unknown";
}

inline bool is_measured(TrackStatus status) { return status != TrackStatus::kLost; }

/// The `vision:` section. Defaults: discs of 1 cm radius, no image noise, frames saved at events.
struct VisionModel {
  /// Above this many pixels a side an image is a typo (and gigabytes of memory), not a camera.
  static constexpr double kMaxImageSide = 8192.0;

  double dot_radius = 0.01;  ///< m, radius of each disc
  double image_noise = 0.0;  ///< grey levels (0..255), sigma of the Gaussian noise added to each pixel
  unsigned seed = 1;         ///< of the image noise
  /// A dot whose tracked area falls below this many pixels is lost (its area collapses at the border).
  double min_area = 4.0;
  bool save_frames = true;  ///< a PNG of the rendered image at each visibility event (`frames/`)

  /// @throws wvs::InvalidInput naming the field ("vision.dot_radius", ...): a radius not in (0, 1] m,
  ///   noise outside [0, 128] grey levels, a minimum area not in [1, 10000] pixels.
  void validate() const {
    if (!(dot_radius > 0.0 && dot_radius <= 1.0))
      throw InvalidInput("vision.dot_radius", "a disc radius in (0, 1] (m)", detail::to_text(dot_radius));
    if (!(image_noise >= 0.0 && image_noise <= 128.0))
      throw InvalidInput("vision.image_noise", "a grey-level sigma in [0, 128]", detail::to_text(image_noise));
    if (!(min_area >= 1.0 && min_area <= 1e4))
      throw InvalidInput("vision.min_area", "an area in [1, 10000] (pixels)", detail::to_text(min_area));
  }

  /// The rendered image's size from the camera's bounds, which must start at 0 and end on whole
  /// numbers of pixels (pixel (i, j) has its centre at u = j, v = i, as in ViSP).
  /// @throws wvs::InvalidInput("camera.width" / "camera.height" / "camera.skew") otherwise.
  static Eigen::Vector2i image_size(const Camera& camera) {
    const ImageBounds& b = camera.bounds;
    const auto side = [](const char* field, double low, double high) {
      if (low != 0.0 || !(high >= 8.0 && high <= kMaxImageSide) || high != std::floor(high))
        throw InvalidInput(field, "an image from 0 to a whole number of pixels in [8, 8192] to render",
                           "[" + detail::to_text(low) + ", " + detail::to_text(high) + "]");
      return static_cast<int>(high);
    };
    if (camera.intrinsics.skew != 0.0)
      throw InvalidInput("camera.skew", "0 to render images (ViSP's camera model has no skew)",
                         detail::to_text(camera.intrinsics.skew));
    return {side("camera.width", b.u_min, b.u_max), side("camera.height", b.v_min, b.v_max)};
  }
};

/// What the tracker made of one image: the true projection of each point's centre, what was
/// measured (NaN where lost), the status and the true centre's distance to the nearest border.
struct VisionFrame {
  Eigen::Matrix2Xd true_pixels;      ///< projection of o_P_i (NaN if behind the camera)
  Eigen::Matrix2Xd measured_pixels;  ///< the dot's centroid; NaN where status is kLost
  std::vector<TrackStatus> status;
  Eigen::VectorXd border_distance;  ///< px, of the true centre to the nearest image edge (< 0 outside)
  bool event = false;  ///< a point was lost or re-acquired in this image

  /// ||measured - true|| for point i, NaN if not measured.
  double error(int i) const { return (measured_pixels.col(i) - true_pixels.col(i)).norm(); }
};

/// One tracked point in one image, for the plot of error against distance to the border.
struct TrackSample {
  double border_distance = 0.0;  ///< px
  double error = 0.0;            ///< px
  TrackStatus status = TrackStatus::kTracked;
};

/// A run's tracking, metrics.json's `vision` block per law.
struct VisionSummary {
  long frames = 0;  ///< images rendered and tracked
  /// RMS and max of the tracking error (px) over measured points whose dot lies fully inside
  /// (tracked, re-acquired) and over those touching the border (cut), separately.
  double rms_inside = 0.0, max_inside = 0.0;
  double rms_border = 0.0, max_border = 0.0;
  long samples_inside = 0, samples_border = 0;
  long lost_events = 0;        ///< a measured point became lost
  long reacquired_events = 0;  ///< a lost point was measured again
  std::vector<TrackSample> samples;  ///< every measured point of every image, if asked for
  std::vector<std::filesystem::path> saved_frames;  ///< PNGs written at visibility events
};

/// Renders the image of a pose and tracks its dots; one per run (it holds the trackers' state).
class ImageTracker {
 public:
  virtual ~ImageTracker() = default;
  /// Renders the image seen by `camera` from cMo, tracks every dot in it and returns the result
  /// (valid until the next call).
  virtual const VisionFrame& measure(const Camera& camera, const Pose& cMo) = 0;
  /// Writes the last rendered image as a PNG.
  /// @throws wvs::InvalidInput naming the file if it cannot be written.
  virtual void save_frame(const std::filesystem::path& png) = 0;
};

}  // namespace wvs
