// libFuzzer target: the arguments of `wvs tune`, one per line of the input, parsed by the program's
// own subcommand (analysis/cli/tune.cpp, linked in) and run with --no-plots so that nothing is
// written. A malformed command line is CLI11's ParseError (the program exits 2 with its message);
// every other bad value must be a wvs::Error; what parses must finish (libFuzzer's -timeout).
// `--objective basin` is left out: it runs closed-loop sweeps for minutes by design (its scenario
// is fuzzed by scenario_fuzz, its options by tests/cli), which would read as a timeout, not a bug.
#include <iostream>
#include <sstream>
#include <vector>

#include "command.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"wvs", "tune"};
  std::istringstream lines(wvs::fuzz::as_text(data, size));
  for (std::string line; std::getline(lines, line);) args.push_back(line);
  args.emplace_back("--no-plots");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());

  CLI::App app{"wvs"};
  wvs::detail::Runner run;
  for (const auto& command : wvs::detail::registry()) {
    if (command.name == "tune") run = command.setup(*app.add_subcommand(command.name, command.description));
  }
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    return 0;
  }
  if (app.get_subcommand("tune")->get_option("--objective")->as<std::string>() == "basin") return 0;
  std::ostringstream sink;
  std::streambuf* const stdout_buffer = std::cout.rdbuf(sink.rdbuf());
  wvs::fuzz::expect_typed_errors_only([&] { (void)run(); });
  std::cout.rdbuf(stdout_buffer);
  return 0;
}
