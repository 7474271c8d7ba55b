#pragma once
/// @file check.hpp
/// The one place that turns bad caller input into wvs::InvalidInput and formats numbers for
/// messages and text files. Strings are built only on failure, so the checks cost nothing on the
/// hot path. Used by core/ and analysis/ alike (implementation details: namespace wvs::detail).

#include <charconv>
#include <cmath>
#include <string>

#include "wvs/errors.hpp"

namespace wvs::detail {

/// How `format_number` writes a double; each is the printf conversion of the same letter.
enum class NumberStyle {
  kGeneral,     ///< %.*g: `precision` significant digits, shortest of fixed and scientific
  kFixed,       ///< %.*f: `precision` digits after the point
  kScientific,  ///< %.*e: `precision` digits after the point of the mantissa
};

/// x as printf would write it with that style and precision ("nan", "inf" and "-inf" included).
/// Every number formatter of wvs goes through here.
inline std::string format_number(double x, int precision, NumberStyle style = NumberStyle::kGeneral) {
  const std::chars_format format = style == NumberStyle::kGeneral ? std::chars_format::general
                                   : style == NumberStyle::kFixed ? std::chars_format::fixed
                                                                  : std::chars_format::scientific;
  // 350 characters: the longest %.17f of a double (1e308 has 309 integer digits).
  char buffer[350];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x, format, precision);
  if (result.ec != std::errc()) return std::to_string(x);
  return std::string(buffer, result.ptr);
}

/// x with 17 significant digits (enough to read the same double back), for error messages.
inline std::string to_text(double x) { return format_number(x, 17); }

/// The shortest text that reads back as the same double ("0.1", not "0.10000000000000001"), for
/// numbers a user types again (a command line written into a file).
inline std::string shortest_text(double x) {
  char buffer[32];  // the longest shortest form of a double is 24 characters ("-2.2250738585072014e-308")
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  if (result.ec != std::errc()) return to_text(x);
  return std::string(buffer, result.ptr);
}

[[noreturn]] inline void throw_not_finite(const std::string& field, double x) {
  throw InvalidInput(field, "a finite number", to_text(x));
}
[[noreturn]] inline void throw_not_positive(const std::string& field, double x) {
  throw InvalidInput(field, "a positive number", to_text(x));
}

/// @throws wvs::InvalidInput("field", "a finite number", x) if x is NaN or infinite.
inline void require_finite(const char* field, double x) {
  if (!std::isfinite(x)) throw_not_finite(field, x);
}
inline void require_finite(const std::string& field, double x) {
  if (!std::isfinite(x)) throw_not_finite(field, x);
}

inline void require_positive(const char* field, double x) {
  require_finite(field, x);
  if (!(x > 0.0)) throw_not_positive(field, x);
}
inline void require_positive(const std::string& field, double x) {
  require_finite(field, x);
  if (!(x > 0.0)) throw_not_positive(field, x);
}

/// "points[i].Z"
inline std::string indexed(const char* array, int i, const char* member) {
  return std::string(array) + "[" + std::to_string(i) + "]." + member;
}

}  // namespace wvs::detail
