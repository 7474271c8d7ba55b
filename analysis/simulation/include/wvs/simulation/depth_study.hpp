#pragma once
/// @file depth_study.hpp
/// How good are the estimated depths of depth_estimation.hpp, and what do they do to the law?
///
///  1. Depth RMS relative error against image noise (0 to 2 px) and against the model-free window
///     length, with and without outliers, over seeded random trials of a camera moving past a
///     random non-planar object (9 points, ~0.2 m across, 0.5-0.8 m away, 0.1 m/s).
///  2. A closed loop of the weighted image-based law (L-hat current, Eq. (9)) from a perturbed pose
///     with each depth source (true, model-based, model-free, reference): convergence, final
///     image error and the largest jump of the twist between steps.
/// `wvs depth` runs it and (wvs/io/depth_study_plots.hpp) writes depth_study.csv, depth_loop.csv, depth_error_vs_noise.png and
/// depth_error_vs_window.png.

#include <cstdint>
#include <string>
#include <vector>

namespace wvs {

struct DepthStudyOptions {
  int trials = 20;                  ///< seeded random scenes per configuration
  std::uint64_t seed = 1;
  int steps = 40;                   ///< frames per trial
  double dt = 0.04;                 ///< seconds between frames
  double speed = 0.1;               ///< camera speed past the object, m/s
  std::vector<double> noise_px = {0.0, 0.25, 0.5, 1.0, 1.5, 2.0};  ///< Gaussian sigma per coordinate
  std::vector<int> windows = {2, 3, 5, 8, 12};                     ///< model-free window lengths k
  double window_sweep_noise_px = 1.0;  ///< noise of the window sweep
  int window = 5;                      ///< model-free window of the noise sweep
  double outlier_probability = 0.05;   ///< per measured point and frame, when outliers are on
  double outlier_px = 30.0;            ///< size of a gross error (random direction)
  int loop_steps = 300;                ///< closed-loop iterations (dt each)
  double loop_noise_px = 0.5;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

/// One configuration of the depth sweep.
struct DepthStudyRow {
  std::string estimator;  ///< "model_based" or "model_free"
  std::string sweep;      ///< "noise" or "window"
  double noise_px = 0.0;
  int window = 0;         ///< model-free window length (0 for model-based)
  bool outliers = false;
  double rms_error = 0.0;     ///< RMS of (Z-hat - Z) / Z over measured points of usable estimates
  double p95_error = 0.0;     ///< 95th percentile of |Z-hat - Z| / Z
  double usable_fraction = 0.0;  ///< usable estimates / estimates (model-free: once the window is full)
  double mean_iterations = 0.0;
  double mean_time_us = 0.0;  ///< wall time of one estimate
  int samples = 0;            ///< depths compared
};

/// One closed loop of the weighted law with one depth source.
struct DepthLoopRow {
  std::string depth_source;   ///< "true", "model_based", "model_free", "reference"
  bool converged = false;     ///< final image RMS error below 1 px + 2 sigma of the noise
  double final_error_px = 0.0;  ///< RMS of p - p* over the points at the last step (pixels)
  int steps_to_1px = -1;      ///< first step with image RMS error below 1 px (-1: never)
  double max_twist_jump = 0.0;  ///< max over steps of |v_c(k) - v_c(k-1)| (m/s and rad/s mixed, 2-norm)
  int fallback_steps = 0;     ///< steps where a point's depth was not this step's estimate
  std::string note;           ///< e.g. the exception that stopped the loop
};

struct DepthStudyTable {
  DepthStudyOptions options;
  std::vector<DepthStudyRow> rows;
  std::vector<DepthLoopRow> loop;

  /// A fixed-width text table of both parts.
  std::string to_text() const;
  /// @throws wvs::InvalidInput if a file cannot be written.
  void write_csv(const std::string& study_path, const std::string& loop_path) const;
};

/// Runs both parts. Deterministic for a given seed.
/// @throws wvs::InvalidInput if the options are invalid.
DepthStudyTable run_depth_study(const DepthStudyOptions& options);

}  // namespace wvs
