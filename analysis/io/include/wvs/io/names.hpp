#pragma once
/// @file names.hpp
/// The one table between the settings' enums and the words that name them in a scenario file
/// (YAML), a `wvs step` request (JSON) and the reports. Both readers parse through it, so a word
/// accepted by one is accepted by the other.

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "wvs/simulation/scenario.hpp"
#include "wvs/task.hpp"

namespace wvs {

template <typename Enum>
struct EnumName {
  std::string_view name;
  Enum value;
};

inline constexpr std::array<EnumName<InteractionEstimate>, 4> kInteractionNames{{
    {"current", InteractionEstimate::kCurrent},
    {"desired", InteractionEstimate::kDesired},
    {"mean", InteractionEstimate::kMean},
    {"user", InteractionEstimate::kUserDefined},  // with the matrix itself (`wvs step`'s interaction_matrix)
}};

inline constexpr std::array<EnumName<GainMatrix>, 2> kGainMatrixNames{{
    {"recomputed", GainMatrix::kRecomputed},
    {"fixed_at_reference", GainMatrix::kFixedAtReference},
}};

inline constexpr std::array<EnumName<TaskInverse>, 2> kTaskInverseNames{{
    {"pseudo", TaskInverse::kPseudo},
    {"continuous", TaskInverse::kContinuous},
}};

/// `wvs step`'s "degradation": graceful (LawOptions defaults) or off (the paper's laws).
inline constexpr std::array<EnumName<bool>, 2> kDegradationNames{{
    {"graceful", true},
    {"off", false},
}};

inline constexpr std::array<EnumName<LawMode>, 4> kLawModeNames{{
    {"nominal", LawMode::kNominal},
    {"degraded", LawMode::kDegraded},
    {"blended", LawMode::kBlended},
    {"image_based", LawMode::kImageBased},
}};

inline constexpr std::array<EnumName<DepthSource>, 5> kDepthSourceNames{{
    {"true", DepthSource::kTrue},
    {"reference", DepthSource::kReference},
    {"estimator", DepthSource::kEstimator},
    {"model_based", DepthSource::kModelBased},
    {"model_free", DepthSource::kModelFree},
}};

inline constexpr std::array<EnumName<TwistFrame>, 2> kTwistFrameNames{{
    {"camera", TwistFrame::kCamera},
    {"world", TwistFrame::kWorld},
}};

inline constexpr std::array<EnumName<PerturbationProfile>, 2> kPerturbationProfileNames{{
    {"bump", PerturbationProfile::kBump},
    {"constant", PerturbationProfile::kConstant},
}};

/// The value named `word` in `table`, or nullopt.
template <typename Enum, std::size_t N>
std::optional<Enum> from_name(const std::array<EnumName<Enum>, N>& table, std::string_view word) {
  for (const auto& entry : table)
    if (entry.name == word) return entry.value;
  return std::nullopt;
}

/// The word of `value` in `table` ("?" if it has none).
template <typename Enum, std::size_t N>
std::string_view name_of(const std::array<EnumName<Enum>, N>& table, Enum value) {
  for (const auto& entry : table)
    if (entry.value == value) return entry.name;
  return "?";
}

/// "a, b, c": the words of `table`, each between `quote`s, for an error message.
template <typename Enum, std::size_t N>
std::string name_list(const std::array<EnumName<Enum>, N>& table, const std::string& quote = "") {
  std::string out;
  for (const auto& entry : table) out += (out.empty() ? "" : ", ") + quote + std::string(entry.name) + quote;
  return out;
}

}  // namespace wvs
