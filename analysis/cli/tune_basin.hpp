#pragma once
// `wvs tune --objective basin`: the shape (and gain) of a weighted law that keep its closed loop
// stable over a scenario's sweep (wvs/tuning/basin_tuning.hpp). Runs on every process of mpirun.

#include <optional>
#include <string>
#include <utility>

namespace wvs::detail {

struct BasinArguments {
  std::string scenario;  ///< default scenarios/paper-zoom.yaml
  std::string law = "weighted-ibvs";
  int samples = 100;
  unsigned seed = 1;
  std::optional<unsigned> holdout_seed;  ///< held-out variants for the answer and the references
  int threads = 0;
  int evaluations = 40;
  bool tune_lambda = false;
  double min_order = 1.0;
  double max_order = 8.0;
  double max_amplitude = 3.0;
  std::optional<double> alpha, beta;  ///< Eq. (2) only when given
  std::string range = "0,500";
  bool json = false;
  bool no_plots = false;
  bool quiet = false;
  bool force = false;  ///< --force: replace another command's run in `out` (output_folder.hpp)
  std::string out;  ///< default wvs-output/tune-basin-<scenario>
};

/// "A,B" -> (A, B), two finite decimal numbers (std::from_chars: no locale, no hexadecimal, no
/// leading blank or '+'), for --range and --check of both objectives.
/// @throws wvs::InvalidInput naming `option`, with `shape` ("X_MIN,X_MAX") as what was expected.
std::pair<double, double> parse_pair(const std::string& option, const std::string& value, const char* shape);

/// Runs the tuning, writes basin-evaluations.csv and basin.png (rank 0), prints the summary or JSON.
int run_tune_basin(const BasinArguments& args);

}  // namespace wvs::detail
