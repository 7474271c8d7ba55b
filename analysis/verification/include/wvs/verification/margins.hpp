#pragma once
/// @file margins.hpp
/// `wvs verify --margins`: how far the gain lambda and the measurement latency of a scenario can go
/// before its closed loop stops converging, per law. Each margin is found by bisection on
/// closed-loop runs of the whole scenario (the robot of robot.hpp included), and a lambda x latency
/// map of such runs shows the stable region.
///
/// A run *converges* if it completes and ends within `converged_fraction` of its peak deviation from
/// the reference pose (or within the scenario's settling thresholds, whichever is larger), in
/// position and orientation: the criterion of the sweep (sweep.hpp). A loop too slow to settle in
/// the scenario's duration does not converge either. Pixel noise, rounding and tracking faults
/// are switched off for the margins (MarginOptions::deterministic): a noisy loop never gets back
/// within 5 % of its peak, stable or not, and the margins are those of the loop's dynamics (the
/// rates, the latency, the lag and the limits), which noise only excites.
///
/// The known answer (tests/verification/margins_test.cpp): with an exact interaction matrix, small
/// errors and an image every control period, the loop is e_{k+1} = e_k - a e_{k-d}, a = lambda dt,
/// whose characteristic polynomial z^{d+1} - z^d + a has a root on the unit circle z = e^{i w} when
/// a = z^d (1 - z), i.e. |a| = 2 sin(w / 2) with the phase d w + w / 2 - pi / 2 = 0: stable iff
/// a < 2 sin(pi / (2 (2 d + 1))) (2 for d = 0, 1 for d = 1).

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {

struct MarginOptions {
  /// The gain bisection stops once the first unstable gain is within this factor of the last
  /// stable one: unstable / stable <= 1 + lambda_resolution.
  double lambda_resolution = 0.02;
  /// The bracket search doubles (or halves) lambda from the scenario's, at most this factor away.
  double lambda_search_factor = 4096.0;
  /// The latency bracket search stops at this many frames (the margin is then "at least").
  int max_latency_frames = 512;
  int map_lambdas = 12;    ///< gains of the map, log-spaced
  int map_latencies = 10;  ///< latencies of the map, evenly spaced whole frames
  /// A run converges if it ends within this fraction of its peak deviation (or the settling thresholds).
  double converged_fraction = kConvergedFraction;
  /// Run without the robot's pixel noise, rounding and tracking faults (see the file comment).
  bool deterministic = true;
  int threads = 0;  ///< per process; 0: std::thread::hardware_concurrency()
  /// Called from rank 0's calling thread about ten times a second: its runs done, its runs planned so far.
  std::function<void(int done, int total)> progress;
  /// Bound on the steps of each run (wvs::require_step_count), checked before the first starts.
  long max_steps = kDefaultMaxSteps;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

/// The result of a bisection on a real parameter: the largest value found stable and the smallest
/// found unstable next to it.
struct Bracket {
  double stable = std::numeric_limits<double>::quiet_NaN();  ///< NaN: none found stable
  double unstable = std::numeric_limits<double>::infinity();  ///< infinity: none found unstable
  int evaluations = 0;
  bool bounded() const { return std::isfinite(unstable); }
};

/// The largest value for which `stable` holds, assuming it holds on an interval around the
/// boundary it finds: from `start` doubled while stable (or halved while not), at most
/// `search_factor` away, then bisected geometrically until unstable / stable <= 1 + resolution.
/// @throws wvs::InvalidInput if start <= 0, resolution <= 0 or search_factor < 2.
Bracket largest_stable_value(const std::function<bool(double)>& stable, double start, double resolution,
                             double search_factor);

/// The same on whole numbers >= 0 (latencies): from `start` up by doubling steps while stable
/// (down while not), at most to `limit`, then bisected to adjacent values.
struct IntegerBracket {
  int stable = -1;    ///< -1: none found stable (not even 0)
  int unstable = -1;  ///< -1: none found unstable up to the limit
  int evaluations = 0;
  bool bounded() const { return unstable >= 0; }
};
/// @throws wvs::InvalidInput if start < 0 or limit < start.
IntegerBracket largest_stable_integer(const std::function<bool(int)>& stable, int start, int limit);

/// The scenario with that gain and latency (a robot section with the defaults of robot.hpp is
/// added if it has none: an image every control period, nothing else).
Scenario with_gain_and_latency(const Scenario& scenario, double lambda, int latency_frames);

/// The scenario without its robot's pixel noise, rounding and tracking faults (unchanged without a robot).
Scenario without_measurement_noise(const Scenario& scenario);

/// One closed-loop run: does the law converge (see the file comment)? A law that stops (its points
/// left the image) does not.
bool converges(const Scenario& scenario, LawKind kind, const MarginOptions& options);

/// One run of the map.
struct MarginCell {
  double lambda = 0.0;  ///< 1/s
  int latency_frames = 0;
  bool stable = false;
};

struct LawMargins {
  LawKind kind = LawKind::kImageBased;
  Bracket gain;              ///< at the scenario's latency; gain.stable is max_lambda
  IntegerBracket latency;    ///< at the scenario's lambda; latency.stable is max_latency_frames
  std::vector<MarginCell> map;  ///< lambda-major
};

struct MarginsResult {
  std::string scenario;
  double lambda = 0.0;        ///< the scenario's, 1/s
  int latency_frames = 0;     ///< the scenario's
  double camera_period = 0.0; ///< s
  std::vector<double> map_lambdas;
  std::vector<int> map_latencies;
  std::vector<LawMargins> laws;  ///< in the scenario's order
  int runs = 0;
};

/// The margins of every law of the scenario: first the two bisections of each law (one task each),
/// then the map, whose axes cover the margins found: lambda from a quarter of the smallest stable
/// gain to 1.5 times the largest unstable one, latency from 0 to one past the largest unstable
/// latency. The tasks run on options.threads threads of each process of the program
/// (wvs::run_indexed): under mpirun this is a collective call whose result, on every process, is
/// bit for bit that of one process.
/// @throws wvs::InvalidInput if the scenario or the options are invalid.
MarginsResult compute_margins(const Scenario& scenario, const MarginOptions& options);

}  // namespace wvs
