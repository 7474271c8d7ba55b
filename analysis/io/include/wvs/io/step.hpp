#pragma once
/// @file step.hpp
/// One iteration of a control law from a JSON request: the contract of `wvs step` (README).

#include <nlohmann/json.hpp>

namespace wvs {

/// Evaluates one iteration of the law described by `request` and returns the response
/// `{"velocity": [6], "weights": [n], "error": [...], "task_error": [6], "diagnostics": {...}}`.
/// @throws wvs::InvalidInput naming the field (e.g. "points[2].Z") for a missing field, an
///   unknown key, a wrong size or type, NaN, Z <= 0, a K that is not invertible, an unknown method.
/// @throws wvs::InsufficientFeatures if fewer points carry weight than the law needs.
nlohmann::json evaluate_step(const nlohmann::json& request);

/// Parses JSON text; @throws wvs::InvalidInput("input", ...) if it is malformed.
nlohmann::json parse_json(const std::string& text);

}  // namespace wvs
