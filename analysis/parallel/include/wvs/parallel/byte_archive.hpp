#pragma once
/// @file byte_archive.hpp
/// The bytes one indexed run sends to the others (runs.hpp): numbers copied bit for bit, so that
/// a result gathered from another process is the double it computed, not a decimal rounding of it.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "wvs/errors.hpp"

namespace wvs {

/// Appends values to a byte string: arithmetic values as their object representation (every
/// process of one run is the same binary on the same kind of machine), strings with their length.
class ByteWriter {
 public:
  template <typename T>
    requires std::is_arithmetic_v<T>
  void put(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    bytes_.append(raw, sizeof(T));
  }
  void put(std::string_view text) {
    put(static_cast<std::uint64_t>(text.size()));
    bytes_.append(text);
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads back what a ByteWriter wrote, in the same order.
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  /// @throws wvs::InvalidInput ("bytes") if fewer bytes remain than a T needs.
  template <typename T>
    requires std::is_arithmetic_v<T>
  T get() {
    require(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  /// @throws wvs::InvalidInput ("bytes") if the string is cut short.
  std::string get_string() {
    const auto size = get<std::uint64_t>();
    require(size);
    std::string text(bytes_.substr(offset_, size));
    offset_ += size;
    return text;
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  void require(std::size_t size) const {
    if (bytes_.size() - offset_ < size)
      throw InvalidInput("bytes", std::to_string(size) + " more bytes", std::to_string(bytes_.size() - offset_));
  }
  std::string_view bytes_;
  std::size_t offset_ = 0;
};

}  // namespace wvs
