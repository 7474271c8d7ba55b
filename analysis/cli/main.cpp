// wvs: the command-line front end. Subcommands register themselves (see command.hpp).
#include <algorithm>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "wvs/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"wvs: visual servoing that stays continuous when features leave or enter the image"};
  app.require_subcommand(1);
  auto& commands = wvs::detail::registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, wvs::detail::Runner>> runners;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    runners.emplace_back(sub, command.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a malformed command line is bad input: 2, as other errors.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const std::exception& e) {
      std::cerr << "wvs " << sub->get_name() << ": error: " << e.what() << '\n';
      return 2;
    }
  }
  return 2;
}
