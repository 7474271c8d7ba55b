// Tests of wvs/simulation/depth_study.hpp (and wvs/io/depth_study_plots.hpp) on a small study: the error grows with
// the noise and shrinks with the window, it is ~0 without noise, and the files are written.
#include "wvs/io/depth_study_plots.hpp"

#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(depth_study_test)

namespace {

const wvs::DepthStudyRow& row(const wvs::DepthStudyTable& t, const std::string& estimator, const std::string& sweep,
                              double noise, int window, bool outliers) {
  for (const auto& r : t.rows)
    if (r.estimator == estimator && r.sweep == sweep && r.noise_px == noise && r.outliers == outliers &&
        (estimator == "model_based" || r.window == window))
      return r;
  throw std::runtime_error("no such row");
}

wvs::DepthStudyTable small_study() {
  wvs::DepthStudyOptions options;
  options.trials = 2;
  options.steps = 20;
  options.noise_px = {0.0, 1.0, 2.0};
  options.windows = {3, 8};
  options.loop_steps = 250;
  return wvs::run_depth_study(options);
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_small_study_shows_error_growing_with_noise_and_shrinking_with_the_window) {
  const wvs::DepthStudyTable t = small_study();
  BOOST_TEST_MESSAGE(t.to_text());
  for (const char* estimator : {"model_based", "model_free"}) {
    // Zero noise: exact up to the solver (1e-6 relative, the spec's figure).
    BOOST_TEST(row(t, estimator, "noise", 0.0, 5, false).rms_error < 1e-6);
    BOOST_TEST(row(t, estimator, "noise", 0.0, 5, false).samples > 0);
    BOOST_TEST(row(t, estimator, "noise", 1.0, 5, false).rms_error < row(t, estimator, "noise", 2.0, 5, false).rms_error);
  }
  BOOST_TEST(row(t, "model_free", "window", 1.0, 8, false).rms_error < row(t, "model_free", "window", 1.0, 3, false).rms_error);
  // The model is worth it: at 1 px the model-based error is well below the model-free one.
  BOOST_TEST(row(t, "model_based", "noise", 1.0, 5, false).rms_error <
             0.5 * row(t, "model_free", "noise", 1.0, 5, false).rms_error);
  BOOST_TEST(t.loop.size() == 4u);
  BOOST_TEST(t.loop[0].converged, t.loop[0].note);  // true depths
  BOOST_TEST(t.loop[1].converged, t.loop[1].note);  // model-based
}

BOOST_AUTO_TEST_CASE(the_study_writes_csv_files_and_plots) {
  wvs::DepthStudyOptions options;
  options.trials = 1;
  options.steps = 8;
  options.noise_px = {0.0, 1.0};
  options.windows = {3};
  options.loop_steps = 5;
  // Per process, as the other tests' folders: two runs of the suite at once (two clones' CI) must
  // not remove each other's files.
  const auto dir = std::filesystem::temp_directory_path() / ("wvs-depth-study-test-" + std::to_string(::getpid()));
  const auto paths = wvs::write_depth_study(wvs::run_depth_study(options), dir.string());
  BOOST_TEST(paths.size() == 5u);  // three CSV files (study, loops, loop trace), two PNG figures
  for (const auto& p : paths) BOOST_TEST(std::filesystem::file_size(p) > 0u, p);
  std::filesystem::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(bad_study_options_throw_naming_the_field) {
  wvs::DepthStudyOptions options;
  options.windows = {1};
  try {
    wvs::run_depth_study(options);
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "windows");
  }
}

BOOST_AUTO_TEST_CASE(model_free_depths_let_the_closed_loop_converge_to_the_true_depths_error) {
  // The study's loop (12 cm, 14 degrees off, 0.5 px noise, 300 steps) on four seeded objects.
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    wvs::DepthStudyOptions options;
    options.seed = seed;
    const wvs::DepthLoopRow model_free = wvs::run_depth_loop(options, "model_free");
    const wvs::DepthLoopRow truth = wvs::run_depth_loop(options, "true");
    BOOST_TEST_CONTEXT("seed " << seed << ", model-free " << model_free.final_error_px << " px, true depths "
                               << truth.final_error_px << " px") {
      BOOST_TEST(model_free.note.empty(), model_free.note);
      BOOST_TEST(static_cast<int>(model_free.trace.size()) == options.loop_steps);
      // The target: 0.5 px, in true pixels (measured 0.18-0.22 px on these seeds).
      BOOST_TEST(model_free.final_error_px < 0.5);
      // No worse than the true depths beyond the noise of the run (measured within 0.005 px).
      BOOST_TEST(model_free.final_error_px < truth.final_error_px + 0.05);
      // The depths are still being estimated at the end, and well (measured 1-2 % RMS).
      const wvs::DepthLoopStep& last = model_free.trace.back();
      BOOST_TEST(last.estimated > 0);
      BOOST_TEST(last.depth_rms_error < 0.05);
    }
  }
}

BOOST_AUTO_TEST_CASE(without_keyframes_the_model_free_loop_holds_early_depths_and_stalls) {
  // Negative control, the behaviour before keyframes: the 5-frame window of 0.16 s loses its
  // parallax once the loop slows down, the depths of the first steps are held, and the law stalls.
  wvs::DepthStudyOptions options;
  options.loop_model_free.keyframe_spacing = 0.0;
  const wvs::DepthLoopRow row = wvs::run_depth_loop(options, "model_free");
  BOOST_TEST_MESSAGE("no keyframes: final " << row.final_error_px << " px, depth error "
                                            << row.trace.back().depth_rms_error);
  BOOST_TEST(row.final_error_px > 1.0);  // measured 1.91 px: well above the 0.5 px target
  BOOST_TEST(row.trace.back().estimated == 0);
  BOOST_TEST(row.trace.back().depth_rms_error > 0.1);  // measured 0.119: the depths of step 4
}

BOOST_AUTO_TEST_CASE(a_bad_loop_estimator_option_throws_naming_it_as_a_study_field) {
  wvs::DepthStudyOptions options;
  options.loop_model_free.window = 1;
  try {
    wvs::run_depth_loop(options, "model_free");
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "loop_model_free.window");
    BOOST_TEST(std::string(e.what()) == "loop_model_free.window: expected at least 2, got 1");
  }
}

BOOST_AUTO_TEST_CASE(an_unknown_loop_depth_source_throws_naming_it) {
  try {
    wvs::run_depth_loop(wvs::DepthStudyOptions{}, "magic");
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "source");
  }
}

BOOST_AUTO_TEST_SUITE_END()  // depth_study_test
