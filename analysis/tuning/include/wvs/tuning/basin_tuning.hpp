#pragma once
/// @file basin_tuning.hpp
/// Tuning for the basin: the weight shape n, m (and optionally the gain lambda) of one weighted
/// law that keep its closed loop stable over the perturbations a scenario's sweep draws
/// (wvs::run_sweep), while the law stays continuous (the dt : dt/10 ratio of
/// wvs::ContinuityMeasure) and, if alpha and beta are given, the bell meets Eq. (2).
///
///   maximise   stable_fraction(n, m, lambda)      over the sweep's variants
///   subject to continuity_ratio(n, m, lambda) >= min_continuity_ratio  on the scenario itself
///              Eq. (2) at (n, m)                  (if a TuningProblem is given)
///              (n, m, lambda) in the box
///
/// Every candidate meets the same variants (common random numbers: the sweep's draws with the
/// candidate's n, m, lambda put in), so two candidates differ by their parameters only, and the
/// objective is a deterministic function of them. It is a fraction of `samples` runs, hence
/// piecewise constant: NLopt's GN_DIRECT_L (Jones, Perttunen and Stuckman's DIRECT, locally
/// biased; bounded, derivative-free, global) is used, which samples the box by trisection and
/// needs neither gradients nor a smooth objective. The constraints enter as a penalty (DIRECT has
/// none): an infeasible candidate scores -1 - violation, below every feasible one.
///
/// The answer is chosen on the very variants it is scored on, so its stable fraction is biased
/// upwards (the best of many noisy candidates). With `holdout_seed`, the answer and each reference
/// are run again on variants drawn from another seed, which no choice saw, and compared variant
/// by variant (a paired, exact sign test on the variants where they differ): what a user should
/// believe about a tuned shape.
///
/// Under `mpirun` every process runs the same optimisation; each sweep is spread over the
/// processes (wvs::run_indexed), so all see the same objective values and take the same path.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "wvs/simulation/scenario.hpp"
#include "wvs/tuning/tuning.hpp"
#include "wvs/verification/sweep.hpp"

namespace wvs {

struct BasinTuningOptions {
  LawKind law = LawKind::kWeightedImageBased;  ///< a weighted law (is_weighted)
  /// The variants (samples, seed, threads, amplitude, direction, zoom, gain spread, thresholds);
  /// its shape draws are replaced by the candidate's n, m.
  SweepOptions sweep;
  bool tune_lambda = false;  ///< also tune lambda (then the sweep's gain spread is not drawn)
  double min_order = 1.0;    ///< box of n and m
  double max_order = 8.0;
  double min_lambda_factor = 0.25;  ///< box of lambda, as factors of the scenario's lambda
  double max_lambda_factor = 4.0;
  double min_continuity_ratio = 5.0;  ///< dt : dt/10 ratio at least this (issue 12's bar)
  std::optional<TuningProblem> eq2;   ///< alpha, beta (and the image interval) of Eq. (2), if given
  int max_evaluations = 40;           ///< objective evaluations of NLopt (each a sweep)
  /// If set, the answer and the references are compared again on the sweep with this seed
  /// (BasinTuningResult::holdout); it must differ from sweep.seed.
  std::optional<unsigned> holdout_seed;
  /// Called on every process after each evaluation (rank 0 prints).
  std::function<void(int evaluation, int max_evaluations)> progress;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

/// One candidate and how it did.
struct BasinEvaluation {
  int index = 0;  ///< evaluation number (0-based); -1 for the reference pairs
  double n = 0.0;
  double m = 0.0;
  double lambda = 0.0;
  double stable_fraction = 0.0;   ///< over the sweep
  double continuity_ratio = 0.0;  ///< dt : dt/10 on the scenario itself
  bool continuous = false;        ///< ratio >= min_continuity_ratio
  std::optional<bool> satisfies_eq2;  ///< if alpha, beta were given
  bool feasible = false;
  double objective = 0.0;  ///< stable_fraction if feasible, else -1 - violation
  std::string label;       ///< "n = m = 4", "exact Eq. (2) pair", "scenario" for references
};

/// The answer against one reference on held-out variants (BasinTuningOptions::holdout_seed).
struct HoldoutComparison {
  std::string reference;              ///< the reference's label
  double answer_stable_fraction = 0.0;  ///< on the held-out variants
  double reference_stable_fraction = 0.0;
  int gained = 0;  ///< variants stable with the answer, not with the reference
  int lost = 0;    ///< variants stable with the reference, not with the answer
  /// Exact two-sided sign test on the gained + lost discordant variants (McNemar's exact test):
  /// the probability of a split at least this uneven if neither shape were better. 1 if none differ.
  double p_value = 1.0;
};

/// The exact two-sided sign test: 2 P(X <= min(gained, lost)), X ~ Binomial(gained + lost, 1/2),
/// at most 1. @throws wvs::InvalidInput if a count is negative.
double sign_test_p_value(int gained, int lost);

struct BasinTuningResult {
  std::string scenario;
  LawKind law = LawKind::kWeightedImageBased;
  /// The best feasible candidate, of the references and the evaluations (label set if a reference);
  /// the first of equals, references first.
  BasinEvaluation best;
  std::vector<BasinEvaluation> evaluations;  ///< in the order NLopt asked for them
  /// The same objective at n = m = 4, at the scenario's own shape and (with Eq. 2) at the exact
  /// pair, with the scenario's lambda: evaluated before the optimisation, and candidates too.
  std::vector<BasinEvaluation> references;
  unsigned holdout_seed = 0;                ///< if holdout is not empty
  std::vector<HoldoutComparison> holdout;   ///< the answer against each reference, in their order
  std::string method = "NLopt GN_DIRECT_L";
  std::string status;  ///< NLopt's result name
  bool usable = false;  ///< a feasible candidate was found
  std::string message;
};

/// The objective at one candidate (a sweep and the two continuity runs), the law run alone on the
/// scenario (whatever laws the scenario lists).
/// @throws wvs::InvalidInput as wvs::run_sweep.
BasinEvaluation evaluate_basin(const Scenario& scenario, const BasinTuningOptions& options, double n, double m,
                               double lambda);

/// Runs the reference evaluations, then the optimisation.
/// @throws wvs::InvalidInput if the scenario or the options are invalid.
BasinTuningResult tune_basin(const Scenario& scenario, const BasinTuningOptions& options);

}  // namespace wvs
