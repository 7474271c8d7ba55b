#include "wvs/law_options.hpp"

#include "wvs/check.hpp"

namespace wvs {

void LawOptions::validate() const {
  detail::require_positive("lambda", lambda);
  if (weighting) shape.validate();
}

}  // namespace wvs
