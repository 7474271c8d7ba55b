#include "wvs/analysis/verification.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <random>
#include <thread>
#include <variant>

#include "wvs/analysis/plot.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"
#include "wvs/weight.hpp"

#include "wvs/invariant_space.hpp"

namespace wvs::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

void require_finite(const char* field, double x) {
  if (!std::isfinite(x)) throw InvalidInput(field, "a finite number", std::to_string(x));
}

double min_symmetric_eigenvalue(const Matrix6d& M) {
  const Matrix6d S = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(S, Eigen::EigenvaluesOnly);
  return eigen.eigenvalues()(0);
}

// The pseudo-inverse of a k x 6 matrix (C = (W L)^+), rank threshold kRankThreshold as the laws use.
Matrix6Xd pseudo_inverse(const MatrixX6d& A) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  cod.setThreshold(kRankThreshold);
  return cod.pseudoInverse();
}

}  // namespace

void VerifyThresholds::validate() const {
  require_finite("min_eigenvalue", min_eigenvalue);
  require_finite("max_wdot_ratio", max_wdot_ratio);
  if (max_wdot_ratio < 0.0) throw InvalidInput("max_wdot_ratio", "a ratio >= 0", std::to_string(max_wdot_ratio));
}

// ---------------------------------------------------------------------------------------------
// One step.

struct StepChecker::State {
  Scenario scenario;
  bool initialized = false;
  Matrix6Xd C_star;
  bool C_star_valid = false;
  MatrixX6d WL;        // W L, true
  Eigen::VectorXd r;   // W-dot (s - s*)
};

StepChecker::StepChecker(const Scenario& scenario) : state_(std::make_unique<State>()) { state_->scenario = scenario; }
StepChecker::~StepChecker() = default;
StepChecker::StepChecker(StepChecker&&) noexcept = default;
StepChecker& StepChecker::operator=(StepChecker&&) noexcept = default;

