// wvs: the command-line front end. Subcommands register themselves (see command.hpp).
#include <algorithm>
#include <exception>
#include <iostream>
#include <streambuf>
#include <string_view>

#include "command.hpp"
#include "wvs/errors.hpp"
#include "wvs/parallel/runs.hpp"

namespace {

// On ranks other than 0, std::cout writes nowhere (rank 0 alone reports) until main returns;
// the stream gets its buffer back before the buffer is destroyed (std::cout is flushed at exit).
class SilentUnlessRoot {
 public:
  SilentUnlessRoot() {
    if (!wvs::Processes::is_root()) saved_ = std::cout.rdbuf(&null_);
  }
  ~SilentUnlessRoot() {
    if (saved_) std::cout.rdbuf(saved_);
  }
  SilentUnlessRoot(const SilentUnlessRoot&) = delete;
  SilentUnlessRoot& operator=(const SilentUnlessRoot&) = delete;

 private:
  class NullBuffer : public std::streambuf {
   protected:
    int overflow(int c) override { return c; }
  };
  NullBuffer null_;
  std::streambuf* saved_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  // MPI's processes under mpirun (one process otherwise), until main returns.
  const wvs::Processes processes(argc, argv);
  const SilentUnlessRoot silent_unless_root;
  wvs::detail::CommandLine& line = wvs::detail::command_line();
  if (argc > 0 && std::string_view(argv[0]).find('/') != std::string_view::npos) line.program = argv[0];
  for (int k = 1; k < argc; ++k) line.words.emplace_back(argv[k]);
  CLI::App app{"wvs: visual servoing that stays continuous when features leave or enter the image"};
  app.require_subcommand(1);
  auto& commands = wvs::detail::registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  struct Entry {
    CLI::App* app;
    wvs::detail::Runner run;
    wvs::detail::RunsOn runs_on;
  };
  std::vector<Entry> runners;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    runners.push_back({sub, command.setup(*sub), command.runs_on});
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a malformed command line is bad input: 2, as other errors.
    // (printed by rank 0 only under mpirun)
    const int code = wvs::Processes::is_root() ? app.exit(e) : e.get_exit_code();
    return code == 0 ? 0 : 2;
  }
  for (const Entry& entry : runners) {
    if (!entry.app->parsed()) continue;
    // A command that does not spread its work runs once, on rank 0.
    if (entry.runs_on == wvs::detail::RunsOn::kRootOnly && !wvs::Processes::is_root()) return 0;
    try {
      return entry.run();
    } catch (const std::exception& e) {
      // Every process meets the same error (they run the same inputs): rank 0 reports it.
      if (wvs::Processes::is_root()) std::cerr << "wvs " << entry.app->get_name() << ": error: " << e.what() << '\n';
      return 2;
    }
  }
  return 2;
}
