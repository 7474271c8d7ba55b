#pragma once
/// @file servo_law.hpp
/// One interface over the laws the paper compares, so that the simulator, the verifier and the
/// benchmarks can run any of them: classic and weighted image-based visual servoing (Section III,
/// wvs::ImageBasedLaw) and the invariant laws (Section IV, wvs::InvariantLaw). A const law plus a
/// mutable workspace, as the core laws are.

#include <Eigen/Core>
#include <optional>
#include <variant>

#include "wvs/simulation/scenario.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"
#ifdef WVS_WITH_ARENA
#include "wvs/arena/predictive_law.hpp"
#include "wvs/arena/visibility_qp_law.hpp"
#endif

namespace wvs {

/// What a tool sets of a law: the options of every law, held as they are (one default each, stated
/// in law_options.hpp; the image-based law's Eq. (8) included). The LawKind then decides the
/// weighting, the inverse and, for the paper's laws, degradation off (set_degradation_off); an
/// invariant kind refuses exact_weight_rate (InvalidInput "exact_weight_rate"): Eq. (8) is not
/// implemented for it, and an option accepted and ignored would be a lie.
struct LawSettings : ImageBasedLawOptions {
  /// The arena laws' own options (wvs/arena/); their `law` member is not read: the options above
  /// make it (weighting from the law's name, degradation on).
  VisibilityQpLawOptions qp;
  PredictiveLawOptions predictive;
};

class ServoLaw {
 public:
#ifdef WVS_WITH_ARENA
  using Law = std::variant<ImageBasedLaw, InvariantLaw, VisibilityQpLaw, PredictiveLaw>;
  using Workspace = std::variant<ImageBasedLaw::Workspace, InvariantLaw::Workspace, VisibilityQpLaw::Workspace,
                                 PredictiveLaw::Workspace>;
#else
  using Law = std::variant<ImageBasedLaw, InvariantLaw>;
  using Workspace = std::variant<ImageBasedLaw::Workspace, InvariantLaw::Workspace>;
#endif

  /// @throws wvs::InvalidInput as the law's constructor (bad settings or reference), or
  ///   "exact_weight_rate" for an invariant law, or "law" for an arena law in a build without
  ///   wvs::arena (no ViSP).
  /// @throws wvs::InsufficientFeatures if the reference has fewer than three points.
  /// @throws wvs::DegenerateConfiguration if C = (W* L*)^+ is asked for and W* L* is singular, or
  ///   (invariant) the reference points are collinear.
  ServoLaw(LawKind kind, const LawSettings& settings, ReferenceFeatures reference);

  LawKind kind() const { return kind_; }
  int size() const;
  Workspace make_workspace() const;

  /// One iteration of the law (see ImageBasedLaw::compute and InvariantLaw::compute).
  /// @throws wvs::InvalidInput, wvs::InsufficientFeatures, wvs::DegenerateConfiguration as they do.
  const LawOutput& compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot = std::nullopt) const;

  /// The smooth start's state in a workspace of this law (set its `t` before `compute`).
  static ControlState& control_state(Workspace& ws);

  /// The underlying law, e.g. `std::get_if<ImageBasedLaw>(&law.law())`.
  const Law& law() const { return law_; }

 private:
  LawKind kind_;
  Law law_;
};

}  // namespace wvs
