#include "wvs/law_options.hpp"

#include <string>

#include "wvs/check.hpp"

namespace wvs {

void LawOptions::validate() const {
  detail::require_positive("lambda", lambda);
  if (weighting) shape.validate();
  if (minimum_weighted_points < 1)
    throw InvalidInput("minimum_weighted_points", "an integer >= 1 (no point carrying weight, no task)",
                       std::to_string(minimum_weighted_points));
  detail::require_positive("blend_rcond_low", blend_rcond_low);
  detail::require_positive("blend_rcond_high", blend_rcond_high);
  if (!(blend_rcond_low < blend_rcond_high) || !(blend_rcond_high <= 1.0))
    throw InvalidInput("blend_rcond_high", "a reciprocal condition number in (blend_rcond_low, 1] (blend_rcond_low = " +
                                               detail::to_text(blend_rcond_low) + ")",
                       detail::to_text(blend_rcond_high));
  detail::require_finite("blend_weight_low", blend_weight_low);
  detail::require_finite("blend_weight_high", blend_weight_high);
  if (!(blend_weight_low >= 0.0))
    throw InvalidInput("blend_weight_low", "a weight in [0, blend_weight_high)", detail::to_text(blend_weight_low));
  const bool factor_off = blend_weight_low == 0.0 && blend_weight_high == 0.0;
  if (!factor_off && (!(blend_weight_low < blend_weight_high) || !(blend_weight_high <= 1.0)))
    throw InvalidInput("blend_weight_high", "a weight in (blend_weight_low, 1] (blend_weight_low = " +
                                                detail::to_text(blend_weight_low) + ")",
                       detail::to_text(blend_weight_high));
  if (max_transition_points < 0 || max_transition_points > 16)
    throw InvalidInput("max_transition_points", "an integer in [0, 16] (2^k terms)", std::to_string(max_transition_points));
  if (!(inverse_damping >= 0.0 && inverse_damping < 1.0))
    throw InvalidInput("inverse_damping", "a number in [0, 1)", detail::to_text(inverse_damping));
  if (inverse == TaskInverse::kContinuous && gain_matrix == GainMatrix::kFixedAtReference)
    throw InvalidInput("inverse", "pseudo with gain_matrix fixed (the continuous inverse replaces C = (W L-hat)^+)",
                       "continuous");
  control.validate();
  resolve_point_kernel(point_kernel);  // kAvx2 where the CPU has no AVX2 is refused here, once
  const bool user = interaction == InteractionEstimate::kUserDefined;
  // An interaction matrix given and not used would be an option accepted and ignored.
  if (!user && user_interaction.size() > 0)
    throw InvalidInput("user_interaction", "none unless the interaction is user-defined",
                       std::to_string(user_interaction.rows()) + " rows");
  if (user && user_interaction.rows() == 0)
    throw InvalidInput("user_interaction", "an interaction matrix (the interaction is user-defined)", "none");
  for (Eigen::Index j = 0; j < user_interaction.cols(); ++j)
    for (Eigen::Index i = 0; i < user_interaction.rows(); ++i)
      if (!std::isfinite(user_interaction(i, j)))
        detail::throw_not_finite("user_interaction[" + std::to_string(i) + "][" + std::to_string(j) + "]",
                                 user_interaction(i, j));
}

void LawOptions::validate_user_interaction(int rows) const {
  if (interaction == InteractionEstimate::kUserDefined && user_interaction.rows() != rows)
    throw InvalidInput("user_interaction", std::to_string(rows) + " rows x 6",
                       std::to_string(user_interaction.rows()) + " rows");
}

}  // namespace wvs
