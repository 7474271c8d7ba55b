// wvs step: one iteration of a control law, JSON in (stdin or --input), JSON out (stdout).
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "wvs/io/step.hpp"
#include "wvs/errors.hpp"

namespace {

const wvs::detail::Registration kStepRegistration{
    "step",
    "Evaluate one iteration of a control law: JSON request in (--input or stdin), JSON response on stdout; writes no "
    "file",
    [](CLI::App& app) -> wvs::detail::Runner {
      auto input = std::make_shared<std::string>();
      app.add_option("--input,-i", *input, "request file (default: standard input)");
      return [input] {
        nlohmann::json request;
        if (input->empty() || *input == "-") {
          request = wvs::read_request(std::cin, "standard input");
        } else {
          std::ifstream file(*input, std::ios::binary);
          if (!file) throw wvs::InvalidInput("--input", "a readable file", "\"" + *input + "\"");
          request = wvs::read_request(file, *input);
        }
        const nlohmann::json response = wvs::evaluate_step(request);
        std::cout << response.dump(2) << '\n';
        return 0;
      };
    }};

}  // namespace