StepCheck StepChecker::operator()(const StepView& view) {
  State& st = *state_;
  const ServoLaw::Law& law_variant = view.law.law();
  const int n = view.law.size();
  const bool weighted = is_weighted(view.law.kind());
  const auto* image_law = std::get_if<ImageBasedLaw>(&law_variant);
  const int rows_per_point = image_law != nullptr ? 2 : 3;
  const int k = rows_per_point * n;

  if (!st.initialized) {
    // C* = (W* L*)^+ as the law holds it (computed whatever its gain option).
    if (image_law != nullptr) st.C_star = image_law->C_star();
    else st.C_star = std::get<InvariantLaw>(law_variant).C_star();
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> check(st.C_star);
    check.setThreshold(1e-9);
    // A law with C recomputed does not need C*: the paper's condition is then left as NaN.
    st.C_star_valid = check.rank() == 6;
    if (!st.C_star_valid && st.scenario.gain_matrix == GainMatrix::kFixedAtReference)
      throw DegenerateConfiguration("W* L* has rank " + std::to_string(check.rank()) + " < 6: C* = (W* L*)^+ is undefined");
    st.WL.resize(k, 6);
    st.r.resize(k);
    st.initialized = true;
  }

  const Camera& camera = view.camera;
  const Eigen::Matrix3d K = camera.intrinsics.K();
  const Eigen::Matrix2d K_2x2 = K.topLeftCorner<2, 2>();
  // K-dot of the zoom, central difference (the profile is a smoothstep; h well inside it).
  const double h = 1e-5;
  const Eigen::Matrix3d K_dot = (st.scenario.zoom.at(st.scenario.camera, view.t + h).intrinsics.K() -
                                 st.scenario.zoom.at(st.scenario.camera, view.t - h).intrinsics.K()) /
                                (2.0 * h);
  const LawOutput& out = view.output;
  const Vector6d v_total = out.v_c + view.v_perturbation;
  const MatrixX6d* A = nullptr;

  // True W L and the dropped term W-dot (s - s*), row by row.
  st.WL.setZero();
  st.r.setZero();
  Eigen::VectorXd w_dot = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (!view.measurement.measured(i)) continue;
    const Eigen::Vector2d p = view.measurement.pixels.col(i);
    const Eigen::Vector2d m = camera.intrinsics.normalized(p);
    const double Z = view.c_points(2, i);
    const Matrix26d L_i = point_interaction_matrix(m.x(), m.y(), Z);
    if (image_law != nullptr) st.WL.middleRows<2>(2 * i) = out.weights(i) * L_i;
    if (weighted) {
      Eigen::Vector2d J_gamma_p;
      point_weight(p, camera.bounds, st.scenario.shape, &J_gamma_p);
      // p-dot = K-dot m + K_2x2 m-dot, m-dot = L_i v (true image motion, zoom included).
      const Eigen::Vector2d p_dot = (K_dot * Eigen::Vector3d(m.x(), m.y(), 1.0)).head<2>() + K_2x2 * (L_i * v_total);
      w_dot(i) = J_gamma_p.dot(p_dot);
      st.r.segment(rows_per_point * i, rows_per_point) =
          w_dot(i) * out.feature_error.segment(rows_per_point * i, rows_per_point);
    }
  }
  if (const auto* ws = std::get_if<ImageBasedLaw::Workspace>(&view.workspace)) A = &ws->A;
  if (const auto* ws = std::get_if<InvariantLaw::Workspace>(&view.workspace)) {
    A = &ws->A;
    // L_q with the true depths and the true current K: T_m^-1 = T_p~^-1 N K (Eq. 15).
    const Eigen::Matrix3d N = image_normalization(camera.bounds);
    Eigen::Matrix2Xd m(2, n);
    Eigen::VectorXd Z(n);
    for (int i = 0; i < n; ++i) {
      const bool seen = view.measurement.measured(i);
      m.col(i) = seen ? camera.intrinsics.normalized(view.measurement.pixels.col(i)) : Eigen::Vector2d::Zero();
      Z(i) = seen ? view.c_points(2, i) : 1.0;
    }
    invariant_interaction_matrix(ws->space.T_inverse * N * K, m, ws->q, Z, ws->gamma, st.WL);
    for (int i = 0; i < n; ++i) st.WL.middleRows<3>(3 * i) *= out.weights(i);
  }

  if (A == nullptr) throw DegenerateConfiguration("verify: a law whose workspace holds no W L-hat");
  // The law's C: recomputed (W L-hat)^+, or fixed C*.
  const bool fixed = st.scenario.gain_matrix == GainMatrix::kFixedAtReference;
  const Matrix6Xd C = fixed ? st.C_star : pseudo_inverse(*A);
  const Matrix6d CWL = C * st.WL;
  const Matrix6d CWL_hat = C * (*A);

  StepCheck check;
  check.step = view.step;
  check.t = view.t;
  if (st.C_star_valid) check.paper_min_eigenvalue = min_symmetric_eigenvalue(st.C_star * st.WL);
  Eigen::PartialPivLU<Matrix6d> lu(CWL_hat);
  if (!(lu.rcond() > kSingularGainRcond)) {
    check.closed_loop_min_eigenvalue = -kInf;
    check.wdot_ratio = kNaN;
    return check;
  }
  // M = C W L (C W L-hat)^-1.
  const Matrix6d M = CWL * lu.inverse();
  check.closed_loop_min_eigenvalue = min_symmetric_eigenvalue(M);
  const Vector6d term = lu.solve(C * st.r);
  const double v_norm = out.v_c.norm();
  if (term.norm() < 1e-12 && v_norm < 1e-12) check.wdot_ratio = 0.0;
  else check.wdot_ratio = v_norm > 0.0 ? term.norm() / v_norm : kInf;
  return check;
}

// ---------------------------------------------------------------------------------------------
// A scenario.

namespace {

void track_min(WorstValue& worst, double value, const StepCheck& c) {
  if (std::isnan(value)) return;
  if (worst.step < 0 || value < worst.value) worst = {value, c.step, c.t};
}
void track_max(WorstValue& worst, double value, const StepCheck& c) {
  if (std::isnan(value)) return;
  if (worst.step < 0 || value > worst.value) worst = {value, c.step, c.t};
}

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", x);
  return buffer;
}

}  // namespace

