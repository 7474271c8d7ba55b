// wvs step: one iteration of a control law, JSON in (stdin or --input), JSON out (stdout).
#include <fstream>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "wvs/io/step.hpp"
#include "wvs/errors.hpp"

namespace {

const wvs::detail::Registration kRegistration{
    "step", "Evaluate one iteration of a control law: JSON request in (--input or stdin), JSON response on stdout; writes no file",
    [](CLI::App& app) -> wvs::detail::Runner {
      auto input = std::make_shared<std::string>();
      app.add_option("--input,-i", *input, "request file (default: standard input)");
      return [input] {
        std::stringstream text;
        if (input->empty() || *input == "-") {
          text << std::cin.rdbuf();
        } else {
          std::ifstream file(*input);
          if (!file) throw wvs::InvalidInput("--input", "a readable file", "\"" + *input + "\"");
          text << file.rdbuf();
        }
        const nlohmann::json response = wvs::evaluate_step(wvs::parse_json(text.str()));
        std::cout << response.dump(2) << '\n';
        return 0;
      };
    }};

}  // namespace
