#pragma once
// What the sources of wvs::tuning share about NLopt (private to the library).

#include <nlopt.hpp>
#include <string>

namespace wvs::detail {

/// NLopt's own name of a result ("SUCCESS", "MAXEVAL_REACHED", ...): a tuning's status.
inline std::string nlopt_name(nlopt::result r) { return nlopt_result_to_string(static_cast<nlopt_result>(r)); }

}  // namespace wvs::detail