Verification verify_scenario(const Scenario& scenario, const VerifyOptions& options) {
  scenario.validate();
  options.thresholds.validate();
  Verification result;
  result.scenario = scenario.name;
  result.thresholds = options.thresholds;
  result.passed = true;
  const VerifyThresholds& th = options.thresholds;

  for (LawKind kind : scenario.laws) {
    LawVerification lv;
    lv.kind = kind;
    StepChecker checker(scenario);
    std::vector<Vector6d> v9;
    SimulationOptions sim;
    sim.observer = [&](const StepView& view) {
      lv.steps.push_back(checker(view));
      v9.push_back(view.output.v_c);
    };
    if (options.progress) sim.progress = [&](double t) { options.progress(kind, false, t); };
    try {
      lv.run = simulate_law(scenario, kind, sim);
    } catch (const DegenerateConfiguration& e) {
      lv.run.kind = kind;
      lv.run.completed = false;
      lv.run.stop_reason = e.what();
    }
    for (const StepCheck& c : lv.steps) {
      track_min(lv.paper_min_eigenvalue, c.paper_min_eigenvalue, c);
      track_min(lv.closed_loop_min_eigenvalue, c.closed_loop_min_eigenvalue, c);
      track_max(lv.wdot_ratio, c.wdot_ratio, c);
    }
    const bool any = !lv.steps.empty();
    lv.positive = any && lv.closed_loop_min_eigenvalue.value > th.min_eigenvalue;
    lv.paper_condition = any && lv.paper_min_eigenvalue.value > th.min_eigenvalue;
    lv.wdot_small = any && !(lv.wdot_ratio.value > th.max_wdot_ratio);
    lv.passed = lv.run.completed && lv.positive && lv.wdot_small;
    auto add_reason = [&](const std::string& why) { lv.reason += (lv.reason.empty() ? "" : "; ") + why; };
    if (!lv.positive)
      add_reason("closed-loop lambda_min = " + number(lv.closed_loop_min_eigenvalue.value) + " <= " +
                 number(th.min_eigenvalue) + " at t = " + number(lv.closed_loop_min_eigenvalue.t) + " s");
    if (!lv.wdot_small)
      add_reason("W-dot ratio = " + number(lv.wdot_ratio.value) + " > " + number(th.max_wdot_ratio) + " at t = " +
                 number(lv.wdot_ratio.t) + " s");
    if (!lv.run.completed) add_reason("the run stopped " + lv.run.stop_reason);

    if (options.compare_exact_law && kind == LawKind::kWeightedImageBased) {
      ExactLawComparison cmp;
      std::vector<Vector6d> v8;
      SimulationOptions sim8;
      sim8.exact_weight_rate = true;
      sim8.observer = [&](const StepView& view) { v8.push_back(view.output.v_c); };
      if (options.progress) sim8.progress = [&](double t) { options.progress(kind, true, t); };
      cmp.run = simulate_law(scenario, kind, sim8);
      cmp.compared_steps = static_cast<int>(std::min(v8.size(), v9.size()));
      double sum_sq = 0.0;
      for (int s = 0; s < cmp.compared_steps; ++s) {
        const double gap = (v8[s] - v9[s]).norm();
        const double t = lv.steps[s].t;
        cmp.t.push_back(t);
        cmp.gap.push_back(gap);
        sum_sq += gap * gap;
        if (gap > cmp.max_velocity_gap) {
          cmp.max_velocity_gap = gap;
          cmp.max_velocity_gap_time = t;
        }
        cmp.peak_velocity = std::max(cmp.peak_velocity, v9[s].norm());
      }
      cmp.rms_velocity_gap = cmp.compared_steps > 0 ? std::sqrt(sum_sq / cmp.compared_steps) : 0.0;
      lv.exact = std::move(cmp);
    }
    result.passed = result.passed && lv.passed;
    result.laws.push_back(std::move(lv));
  }
  return result;
}

