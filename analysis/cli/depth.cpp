// wvs depth: the depth-estimation study (analysis/include/wvs/simulation/depth_study.hpp).
#include <iostream>

#include "command.hpp"
#include "output_folder.hpp"
#include "wvs/io/depth_study_plots.hpp"

namespace {

const wvs::detail::Registration kDepthRegistration{
    "depth", "Depth estimation study: depth error against noise, window and outliers; the law with estimated depths",
    [](CLI::App& app) -> wvs::detail::Runner {
      auto options = std::make_shared<wvs::DepthStudyOptions>();
      auto out = std::make_shared<std::string>("wvs-output/depth");
      auto force = std::make_shared<bool>(false);
      app.add_option("--out", *out, "output folder, relative to the current folder: the study's CSV and PNG files")
          ->capture_default_str();
      wvs::detail::add_force_flag(app, *force);
      app.add_option("--trials", options->trials, "seeded random scenes per configuration")
          ->capture_default_str()
          ->check(CLI::PositiveNumber);
      app.add_option("--seed", options->seed, "random seed")->capture_default_str();
      app.add_flag("--loop-only", options->loop_only, "run the closed loops only (no depth sweep)");
      app.add_option("--loop-steps", options->loop_steps, "closed-loop iterations")
          ->capture_default_str()
          ->check(CLI::PositiveNumber);
      app.add_option("--loop-window", options->loop_model_free.window, "model-free window of the closed loop")
          ->capture_default_str();
      app.add_option("--loop-keyframe-spacing", options->loop_model_free.keyframe_spacing,
                     "model-free keyframe spacing of the closed loop (m)")
          ->capture_default_str();
      return [options, out, force]() {
        const wvs::detail::OutputFolder folder(*out, *force, true);
        const wvs::DepthStudyTable table = wvs::run_depth_study(*options);
        const auto paths = wvs::write_depth_study(table, folder.path());
        std::cout << table.to_text() << '\n';
        for (const auto& path : paths) std::cout << "wrote " << path << '\n';
        std::cout << folder.summary() << '\n';
        return 0;
      };
    }};

}  // namespace
