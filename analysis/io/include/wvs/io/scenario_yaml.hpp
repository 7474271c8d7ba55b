#pragma once
/// @file scenario_yaml.hpp
/// Reading a scenario (wvs/simulation/scenario.hpp) from a YAML file (docs/simulate.md lists the
/// keys). Every error names the first bad field ("perturbations[1].duration", "object.points",
/// an unknown key...).

#include <cstddef>
#include <filesystem>
#include <string>

#include "wvs/simulation/scenario.hpp"

namespace wvs {

/// What a scenario may hold, checked before its tree is built (docs/simulate.md, "What the reader
/// accepts"). The shipped scenarios are 3 KB deep of 4 with 8 points: each bound is far above what
/// a scenario needs and far below what a machine runs out of.
struct ScenarioLimits {
  /// Bytes of the text (a file, standard input, a Python string or dict).
  static constexpr std::size_t kMaxBytes = std::size_t{1} << 20;
  /// Maps and lists inside one another (the root map is depth 1; `perturbations[0].twist` is 3).
  static constexpr int kMaxDepth = 16;
  /// Points of `object.points` (each one is projected at every step of every law).
  static constexpr std::size_t kMaxPoints = 10000;
};

/// Parses and validates a scenario from YAML text. `source` names the text in messages.
/// @throws wvs::InvalidInput naming the field (an unknown key, a missing required field, a value
///   of the wrong type or out of range); a YAML syntax error is reported with its line, and so is
///   what no scenario needs: an anchor, an alias, a merge key (`<<`), an explicit tag, a key that
///   is not a plain word, a key twice in one map, a second document, and anything beyond
///   ScenarioLimits.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source = "scenario");

/// Reads and parses a scenario file; the scenario's name defaults to the file's stem.
/// @throws wvs::InvalidInput if the file cannot be read, or as parse_scenario.
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace wvs