std::vector<std::filesystem::path> write_verification_plots(const Verification& v, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  std::vector<std::filesystem::path> files;
  auto series_of = [&](auto value) {
    std::vector<Series> series;
    for (const LawVerification& lv : v.laws) {
      Series s;
      s.label = std::string(law_name(lv.kind));
      for (const StepCheck& c : lv.steps) {
        s.x.push_back(c.t);
        const double y = value(c);
        s.y.push_back(std::isfinite(y) ? y : kNaN);
      }
      if (!s.x.empty()) series.push_back(std::move(s));
    }
    return series;
  };
  auto plot = [&](const std::string& file, const std::string& title, const std::string& y_label,
                  std::vector<Series> series, std::optional<double> threshold, bool log_y) {
    if (series.empty()) return;
    Figure fig;
    fig.title = v.scenario + ": " + title;
    fig.x_label = "t [s]";
    fig.y_label = y_label;
    fig.series = std::move(series);
    fig.log_y = log_y;
    if (threshold) fig.horizontal_lines.push_back({*threshold, "threshold"});
    files.push_back(write_png(dir / file, fig));
  };
  plot("closed-loop-eigenvalue.png", "lambda_min of sym(C W L (C W L-hat)^-1)", "lambda_min",
       series_of([](const StepCheck& c) { return c.closed_loop_min_eigenvalue; }), v.thresholds.min_eigenvalue, false);
  plot("paper-eigenvalue.png", "lambda_min of sym(C* W L), C* = (W* L*)^+", "lambda_min",
       series_of([](const StepCheck& c) { return c.paper_min_eigenvalue; }), v.thresholds.min_eigenvalue, false);
  // Log scale: zero ratios (unweighted laws, no error) are sent as gaps.
  plot("wdot-ratio.png", "|(C W L)^-1 C W-dot (s - s*)| / |v|", "ratio",
       series_of([](const StepCheck& c) { return c.wdot_ratio > 0.0 ? c.wdot_ratio : kNaN; }),
       v.thresholds.max_wdot_ratio > 0.0 ? std::optional<double>(v.thresholds.max_wdot_ratio) : std::nullopt, true);
  std::vector<Series> gaps;
  for (const LawVerification& lv : v.laws)
    if (lv.exact && !lv.exact->t.empty()) gaps.push_back({std::string(law_name(lv.kind)), lv.exact->t, lv.exact->gap});
  plot("exact-law-gap.png", "|v (Eq. 8) - v (Eq. 9)|", "|dv| [m/s, rad/s]", std::move(gaps), std::nullopt, false);
  return files;
}

// ---------------------------------------------------------------------------------------------
// Sweeps.

void SweepOptions::validate() const {
  if (samples < 1) throw InvalidInput("samples", "at least 1", std::to_string(samples));
  if (threads < 0) throw InvalidInput("threads", "a count >= 0 (0: all cores)", std::to_string(threads));
  thresholds.validate();
  require_finite("max_amplitude", max_amplitude);
  if (max_amplitude < 0.0) throw InvalidInput("max_amplitude", "a factor >= 0", std::to_string(max_amplitude));
  require_finite("max_direction_angle", max_direction_angle);
  if (max_direction_angle < 0.0)
    throw InvalidInput("max_direction_angle", "an angle >= 0 (rad)", std::to_string(max_direction_angle));
  require_finite("zoom_spread", zoom_spread);
  if (zoom_spread < 0.0 || zoom_spread >= 1.0) throw InvalidInput("zoom_spread", "a number in [0, 1)", std::to_string(zoom_spread));
  require_finite("gain_spread", gain_spread);
  if (gain_spread < 1.0) throw InvalidInput("gain_spread", "a factor >= 1", std::to_string(gain_spread));
  require_finite("shape_min", shape_min);
  require_finite("shape_max", shape_max);
  if (!(shape_min > 0.0) || shape_max < shape_min)
    throw InvalidInput("shape_min", "0 < shape_min <= shape_max", std::to_string(shape_min));
  if (amplitude_bins < 1) throw InvalidInput("amplitude_bins", "at least 1", std::to_string(amplitude_bins));
}

SweepVariant draw_variant(const Scenario& scenario, const SweepOptions& options, int index) {
  // Each sample has its own generator: the same variants whatever the number of threads.
  std::seed_seq seq{options.seed, static_cast<unsigned>(index), 0x5eedu};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  SweepVariant v;
  v.index = index;
  v.amplitude = options.max_amplitude * unit(rng);
  Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
  axis /= std::max(axis.norm(), 1e-12);
  v.direction_rotation = options.max_direction_angle * unit(rng) * axis;
  v.focal_scale = 1.0 + (scenario.zoom.final_focal_scale - 1.0) * (1.0 + options.zoom_spread * (2.0 * unit(rng) - 1.0));
  v.lambda = scenario.lambda * std::exp(std::log(options.gain_spread) * (2.0 * unit(rng) - 1.0));
  v.n = options.shape_min + (options.shape_max - options.shape_min) * unit(rng);
  v.m = options.shape_min + (options.shape_max - options.shape_min) * unit(rng);
  return v;
}

