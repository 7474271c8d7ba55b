#pragma once
/// @file check.hpp
/// The one place that turns bad caller input into wvs::InvalidInput and formats numbers for
/// messages and text files. Strings are built only on failure, so the checks cost nothing on the
/// hot path. Used by core/ and analysis/ alike (implementation details: namespace wvs::detail).

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "wvs/errors.hpp"

namespace wvs::detail {

/// The values a result holds for "not computed" (NaN) and "unbounded" (infinity), defined once so
/// that sources compiled in one unity batch (cmake/WvsHelpers.cmake) share them.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// How `format_number` writes a double; each is the printf conversion of the same letter.
enum class NumberStyle {
  kGeneral,     ///< %.*g: `precision` significant digits, shortest of fixed and scientific
  kFixed,       ///< %.*f: `precision` digits after the point
  kScientific,  ///< %.*e: `precision` digits after the point of the mantissa
};

/// x as printf would write it with that style and precision ("nan", "inf" and "-inf" included),
/// for tables, titles and files with a fixed number of digits.
inline std::string format_number(double x, int precision, NumberStyle style = NumberStyle::kGeneral) {
  const std::chars_format format = style == NumberStyle::kGeneral ? std::chars_format::general
                                   : style == NumberStyle::kFixed ? std::chars_format::fixed
                                                                  : std::chars_format::scientific;
  // The longest %.*f of a double: a sign, 309 integer digits (1e308), the point and the digits
  // after it; to_chars cannot run out of room in that buffer.
  std::string out(312 + static_cast<std::size_t>(precision < 0 ? 0 : precision), '\0');
  const auto result = std::to_chars(out.data(), out.data() + out.size(), x, format, precision);
  assert(result.ec == std::errc());
  out.resize(static_cast<std::size_t>(result.ptr - out.data()));
  return out;
}

/// THE number formatter of every message (errors, statuses, reasons) and of numbers a user types
/// again (a command line written into a file): the shortest text that reads back as the same
/// double ("-1", "0.1", "1e-07", not "-1.000000" or "0.10000000000000001"; "nan", "inf", "-inf").
inline std::string to_text(double x) {
  char buffer[32];  // the longest shortest form of a double is 24 characters ("-2.2250738585072014e-308")
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  assert(result.ec == std::errc());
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
