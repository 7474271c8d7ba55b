#pragma once
// Registry of the wvs program's subcommands. Each analysis/cli/<command>.cpp defines one
//   const wvs::detail::Registration k<Command>Registration{"name", "one-line description", setup};
// (a name of its own in each file: the program's sources are compiled in unity batches).
// where setup adds the subcommand's options to its CLI::App and returns the function that runs it
// (returning the exit code). Errors thrown as wvs::Error or std::exception are printed by main as
// one line on stderr with a non-zero exit.
//
// Under `mpirun -np P wvs ...` every process parses the command line; a command registered with
// RunsOn::kAllProcesses runs on all of them (it spreads its work with wvs::run_indexed and writes files
// on rank 0 only: Processes::is_root()), any other runs on rank 0 alone.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace wvs::detail {

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App&)>;

/// Which processes of an mpirun run a command.
enum class RunsOn { kRootOnly, kAllProcesses };

struct Command {
  std::string name;
  std::string description;
  Setup setup;
  RunsOn runs_on = RunsOn::kRootOnly;
};

/// The words of the command line after the program's name, as main received them (every process
/// of mpirun gets the same), and the program as the user typed it: argv[0] when it holds a '/'
/// (a path, which runs again from the same folder), else "wvs" (found on PATH). Set by main.
struct CommandLine {
  std::string program = "wvs";
  std::vector<std::string> words;
};
inline CommandLine& command_line() {
  static CommandLine line;
  return line;
}

inline std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

struct Registration {
  Registration(std::string name, std::string description, Setup setup, RunsOn runs_on = RunsOn::kRootOnly) {
    registry().push_back({std::move(name), std::move(description), std::move(setup), runs_on});
  }
};

}  // namespace wvs::detail