Scenario apply_variant(const Scenario& scenario, const SweepVariant& variant) {
  Scenario s = scenario;
  const Eigen::Matrix3d R = exp_se3((Vector6d() << Eigen::Vector3d::Zero(), variant.direction_rotation).finished()).R;
  for (Perturbation& p : s.perturbations) {
    p.twist.head<3>() = variant.amplitude * (R * p.twist.head<3>());
    p.twist.tail<3>() = variant.amplitude * (R * p.twist.tail<3>());
  }
  s.zoom.final_focal_scale = variant.focal_scale;
  s.lambda = variant.lambda;
  s.shape.n = variant.n;
  s.shape.m = variant.m;
  return s;
}

namespace {

SweepOutcome run_outcome(const Scenario& scenario, LawKind kind, const VerifyThresholds& th) {
  SweepOutcome o;
  StepChecker checker(scenario);
  double min_eig = kInf;
  SimulationOptions sim;
  sim.full_diagnostics = false;
  sim.observer = [&](const StepView& view) {
    const double e = checker(view).closed_loop_min_eigenvalue;
    if (!std::isnan(e)) min_eig = std::min(min_eig, e);
  };
  try {
    const LawRun run = simulate_law(scenario, kind, sim);
    o.completed = run.completed;
    // Back near the reference by the end: within 5 % of the peak deviation (or the settling
    // thresholds, whichever is larger), in position and in orientation.
    o.converged = run.completed &&
                  run.final_position_error <= std::max(scenario.settling.position, 0.05 * run.peak_position_deviation) &&
                  run.final_orientation_error <=
                      std::max(scenario.settling.orientation, 0.05 * run.peak_orientation_deviation);
    o.final_error = run.final_error;
    o.stop_reason = run.stop_reason;
  } catch (const Error& e) {
    o.stop_reason = e.what();
  }
  o.min_eigenvalue = std::isfinite(min_eig) || min_eig < 0.0 ? min_eig : kNaN;
  o.positive = o.completed && min_eig > th.min_eigenvalue && std::isfinite(min_eig);
  return o;
}

void add(SweepFractions& f, const SweepOutcome& o) {
  ++f.samples;
  f.positive += o.positive ? 1.0 : 0.0;
  f.converged += o.converged ? 1.0 : 0.0;
  f.stable += o.positive && o.converged ? 1.0 : 0.0;
}
void normalize(SweepFractions& f) {
  if (f.samples == 0) {
    f.positive = f.converged = f.stable = kNaN;
    return;
  }
  f.positive /= f.samples;
  f.converged /= f.samples;
  f.stable /= f.samples;
}

}  // namespace

