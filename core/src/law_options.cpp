#include "wvs/law_options.hpp"

#include <string>

#include "wvs/check.hpp"

namespace wvs {

void LawOptions::validate() const {
  detail::require_positive("lambda", lambda);
  if (weighting) shape.validate();
  control.validate();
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
