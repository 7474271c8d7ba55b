#pragma once
// Text of an input (a key, a word, a JSON value) as the readers' messages quote it.

#include <cstddef>
#include <string>

namespace wvs::detail {

/// Characters of a quoted key, word or value: about half a terminal line, after the field and what
/// was expected.
inline constexpr std::size_t kQuotedChars = 60;
/// Characters of a parser's own message (nlohmann's, yaml-cpp's), which quotes the input near the fault.
inline constexpr std::size_t kParserMessageChars = 240;

/// `text` with its control characters escaped (a newline as \n, others as \xNN) and cut after
/// `max_chars` characters ("..." added; never inside a UTF-8 character): a message that quotes a
/// hostile key stays one short line, as the CLI prints it.
inline std::string input_text(const std::string& text, std::size_t max_chars = kQuotedChars) {
  constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_chars) {
      while (i > 0 && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80) {  // back to a character's start
        --i;
        out.pop_back();
      }
      return out + "...";
    }
    const auto byte = static_cast<unsigned char>(text[i]);
    if (text[i] == '\n') {
      out += "\\n";
    } else if (byte < 0x20 || byte == 0x7F) {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xF];
    } else {
      out += text[i];
    }
  }
  return out;
}

}  // namespace wvs::detail