SweepResult run_sweep(const Scenario& scenario, const SweepOptions& options) {
  scenario.validate();
  options.validate();
  SweepResult result;
  result.scenario = scenario.name;
  result.laws = scenario.laws;
  result.samples.resize(static_cast<std::size_t>(options.samples));
  for (int i = 0; i < options.samples; ++i) result.samples[i].variant = draw_variant(scenario, options, i);

  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, options.samples);
  std::atomic<int> next{0}, done{0};
  std::mutex error_mutex;
  std::string first_error;
  auto worker = [&] {
    for (int i = next++; i < options.samples; i = next++) {
      SweepSample& sample = result.samples[i];
      try {
        const Scenario variant = apply_variant(scenario, sample.variant);
        for (LawKind kind : scenario.laws) sample.outcomes.push_back(run_outcome(variant, kind, options.thresholds));
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (first_error.empty()) first_error = "sample " + std::to_string(i) + ": " + e.what();
      }
      ++done;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  while (done.load() < options.samples) {
    if (options.progress) options.progress(done.load(), options.samples);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::thread& t : pool) t.join();
  if (options.progress) options.progress(options.samples, options.samples);
  if (!first_error.empty()) throw InvalidInput("sweep", "variants that can be simulated", first_error);

  const std::size_t laws = scenario.laws.size();
  const int bins = options.amplitude_bins;
  for (int b = 0; b <= bins; ++b) result.bin_edges.push_back(options.max_amplitude * b / bins);
  result.overall.assign(laws, {});
  result.by_amplitude.assign(laws, std::vector<SweepFractions>(static_cast<std::size_t>(bins)));
  for (const SweepSample& s : result.samples) {
    int bin = options.max_amplitude > 0.0 ? static_cast<int>(s.variant.amplitude / options.max_amplitude * bins) : 0;
    bin = std::clamp(bin, 0, bins - 1);
    for (std::size_t l = 0; l < laws; ++l) {
      add(result.overall[l], s.outcomes[l]);
      add(result.by_amplitude[l][static_cast<std::size_t>(bin)], s.outcomes[l]);
    }
  }
  for (std::size_t l = 0; l < laws; ++l) {
    normalize(result.overall[l]);
    for (SweepFractions& f : result.by_amplitude[l]) normalize(f);
  }
  return result;
}

namespace {
// A CSV field body: double quotes doubled.
std::string quoted(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out;
}
}  // namespace

std::vector<std::filesystem::path> write_sweep_csv(const SweepResult& r, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  const std::filesystem::path samples = dir / "sweep.csv", bins = dir / "sweep-by-amplitude.csv";
  std::ofstream out(samples);
  if (!out) throw InvalidInput(samples.string(), "a writable CSV file", "cannot open it");
  out.precision(10);
  out << "sample,law,amplitude,direction_angle,focal_scale,lambda,n,m,completed,positive,converged,min_eigenvalue,"
         "final_error,stop_reason\n";
  for (const SweepSample& s : r.samples)
    for (std::size_t l = 0; l < r.laws.size(); ++l) {
      const SweepOutcome& o = s.outcomes[l];
      out << s.variant.index << ',' << law_name(r.laws[l]) << ',' << s.variant.amplitude << ','
          << s.variant.direction_rotation.norm() << ',' << s.variant.focal_scale << ',' << s.variant.lambda << ','
          << s.variant.n << ',' << s.variant.m << ',' << o.completed << ',' << o.positive << ',' << o.converged
          << ',' << o.min_eigenvalue << ',' << o.final_error << ",\"" << quoted(o.stop_reason) << "\"\n";
    }
  std::ofstream table(bins);
  if (!table) throw InvalidInput(bins.string(), "a writable CSV file", "cannot open it");
  table << "law,amplitude_min,amplitude_max,samples,positive,converged,stable\n";
  for (std::size_t l = 0; l < r.laws.size(); ++l)
    for (std::size_t b = 0; b < r.by_amplitude[l].size(); ++b) {
      const SweepFractions& f = r.by_amplitude[l][b];
      table << law_name(r.laws[l]) << ',' << r.bin_edges[b] << ',' << r.bin_edges[b + 1] << ',' << f.samples << ','
            << f.positive << ',' << f.converged << ',' << f.stable << '\n';
    }
  return {samples, bins};
}

std::filesystem::path write_sweep_plot(const SweepResult& r, const std::filesystem::path& dir) {
  Figure fig;
  fig.title = r.scenario + ": stable (positive and converged) fraction against the perturbation amplitude";
  fig.x_label = "perturbation amplitude (factor on the scenario's twist)";
  fig.y_label = "fraction of variants";
  fig.y_range = std::pair{-0.02, 1.02};
  fig.commands.push_back("set key bottom left");
  for (std::size_t l = 0; l < r.laws.size(); ++l) {
    Series s;
    s.label = std::string(law_name(r.laws[l]));
    s.style = "linespoints lw 2 pt 7";
    for (std::size_t b = 0; b < r.by_amplitude[l].size(); ++b) {
      s.x.push_back(0.5 * (r.bin_edges[b] + r.bin_edges[b + 1]));
      s.y.push_back(r.by_amplitude[l][b].stable);
    }
    fig.series.push_back(std::move(s));
  }
  return write_png(dir / "sweep-stability.png", fig);
}

}  // namespace wvs::analysis
