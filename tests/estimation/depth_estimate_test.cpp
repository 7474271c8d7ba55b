// Tests of analysis/estimation/include/wvs/estimation/depth_estimate.hpp: every status has its own
// name (a status that names the wrong cause is a defect), and only the two usable ones say so.
#include "wvs/estimation/depth_estimate.hpp"

#include <boost/test/unit_test.hpp>
#include <set>
#include <string>

BOOST_AUTO_TEST_SUITE(depth_estimate_test)

namespace {

using wvs::DepthStatus;

const DepthStatus kAll[] = {DepthStatus::kConverged,
                            DepthStatus::kKeptPrevious,
                            DepthStatus::kTooFewPoints,
                            DepthStatus::kTooManyOutliers,
                            DepthStatus::kNonFiniteMeasurement,
                            DepthStatus::kPointBehindCamera,
                            DepthStatus::kNoParallax,
                            DepthStatus::kDegenerateConfiguration,
                            DepthStatus::kNoConvergence,
                            DepthStatus::kResidualTooLarge,
                            DepthStatus::kSizeMismatch,
                            DepthStatus::kNonFiniteInitialPose,
                            DepthStatus::kNonFiniteResult};

}  // namespace

BOOST_AUTO_TEST_CASE(every_status_has_its_own_name) {
  std::set<std::string> names;
  for (DepthStatus s : kAll) {
    const std::string name = wvs::to_string(s);
    BOOST_TEST(name != "unknown");
    BOOST_TEST(names.insert(name).second, "duplicate name " << name);
  }
  BOOST_TEST(std::string(wvs::to_string(DepthStatus::kTooManyOutliers)) == "too many outliers");
}

BOOST_AUTO_TEST_CASE(only_converged_and_kept_previous_are_usable) {
  for (DepthStatus s : kAll) {
    wvs::DepthEstimate e;
    e.status = s;
    const bool expected = s == DepthStatus::kConverged || s == DepthStatus::kKeptPrevious;
    BOOST_TEST(e.usable() == expected, wvs::to_string(s));
  }
}

BOOST_AUTO_TEST_CASE(the_brief_names_the_status_and_the_reason) {
  wvs::DepthEstimate e;
  e.status = DepthStatus::kTooManyOutliers;
  e.reason = "only 5 of 9 points fit";
  const std::string brief = e.brief();
  BOOST_TEST(brief.find("too many outliers") == 0u, brief);
  BOOST_TEST(brief.find("only 5 of 9 points fit") != std::string::npos, brief);
}

BOOST_AUTO_TEST_SUITE_END()  // depth_estimate_test
