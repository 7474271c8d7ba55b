#pragma once
/// @file step.hpp
/// One iteration of a control law from a JSON request: the contract of `wvs step` (README).

#include <cstddef>
#include <istream>
#include <string>

#include <nlohmann/json.hpp>

namespace wvs {

/// What a `wvs step` request may hold, checked while it is read (README, `wvs step`). A request of
/// 10^4 points is about 1 MB; the law's memory is linear in the number of points.
struct RequestLimits {
  /// Bytes of the request's text (a file, standard input, a Python string).
  static constexpr std::size_t kMaxBytes = std::size_t{16} << 20;
  /// Objects and arrays inside one another (`interaction_matrix[i][j]` is depth 3).
  static constexpr int kMaxDepth = 16;
  /// Entries of "points".
  static constexpr std::size_t kMaxPoints = 100000;
};

/// Evaluates one iteration of the law described by `request` and returns the response
/// `{"velocity": [6], "weights": [n], "error": [...], "task_error": [6], "diagnostics": {...}}`.
/// @throws wvs::InvalidInput naming the field (e.g. "points[2].Z") for a missing field, an
///   unknown key, a wrong size or type, NaN, Z <= 0, a K that is not invertible, an unknown method.
///   More than RequestLimits::kMaxPoints points is refused ("points").
/// @throws wvs::InsufficientFeatures if fewer points carry weight than the law needs.
nlohmann::json evaluate_step(const nlohmann::json& request);

/// Parses JSON text; @throws wvs::InvalidInput("input", ...) if it is malformed, longer than
/// RequestLimits::kMaxBytes or nested deeper than RequestLimits::kMaxDepth.
nlohmann::json parse_json(const std::string& text);

/// Reads a request's text from `in` (at most RequestLimits::kMaxBytes are read) and parses it.
/// @throws wvs::InvalidInput as parse_json; `source` names the stream if it cannot be read.
nlohmann::json read_request(std::istream& in, const std::string& source);

}  // namespace wvs
