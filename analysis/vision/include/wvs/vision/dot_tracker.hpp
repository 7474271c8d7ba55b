#pragma once
/// @file dot_tracker.hpp
/// wvs::vision (built only where ViSP is found): rendered images of a target of black discs and
/// ViSP's vpDot2 trackers on them, behind the ImageTracker interface of vision_model.hpp. No ViSP
/// type appears here (ViSP 3.5's headers do not compile as C++20; the library is C++17 inside).
///
/// The target: one black disc of radius `VisionModel::dot_radius` per object point, centred on it,
/// printed on a white square patch of side 8/3 the radius (the disc spans 3/4 of it). Each patch is
/// a textured plane rendered by its own vpImageSimulator (bilinear interpolation), on a white
/// background, farthest first. Its normal: from the point towards the reference camera's centre,
/// so that each disc faces the camera at the reference pose (for the shipped planar targets that is
/// within 12 degrees of the target plane's normal); the patch's first axis is the reference
/// camera's x axis made orthogonal to the normal.
///
/// The trackers: one vpDot2 per point, initialised headless on the first image from the projected
/// centre (`initTracking(I, ip, 0, 127)`: a dot is the connected set of pixels darker than mid-grey
/// containing it), then tracked frame to frame (`track`). A dot is lost when vpDot2 throws, when
/// its area falls below `VisionModel::min_area`, or when it jumps farther than its own diameter plus
/// 4 px from where it was (vpDot2 searches a window around the last position and could take a
/// neighbour); a lost point is not measured and its tracker is not read again. Re-acquisition
/// (docs/vision.md): while lost, its position is predicted by the map from the reference pixels of
/// the points tracked fully inside to their current centroids (affine in least squares from three
/// or more, a similarity from two; no prediction from fewer); if the prediction lies at least the dot's last diameter plus 2 px inside every border, a
/// new vpDot2 is started on the darkest pixel within a window of twice that diameter around it and is
/// accepted if that pixel is darker than mid-grey, the new dot does not touch the border, is at least
/// min_area, and is nearer the prediction than its diameter plus 4 px and not the dot of a tracked point.

#include <Eigen/Core>
#include <memory>

#include "wvs/vision/vision_model.hpp"

namespace wvs {

class RenderedDotTracker final : public ImageTracker {
 public:
  /// @param o_points the object points o_P_i (metres), one disc each.
  /// @param cdMo the reference pose (the discs face its camera centre).
  /// @param reference_camera the camera at the reference (image size, and the pixels of the prediction).
  /// @param collect_samples keep every (distance to border, error) pair in summary().samples.
  /// @throws wvs::InvalidInput as VisionModel::validate and VisionModel::image_size.
  RenderedDotTracker(const VisionModel& model, const Eigen::Matrix3Xd& o_points, const Pose& cdMo,
                     const Camera& reference_camera, bool collect_samples = false);
  ~RenderedDotTracker() override;
  RenderedDotTracker(const RenderedDotTracker&) = delete;
  RenderedDotTracker& operator=(const RenderedDotTracker&) = delete;

  const VisionFrame& measure(const Camera& camera, const Pose& cMo) override;
  void save_frame(const std::filesystem::path& png) override;

  /// Renders the image of cMo without tracking (for the benchmark's split of the cost).
  void render(const Camera& camera, const Pose& cMo);
  /// The grey level (0 black, 255 white) of pixel (row, column) of the last rendered image.
  unsigned char pixel(int row, int column) const;

  const VisionSummary& summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wvs
