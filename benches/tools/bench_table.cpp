// bench_table: Google Benchmark JSON (one or more files) -> markdown tables on stdout.
//
//   bench_table [--machine "text"] results1.json [results2.json ...]
//
// Per benchmark it takes the median over the repetitions (the aggregate "median" if present,
// else the median of the iteration runs), in CPU time. It prints:
//   - the laws: one row per law / L-hat / diagnostics, one column per n (microseconds per
//     iteration), and the exponent a of the cost t ~ n^a, the least-squares slope of log t on
//     log n (over all n, and over n >= 64 where the constant overhead no longer dominates);
//   - vpServo against wvs's classic IBVS: the ratio of the medians, and the ratio measured side by
//     side in alternation within one benchmark (counters wvs_lean_speedup, wvs_full_speedup);
//   - the targets of issue 7, each with its measured value and met / MISSED;
//   - every other benchmark (weight, invariant space, simulation, ...).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

struct Result {
  double cpu_us = NAN;  ///< median CPU time per iteration, microseconds
  std::map<std::string, double> counters;  ///< medians
  std::string error;
};

double to_microseconds(double t, const std::string& unit) {
  if (unit == "ns") return t * 1e-3;
  if (unit == "ms") return t * 1e3;
  if (unit == "s") return t * 1e6;
  return t;  // "us"
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t k = v.size() / 2;
  return v.size() % 2 == 1 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

const std::set<std::string> kNonCounters = {
    "name",         "family_index", "per_family_instance_index", "run_name", "run_type",   "repetitions",
    "repetition_index", "threads",  "iterations",    "real_time",  "cpu_time",   "time_unit",
    "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "items_per_second", "bytes_per_second",
    "label"};

/// Google Benchmark writes a counter that is not finite (the coefficient of variation of a counter
/// whose mean is 0, a NaN counter) as a bare NaN or inf, which is not JSON: such values become null
/// (not a number: not read as a counter).
std::string nonfinite_as_null(const std::string& text) {
  static const std::regex kNonFinite(R"((:\s*)-?(nan|NaN|inf|Inf|infinity|Infinity)(\s*[,}\]]))");
  return std::regex_replace(text, kNonFinite, "$1null$3");
}

/// Reads every file; results by run name, in the order the benchmarks were registered.
std::vector<std::pair<std::string, Result>> read_results(const std::vector<std::string>& files) {
  struct Samples {
    std::vector<double> cpu_us;
    std::map<std::string, std::vector<double>> counters;
    std::optional<double> median_cpu_us;
    std::map<std::string, double> median_counters;
    std::string error;
  };
  std::vector<std::string> order;
  std::map<std::string, Samples> samples;
  // The registration order of the benchmarks (file, family, instance), which
  // --benchmark_enable_random_interleaving does not keep in the file.
  std::map<std::string, std::tuple<std::size_t, long, long>> registered;
  for (std::size_t f = 0; f < files.size(); ++f) {
    const std::string& file = files[f];
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file);
    std::ostringstream text;
    text << in.rdbuf();
    const nlohmann::json doc = nlohmann::json::parse(nonfinite_as_null(text.str()));
    for (const auto& b : doc.at("benchmarks")) {
      const std::string run_name = b.value("run_name", b.at("name").get<std::string>());
      if (!samples.count(run_name)) {
        order.push_back(run_name);
        registered[run_name] = {f, b.value("family_index", 0L), b.value("per_family_instance_index", 0L)};
      }
      Samples& s = samples[run_name];
      if (b.value("error_occurred", false)) {
        s.error = b.value("error_message", "error");
        continue;
      }
      const std::string unit = b.value("time_unit", "ns");
      const bool aggregate = b.value("run_type", "iteration") == "aggregate";
      if (aggregate && b.value("aggregate_name", "") != "median") continue;
      const double cpu = to_microseconds(b.at("cpu_time").get<double>(), unit);
      if (aggregate) s.median_cpu_us = cpu; else s.cpu_us.push_back(cpu);
      for (const auto& [key, value] : b.items()) {
        if (kNonCounters.count(key) || !value.is_number()) continue;
        if (aggregate) s.median_counters[key] = value.get<double>(); else s.counters[key].push_back(value.get<double>());
      }
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [&registered](const std::string& a, const std::string& b) { return registered[a] < registered[b]; });
  std::vector<std::pair<std::string, Result>> out;
  for (const auto& name : order) {
    const Samples& s = samples[name];
    Result r;
    r.error = s.error;
    r.cpu_us = s.median_cpu_us ? *s.median_cpu_us : median(s.cpu_us);
    if (!s.median_counters.empty()) r.counters = s.median_counters;
    else for (const auto& [key, values] : s.counters) r.counters[key] = median(values);
    out.emplace_back(name, r);
  }
  return out;
}

std::string fmt(double x, int significant = 3) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream os;
  os.precision(significant);
  if (std::abs(x) >= std::pow(10.0, significant)) os << std::fixed << std::setprecision(0) << x;
  else os << x;
  return os.str();
}

