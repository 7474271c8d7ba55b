#include "wvs/simulation/servo_law.hpp"

#include <string>
#include <type_traits>

#include "wvs/errors.hpp"

namespace wvs {
namespace {

/// The options every law has (LawOptions), as the settings hold them, with the kind's weighting.
template <class Options>
Options shared_options(const LawSettings& settings, bool weighting) {
  Options options;
  static_cast<LawOptions&>(options) = settings;
  options.weighting = weighting;
  return options;
}

// The law of that kind: Section III or IV, weighted or not, degradation on or off (off: the
// paper's laws, today's numbers), pseudo or continuous inverse.
template <class Options>
Options law_options(LawKind kind, const LawSettings& settings) {
  auto options = shared_options<Options>(settings, is_weighted(kind));
  if (!degrades_gracefully(kind)) set_degradation_off(options);
  options.inverse = task_inverse(kind);
  return options;
}

ServoLaw::Law make_law(LawKind kind, const LawSettings& settings, ReferenceFeatures reference) {
  if (is_arena(kind)) {
#ifdef WVS_WITH_ARENA
    if (kind == LawKind::kPredictiveVisibility || kind == LawKind::kWeightedPredictiveVisibility) {
      PredictiveLawOptions options = settings.predictive;
      options.law = shared_options<LawOptions>(settings, is_weighted(kind));
      options.law.inverse = TaskInverse::kPseudo;
      return ServoLaw::Law{std::in_place_type<PredictiveLaw>, options, std::move(reference)};
    }
    VisibilityQpLawOptions options = settings.qp;
    options.law = law_options<ImageBasedLawOptions>(kind, settings);
    options.law.exact_weight_rate = settings.exact_weight_rate;
    return ServoLaw::Law{std::in_place_type<VisibilityQpLaw>, options, std::move(reference)};
#else
    throw InvalidInput("law", "a law of this build (the arena's laws need wvs::arena: ViSP, -DWVS_WITH_VISP=ON)",
                       std::string(law_name(kind)));
#endif
  }
  if (!is_invariant(kind)) {
    auto options = law_options<ImageBasedLawOptions>(kind, settings);
    options.exact_weight_rate = settings.exact_weight_rate;
    return ServoLaw::Law{std::in_place_type<ImageBasedLaw>, options, std::move(reference)};
  }
  // Eq. (8) is not implemented for Section IV's features (W-dot there also moves T_p through
  // the redistributed weights of Eq. 10-11); an option that would be silently ignored is refused.
  if (settings.exact_weight_rate)
    throw InvalidInput("exact_weight_rate", "false for the invariant laws (Eq. 8 is implemented for the "
                                            "image-based laws only)", "true");
  return ServoLaw::Law{std::in_place_type<InvariantLaw>, law_options<InvariantLawOptions>(kind, settings),
                       std::move(reference)};
}

}  // namespace

ServoLaw::ServoLaw(LawKind kind, const LawSettings& settings, ReferenceFeatures reference)
    : kind_(kind), law_(make_law(kind, settings, std::move(reference))) {}

int ServoLaw::size() const {
  return std::visit([](const auto& law) { return law.size(); }, law_);
}

ServoLaw::Workspace ServoLaw::make_workspace() const {
  return std::visit([](const auto& law) { return Workspace{law.make_workspace()}; }, law_);
}

ControlState& ServoLaw::control_state(Workspace& ws) {
  return std::visit(
      [](auto& workspace) -> ControlState& {
#ifdef WVS_WITH_ARENA
        using W = std::decay_t<decltype(workspace)>;
        // The arena's laws hold a core law: its state (they refuse the smooth start, the one reader).
        if constexpr (std::is_same_v<W, VisibilityQpLaw::Workspace>) return workspace.law.control;
        else if constexpr (std::is_same_v<W, PredictiveLaw::Workspace>) return workspace.one_step.control;
        else
#endif
          return workspace.control;
      },
      ws);
}

const LawOutput& ServoLaw::compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                   const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  return std::visit(
      [&](const auto& law) -> const LawOutput& {
        using LawType = std::decay_t<decltype(law)>;
        auto* workspace = std::get_if<typename LawType::Workspace>(&ws);
        if (workspace == nullptr)
          throw InvalidInput("workspace", "one made by this law's make_workspace", "another law's workspace");
        return law.compute(camera, measurement, *workspace, s_star_dot);
      },
      law_);
}

}  // namespace wvs
