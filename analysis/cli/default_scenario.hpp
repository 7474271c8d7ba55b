#pragma once
// The scenario `wvs simulate` and `wvs verify` run without an argument.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "wvs/errors.hpp"

namespace wvs::detail {

/// scenarios/paper-zoom.yaml under WVS_SOURCE_DIR (the environment variable, then the source tree
/// this program was built from), or in a scenarios/ folder next to the program or its share/wvs.
/// @throws wvs::InvalidInput naming `argument` if none exists.
inline std::filesystem::path default_scenario(const std::string& argument) {
  namespace fs = std::filesystem;
  const fs::path relative = fs::path("scenarios") / "paper-zoom.yaml";
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("WVS_SOURCE_DIR")) candidates.push_back(fs::path(dir) / relative);
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    candidates.push_back(self.parent_path() / relative);
    candidates.push_back(self.parent_path().parent_path() / "share" / "wvs" / relative);
  }
  candidates.push_back(fs::path(WVS_SOURCE_DIR) / relative);
  for (const auto& candidate : candidates)
    if (fs::exists(candidate)) return candidate;
  throw InvalidInput(argument, "a scenario file (scenarios/paper-zoom.yaml not found; set WVS_SOURCE_DIR)", "none");
}

}  // namespace wvs::detail
