// libFuzzer target: the `wvs step` request, JSON text in (parse_json), one law iteration out
// (evaluate_step). Every input either answers or throws a wvs::Error naming the field; the
// velocity it answers is finite (the README's contract: never a NaN velocity).
#include <cmath>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "wvs/io/step.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  wvs::fuzz::expect_typed_errors_only([&] {
    const nlohmann::json response = wvs::evaluate_step(wvs::parse_json(wvs::fuzz::as_text(data, size)));
    for (const auto& component : response.at("velocity")) {
      if (!std::isfinite(component.get<double>())) std::abort();
    }
  });
  return 0;
}
