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
/// `wvs depth` runs it and (wvs/io/depth_study_plots.hpp) writes depth_study.csv, depth_loop.csv, depth_loop_trace.csv, depth_error_vs_noise.png and
/// depth_error_vs_window.png.

#include <cstdint>
#include <string>
#include <vector>

#include "wvs/estimation/model_free_depth_estimator.hpp"

namespace wvs {

/// The model-free estimator of the study's closed loop: the defaults with keyframes 5 mm apart.
/// Without keyframes the 5-frame window spans 0.16 s, and once the loop has slowed down (after
/// ~5 steps) it holds too little parallax for any point to pass max_relative_uncertainty: the
/// depths of steps 3-4 (12 % RMS, 32 % worst point off) are held for the rest of the run and the
/// law crawls (1.91 px after 300 steps, 0.98 px after 1500; docs/depth.md). With keyframes the
/// window keeps frames up to ~2 cm back, i.e. ~4 px of parallax per keyframe at 0.6 m and
/// f = 500 px, even when the camera has nearly stopped, and keeps estimating to the end.
ModelFreeDepthOptions depth_loop_model_free_options();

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
  /// The model-free estimator of the closed loop (validated with the rest).
  ModelFreeDepthOptions loop_model_free = depth_loop_model_free_options();
  bool loop_only = false;  ///< run the closed loops only (no depth sweep: rows stays empty)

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

/// One step of a closed loop (depth_loop_trace.csv): what the law saw and what was true.
struct DepthLoopStep {
  int step = 0;
  double error_px = 0.0;           ///< RMS of p - p* from the true projection (pixels)
  double measured_error_px = 0.0;  ///< RMS of p - p* from the noisy pixels the law was given
  double depth_rms_error = 0.0;    ///< RMS over the points of (Z-hat - Z) / Z of the depths handed to the law
  double depth_max_error = 0.0;    ///< max over the points of |Z-hat - Z| / Z
  int estimated = 0;               ///< points whose depth is this step's estimate (model-free: a window update)
  double max_parallax_px = 0.0;    ///< model-free: largest rotation-compensated parallax in the window
  double twist = 0.0;              ///< |v_c| (m/s and rad/s mixed, 2-norm)
};

/// One closed loop of the weighted law with one depth source.
struct DepthLoopRow {
  std::string depth_source;   ///< "true", "model_based", "model_free", "reference"
  bool converged = false;     ///< final image RMS error below 1 px + 2 sigma of the noise
  double final_error_px = 0.0;  ///< RMS of p - p* at the last step, true (noise-free) pixels
  int steps_to_1px = -1;      ///< first step with image RMS error below 1 px (-1: never)
  double max_twist_jump = 0.0;  ///< max over steps of |v_c(k) - v_c(k-1)| (m/s and rad/s mixed, 2-norm)
  int fallback_steps = 0;     ///< steps where a point's depth was not this step's estimate
  std::string note;           ///< e.g. the exception that stopped the loop
  std::vector<DepthLoopStep> trace;  ///< one entry per step run
};

struct DepthStudyTable {
  DepthStudyOptions options;
  std::vector<DepthStudyRow> rows;
  std::vector<DepthLoopRow> loop;

  /// A fixed-width text table of both parts.
  std::string to_text() const;
  /// @throws wvs::InvalidInput if a file cannot be written.
  /// trace_path (if not empty) gets every loop's per-step trace.
  void write_csv(const std::string& study_path, const std::string& loop_path, const std::string& trace_path = {}) const;
};

/// One closed loop of the weighted law with the depths of `source` ("true", "model_based",
/// "model_free", "reference"), traced step by step. Deterministic for a given seed.
/// @throws wvs::InvalidInput if the options are invalid or the source is unknown.
DepthLoopRow run_depth_loop(const DepthStudyOptions& options, const std::string& source);

/// Runs both parts (the loops only with loop_only). Deterministic for a given seed.
/// @throws wvs::InvalidInput if the options are invalid.
DepthStudyTable run_depth_study(const DepthStudyOptions& options);

}  // namespace wvs
