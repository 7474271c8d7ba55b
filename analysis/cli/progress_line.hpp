#pragma once
// The progress line `wvs simulate` and `wvs verify` print on stderr during long runs.

#include <chrono>
#include <cstdio>
#include <string>

namespace wvs::detail {

/// "<law> <phase> t = <t> / <duration> s" on stderr, rewritten in place; silent during the first
/// half second (short runs print nothing), cleared by finish() if anything was printed.
class ProgressLine {
 public:
  explicit ProgressLine(double duration_s) : duration_s_(duration_s) {}

  void update(const std::string& law, const char* phase, double t) {
    if (std::chrono::steady_clock::now() - start_ < std::chrono::milliseconds(500)) return;
    printed_ = true;
    std::fprintf(stderr, "\r%-20s %-7s t = %7.3f / %g s", law.c_str(), phase, t, duration_s_);
    std::fflush(stderr);
  }

  void finish() const {
    if (printed_) std::fprintf(stderr, "\r%60s\r", "");
  }

 private:
  double duration_s_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  bool printed_ = false;
};

}  // namespace wvs::detail
