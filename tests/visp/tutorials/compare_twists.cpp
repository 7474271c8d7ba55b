// Compares the twists the tutorials print, one line per iteration: "k vx vy vz wx wy wz".
//   compare_twists agree OURS THEIRS TOLERANCE
//     exit 0 iff both have the same iterations and at each, max_i |ours_i - theirs_i| / (1 + |theirs|)
//     <= TOLERANCE; prints the worst.
//   compare_twists continuity AT_DT AT_DT_OVER_10 MIN_RATIO MAX_RATIO
//     the largest change of the twist between two iterations at dt over the same at dt/10 (about 10:
//     continuous; about 1: it jumps); exit 0 iff MIN_RATIO <= ratio <= MAX_RATIO.
// Exit 2 (one line on stderr) if a file cannot be read or is malformed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Twist = std::array<double, 6>;

[[noreturn]] void fail_input(const std::string& message) {
  std::fprintf(stderr, "compare_twists: error: %s\n", message.c_str());
  std::exit(2);
}

std::vector<Twist> read_twists(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail_input(path + ": cannot be read");
  std::vector<Twist> twists;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    unsigned k = 0;
    Twist v{};
    if (!(fields >> k) || k != twists.size()) fail_input(path + ": line " + std::to_string(twists.size() + 1) + ": expected iteration " + std::to_string(twists.size()));
    for (double& x : v)
      if (!(fields >> x) || !std::isfinite(x)) fail_input(path + ": line " + std::to_string(twists.size() + 1) + ": expected six finite numbers");
    twists.push_back(v);
  }
  if (twists.size() < 2) fail_input(path + ": expected at least two iterations");
  return twists;
}

double norm(const Twist& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double largest_step(const std::vector<Twist>& twists) {
  double largest = 0.0;
  for (size_t k = 1; k < twists.size(); ++k) {
    Twist d;
    for (size_t i = 0; i < 6; ++i) d[i] = twists[k][i] - twists[k - 1][i];
    largest = std::max(largest, norm(d));
  }
  return largest;
}

double number(const char* text) {
  char* end = nullptr;
  const double x = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(x)) fail_input(std::string("expected a number, got '") + text + "'");
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "agree" && argc == 5) {
    const auto ours = read_twists(argv[2]), theirs = read_twists(argv[3]);
    const double tolerance = number(argv[4]);
    if (ours.size() != theirs.size()) {
      std::printf("iterations differ: %zu against %zu\n", ours.size(), theirs.size());
      return 1;
    }
    double worst = 0.0;
    size_t at = 0;
    for (size_t k = 0; k < ours.size(); ++k)
      for (size_t i = 0; i < 6; ++i) {
        const double error = std::fabs(ours[k][i] - theirs[k][i]) / (1.0 + norm(theirs[k]));
        if (error > worst) worst = error, at = k;
      }
    std::printf("%zu iterations, worst relative difference %.3g at iteration %zu (tolerance %.3g)\n", ours.size(), worst,
                at, tolerance);
    return worst <= tolerance ? 0 : 1;
  }
  if (mode == "continuity" && argc == 6) {
    const double at_dt = largest_step(read_twists(argv[2])), at_dt_10 = largest_step(read_twists(argv[3]));
    const double low = number(argv[4]), high = number(argv[5]);
    const double ratio = at_dt / at_dt_10;
    std::printf("largest step %.6g at dt, %.6g at dt/10: ratio %.4g (expected in [%g, %g])\n", at_dt, at_dt_10, ratio,
                low, high);
    return ratio >= low && ratio <= high ? 0 : 1;
  }
  fail_input("usage: compare_twists agree OURS THEIRS TOLERANCE | continuity AT_DT AT_DT_OVER_10 MIN_RATIO MAX_RATIO");
}
