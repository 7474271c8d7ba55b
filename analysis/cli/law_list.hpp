#pragma once
// `--laws a,b,c` of wvs simulate and wvs verify: the laws named in a comma-separated list.

#include <sstream>
#include <string>
#include <vector>

#include "wvs/errors.hpp"
#include "wvs/simulation/scenario.hpp"

namespace wvs::cli {

/// @throws wvs::InvalidInput("--laws") naming the unknown law, or if the list is empty.
inline std::vector<LawKind> parse_law_list(const std::string& list) {
  std::vector<LawKind> laws;
  std::stringstream in(list);
  std::string word;
  while (std::getline(in, word, ',')) {
    const auto kind = parse_law_name(word);
    if (!kind) throw InvalidInput("--laws", "names among " + law_names_list(), "'" + word + "'");
    laws.push_back(*kind);
  }
  if (laws.empty()) throw InvalidInput("--laws", "at least one law", "none");
  return laws;
}

}  // namespace wvs::cli