/// Least-squares slope of log t on log n.
double exponent(const std::vector<std::pair<int, double>>& points, int n_min) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (const auto& [n, t] : points) {
    if (n < n_min || !(t > 0.0)) continue;
    const double x = std::log(double(n)), y = std::log(t);
    sx += x; sy += y; sxx += x * x; sxy += x * y; ++k;
  }
  if (k < 2) return NAN;
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

/// "law/L:x/diag:y/n:16" -> ("law/L:x/diag:y", 16); no "/n:" -> nullopt.
std::optional<std::pair<std::string, int>> split_n(const std::string& name) {
  const auto pos = name.rfind("/n:");
  if (pos == std::string::npos) return std::nullopt;
  try {
    return std::make_pair(name.substr(0, pos), std::stoi(name.substr(pos + 3)));
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string machine;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--machine" && i + 1 < argc) machine = argv[++i];
    else if (arg == "-h" || arg == "--help") {
      std::cout << "usage: bench_table [--machine text] results.json...\n";
      return 0;
    } else files.push_back(arg);
  }
  if (files.empty()) {
    std::cerr << "bench_table: no JSON file given (usage: bench_table [--machine text] results.json...)\n";
    return 2;
  }
  std::vector<std::pair<std::string, Result>> results;
  try {
    results = read_results(files);
  } catch (const std::exception& e) {
    std::cerr << "bench_table: " << e.what() << "\n";
    return 1;
  }
  std::map<std::string, Result> by_name(results.begin(), results.end());
  const auto find = [&](const std::string& name) -> const Result* {
    const auto it = by_name.find(name);
    return it == by_name.end() || !it->second.error.empty() ? nullptr : &it->second;
  };

  if (!machine.empty()) std::cout << "Machine: " << machine << "\n\n";
  std::cout << "Median CPU time over the repetitions, microseconds per iteration.\n\n";

  // Families indexed by n.
  std::vector<std::string> family_order;
  std::map<std::string, std::map<int, double>> families;
  std::set<int> sizes;
  for (const auto& [name, r] : results) {
    const auto split = split_n(name);
    if (!split || !r.error.empty()) continue;
    if (!families.count(split->first)) family_order.push_back(split->first);
    families[split->first][split->second] = r.cpu_us;
    sizes.insert(split->second);
  }

  // 1. Laws and other families in n.
  std::cout << "## Cost against the number of points n\n\n| benchmark |";
  for (int n : sizes) std::cout << " n = " << n << " |";
  std::cout << " exponent (all n) | exponent (n >= 64) |\n|---|";
  for (size_t k = 0; k < sizes.size(); ++k) std::cout << "---:|";
  std::cout << "---:|---:|\n";
  for (const auto& family : family_order) {
    std::cout << "| " << family << " |";
    std::vector<std::pair<int, double>> points;
    for (int n : sizes) {
      const auto it = families[family].find(n);
      std::cout << " " << (it == families[family].end() ? "-" : fmt(it->second)) << " |";
      if (it != families[family].end()) points.emplace_back(n, it->second);
    }
    std::cout << " " << fmt(exponent(points, 0), 2) << " | " << fmt(exponent(points, 64), 2) << " |\n";
  }

  // 2. vpServo.
  bool any_visp = false;
  for (const char* L : {"current", "desired"}) {
    for (int n : sizes) {
      const std::string suffix = std::string("/L:") + L;
      const Result* visp = find("visp-vpServo" + suffix + "/n:" + std::to_string(n));
      if (visp == nullptr) continue;
      if (!any_visp) {
        std::cout << "\n## ViSP's vpServo against wvs's classic IBVS (same inputs, same program)\n\n"
                     "Ratio = t(vpServo) / t(wvs). \"separate\": ratio of the medians of the two benchmarks; "
                     "\"side by side\": measured in alternation inside the vpServo benchmark (best of five rounds).\n\n"
                     "| L-hat | n | vpServo (us) | wvs lean (us) | wvs full (us) | ratio lean, separate | ratio full, separate "
                     "| ratio lean, side by side | ratio full, side by side |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        any_visp = true;
      }
      const Result* lean = find("ibvs" + suffix + "/diag:lean/n:" + std::to_string(n));
      const Result* full = find("ibvs" + suffix + "/diag:full/n:" + std::to_string(n));
      const auto counter = [&](const char* key) {
        const auto it = visp->counters.find(key);
        return it == visp->counters.end() ? NAN : it->second;
      };
      std::cout << "| " << L << " | " << n << " | " << fmt(visp->cpu_us) << " | " << (lean ? fmt(lean->cpu_us) : "-")
                << " | " << (full ? fmt(full->cpu_us) : "-") << " | "
                << (lean ? fmt(visp->cpu_us / lean->cpu_us) : "-") << " | "
                << (full ? fmt(visp->cpu_us / full->cpu_us) : "-") << " | " << fmt(counter("wvs_lean_speedup")) << " | "
                << fmt(counter("wvs_full_speedup")) << " |\n";
    }
  }

  // 3. Targets.
  std::cout << "\n## Targets (issue 7)\n\n| target | measured | |\n|---|---|---|\n";
  const auto row = [](const std::string& what, const std::string& value, bool met) {
    std::cout << "| " << what << " | " << value << " | " << (met ? "met" : "MISSED") << " |\n";
  };
  for (int n : {4, 256}) {
    const Result* visp = find("visp-vpServo/L:current/n:" + std::to_string(n));
    if (visp == nullptr) continue;
    for (const char* diag : {"lean", "full"}) {
      const auto it = visp->counters.find(std::string("wvs_") + diag + "_speedup");
      if (it == visp->counters.end()) continue;
      row("classic IBVS (L current, diag " + std::string(diag) + ") >= 20x faster than vpServo at n = " +
              std::to_string(n),
          fmt(it->second) + "x (side by side)", it->second >= 20.0);
    }
  }
  for (const char* L : {"current", "desired"})
    for (const char* diag : {"lean", "full"})
      for (const auto& [n, limit] : {std::pair{4, 1.0}, std::pair{256, 30.0}}) {
        const Result* r = find(std::string("weighted-invariant/L:") + L + "/diag:" + diag + "/n:" + std::to_string(n));
        if (r == nullptr) continue;
        row(std::string("weighted invariant (L ") + L + ", diag " + diag + ") <= " + fmt(limit) + " us at n = " +
                std::to_string(n),
            fmt(r->cpu_us) + " us", r->cpu_us <= limit);
      }
  for (const auto& family : family_order) {
    if (family.rfind("visp", 0) == 0 || family.find("/diag:") == std::string::npos) continue;
    std::vector<std::pair<int, double>> points(families[family].begin(), families[family].end());
    const double a = exponent(points, 64);
    row("cost linear in n: " + family, "exponent " + fmt(a, 2) + " (n >= 64)", a < 1.15);
  }

  // 4. The rest.
  bool header = false;
  for (const auto& [name, r] : results) {
    if (split_n(name) && r.error.empty()) continue;
    if (!header) {
      std::cout << "\n## Other benchmarks\n\n| benchmark | CPU time (us) | counters |\n|---|---:|---|\n";
      header = true;
    }
    std::cout << "| " << name << " | " << (r.error.empty() ? fmt(r.cpu_us) : "error: " + r.error) << " | ";
    bool first = true;
    for (const auto& [key, value] : r.counters) {
      std::cout << (first ? "" : ", ") << key << " = " << fmt(value);
      first = false;
    }
    std::cout << " |\n";
  }
  return 0;
}
