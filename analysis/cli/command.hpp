#pragma once
// Registry of the wvs program's subcommands. Each analysis/cli/<command>.cpp defines one
//   const wvs::detail::Registration kRegistration{"name", "one-line description", setup};
// where setup adds the subcommand's options to its CLI::App and returns the function that runs it
// (returning the exit code). Errors thrown as wvs::Error or std::exception are printed by main as
// one line on stderr with a non-zero exit.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace wvs::detail {

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App&)>;

struct Command {
  std::string name;
  std::string description;
  Setup setup;
};

inline std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

struct Registration {
  Registration(std::string name, std::string description, Setup setup) {
    registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

}  // namespace wvs::detail
