#pragma once
// The progress the long commands of the wvs program print on stderr. On a terminal, one line
// rewritten in place (carriage returns) and cleared at the end; anywhere else (a log file, a pipe,
// CI) nothing while the work runs and one summary line at the end, so that a log does not fill
// with thousands of rewritten lines.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <set>
#include <string>
#include <utility>

namespace wvs::detail {

/// Whether stderr is a terminal (where a line rewritten in place reads as one line).
inline bool stderr_is_terminal() { return ::isatty(::fileno(stderr)) == 1; }

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// "<law> <phase> t = <t> / <duration> s" for the closed-loop runs of `wvs simulate` and `wvs verify`.
/// On a terminal: silent during the first half second (short runs print nothing), cleared by
/// finish(). Otherwise: finish() prints "wvs <command>: <runs> closed-loop runs of <duration> s in <s> s".
class ProgressLine {
 public:
  ProgressLine(double duration_s, std::string command, bool terminal = stderr_is_terminal())
      : duration_s_(duration_s), command_(std::move(command)), terminal_(terminal) {}

  void update(const std::string& law, const char* phase, double t) {
    runs_.insert(law + " " + phase);
    if (!terminal_ || std::chrono::steady_clock::now() - start_ < std::chrono::milliseconds(500)) return;
    printed_ = true;
    std::fprintf(stderr, "\r%-30s %-7s t = %7.3f / %g s", law.c_str(), phase, t, duration_s_);
    std::fflush(stderr);
  }

  void finish() const {
    if (terminal_) {
      if (printed_) std::fprintf(stderr, "\r%70s\r", "");
      return;
    }
    if (!runs_.empty())
      std::fprintf(stderr, "wvs %s: %zu closed-loop runs of %g s in %.1f s\n", command_.c_str(), runs_.size(), duration_s_,
                   seconds_since(start_));
  }

 private:
  double duration_s_;
  std::string command_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::set<std::string> runs_;
  bool printed_ = false;
};

/// "<what>: <done> / <total> <unit>" for the sweeps, margins and basin tuning: on a terminal,
/// rewritten in place and cleared when done; otherwise one line when done().
class ProgressCount {
 public:
  ProgressCount(std::string what, std::string unit, bool terminal = stderr_is_terminal())
      : what_(std::move(what)), unit_(std::move(unit)), terminal_(terminal) {}

  void update(int done, int total) {
    done_ = done;
    total_ = total;
    if (!terminal_) return;
    printed_ = true;
    std::fprintf(stderr, "\r%s: %d / %d %s", what_.c_str(), done, total, unit_.c_str());
    std::fflush(stderr);
  }

  void finish() const {
    if (terminal_) {
      if (printed_) std::fprintf(stderr, "\r%70s\r", "");
      return;
    }
    if (total_ > 0) std::fprintf(stderr, "%s: %d %s in %.1f s\n", what_.c_str(), done_, unit_.c_str(), seconds_since(start_));
  }

 private:
  std::string what_;
  std::string unit_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  int done_ = 0;
  int total_ = 0;
  bool printed_ = false;
};

}  // namespace wvs::detail
