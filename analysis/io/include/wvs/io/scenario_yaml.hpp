#pragma once
/// @file scenario_yaml.hpp
/// Reading a scenario (wvs/simulation/scenario.hpp) from a YAML file (docs/simulate.md lists the
/// keys). Every error names the first bad field ("perturbations[1].duration", "object.points",
/// an unknown key...).

#include <filesystem>
#include <string>

#include "wvs/simulation/scenario.hpp"

namespace wvs {

/// Parses and validates a scenario from YAML text. `source` names the text in messages.
/// @throws wvs::InvalidInput naming the field (an unknown key, a missing required field, a value
///   of the wrong type or out of range); a YAML syntax error is reported with its line.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source = "scenario");

/// Reads and parses a scenario file; the scenario's name defaults to the file's stem.
/// @throws wvs::InvalidInput if the file cannot be read, or as parse_scenario.
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace wvs
