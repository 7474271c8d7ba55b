// libFuzzer target: the scenario YAML parser (parse_scenario). Every input either gives a
// scenario that validates or throws a wvs::Error naming the key.
#include "fuzz_support.hpp"
#include "wvs/io/scenario_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  wvs::fuzz::expect_typed_errors_only([&] { (void)wvs::parse_scenario(wvs::fuzz::as_text(data, size), "fuzz"); });
  return 0;
}
