#pragma once
// What every fuzz target accepts as the answer to bad input: a typed wvs error (the contract of
// the README's "Bad input" section). Anything else escaping the parser (std::out_of_range from a
// stod, nlohmann's own exceptions, a bad_alloc from a size read off the input) aborts the target,
// and libFuzzer records the input as a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "wvs/errors.hpp"

namespace wvs::fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `f`; a wvs::Error is the expected answer to bad input and is swallowed.
template <typename F>
void expect_typed_errors_only(F&& f) {
  try {
    f();
  } catch (const wvs::Error&) {
  }
}

}  // namespace wvs::fuzz
