#pragma once
// The folder a command of the wvs program writes into, so that a run never leaves another run's
// files beside its own.
//
// Every run records what it wrote in `wvs-run.txt` in its folder (the command, then one line per
// file or folder it added). The next run into that folder:
//   - a new or empty folder, or one without wvs-run.txt: writes (files it did not write are the
//     user's: they are never removed, and not listed);
//   - a folder holding an earlier run of the same command (same words, --force aside): removes
//     the files that run listed, and the runs recorded in its subfolders (replay-K of a sweep),
//     then writes: the run is redone, not mixed;
//   - a folder holding another command's run: refused (wvs::InvalidInput naming --out, exit 2)
//     unless --force, which removes that run's files as above.
// Under mpirun every process checks (they all throw or none does); rank 0 alone removes and records.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "command.hpp"
#include "wvs/errors.hpp"

namespace wvs::detail {

inline constexpr const char* kRunRecordName = "wvs-run.txt";

/// The command line a run records: the program's words, --force left out (it decides whether
/// a folder may be replaced, not what is written into it).
inline std::string recorded_command() {
  std::string text = "wvs";
  for (const std::string& word : command_line().words)
    if (word != "--force") text += " " + word;
  return text;
}

/// What wvs-run.txt of `dir` says: the command and the entries the run added (relative names).
struct RunRecord {
  bool exists = false;
  std::string command;
  std::vector<std::string> entries;
};

inline RunRecord read_run_record(const std::filesystem::path& dir) {
  RunRecord record;
  std::ifstream in(dir / kRunRecordName);
  if (!in) return record;
  record.exists = true;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("command: ", 0) == 0) record.command = line.substr(9);
    else if (line.rfind("wrote: ", 0) == 0) record.entries.push_back(line.substr(7));
  }
  return record;
}

/// Removes what the run recorded in `dir` wrote, and the runs recorded in its subfolders; files
/// no run recorded stay. A folder left empty by this is removed too (except `dir` itself).
inline void remove_recorded_run(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error))
    if (entry.is_directory() && fs::exists(entry.path() / kRunRecordName)) {
      remove_recorded_run(entry.path());
      if (fs::is_empty(entry.path(), error)) fs::remove(entry.path(), error);
    }
  for (const std::string& name : read_run_record(dir).entries) {
    const fs::path path = dir / name;
    // Only names inside the folder: a record is a text file anyone could edit.
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") continue;
    if (fs::is_directory(path, error)) {
      if (fs::exists(path / kRunRecordName)) remove_recorded_run(path);
      if (fs::is_empty(path, error)) fs::remove(path, error);
    } else {
      fs::remove(path, error);
    }
  }
  fs::remove(dir / kRunRecordName, error);
}

class OutputFolder {
 public:
  /// Checks `dir` (and, when `writes`, empties it of an earlier run as above and records this one).
  /// @throws wvs::InvalidInput("--out") if `dir` is a file, or holds another command's run and
  ///   not `force`.
  OutputFolder(std::filesystem::path dir, bool force, bool writes) : dir_(std::move(dir)), writes_(writes) {
    namespace fs = std::filesystem;
    std::error_code error;
    if (fs::exists(dir_, error) && !fs::is_directory(dir_, error))
      throw InvalidInput("--out", "a folder", "'" + dir_.string() + "', a file");
    command_ = recorded_command();
    const RunRecord earlier = read_run_record(dir_);
    if (earlier.exists && !earlier.entries.empty() && earlier.command != command_ && !force)
      throw InvalidInput("--out",
                         "a new or empty folder, or one holding an earlier run of this same command (--force "
                         "replaces another's)",
                         "'" + dir_.string() + "' holding the " + std::to_string(earlier.entries.size()) +
                             " files of `" + earlier.command + "`");
    if (!writes_) return;
    if (earlier.exists) {
      remove_recorded_run(dir_);
      replaced_ = earlier.command == command_ ? "replaced the earlier run of this command"
                                              : "replaced (--force) the run of `" + earlier.command + "`";
    }
    created_ = !fs::exists(dir_, error);
    fs::create_directories(dir_, error);
    if (error) throw InvalidInput("--out", "a folder that can be created", "'" + dir_.string() + "': " + error.message());
    before_ = listing();
  }

  /// Records what the run added, also when it stopped on an error (so that the next run can
  /// remove a half-written run too).
  ~OutputFolder() {
    if (!writes_) return;
    const std::vector<std::string> added = added_files();
    std::error_code error;
    if (added.empty()) {  // a run refused before it wrote anything leaves no trace
      if (created_) std::filesystem::remove(dir_, error);
      return;
    }
    std::ofstream out(dir_ / kRunRecordName);
    out << "# written by wvs: what one run wrote into this folder; the next run of the same command replaces it,\n"
           "# another command refuses the folder unless --force\n";
    out << "command: " << command_ << '\n';
    for (const std::string& name : added) out << "wrote: " << name << '\n';
  }

  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& path() const { return dir_; }

  /// "output: DIR" with what was done to an earlier run there, for the command's last line;
  /// "output: nothing written" when the run added no file (e.g. --no-plots where the plots are all
  /// a command writes), since the folder is then removed again, or never was created.
  std::string summary() const {
    if (!writes_ || added_files().empty())
      return "output: nothing written" + (replaced_.empty() ? std::string() : " (" + replaced_ + " in " + dir_.string() + ")");
    return "output: " + dir_.string() + (replaced_.empty() ? "" : " (" + replaced_ + ")");
  }

 private:
  /// What this run added to the folder (its record excepted): what the destructor records.
  std::vector<std::string> added_files() const {
    std::vector<std::string> added;
    for (const std::string& name : listing())
      if (!before_.count(name) && name != kRunRecordName) added.push_back(name);
    return added;
  }

  std::set<std::string> listing() const {
    std::set<std::string> names;
    std::error_code error;
    for (const std::filesystem::directory_entry& entry : std::filesystem::directory_iterator(dir_, error))
      names.insert(entry.path().filename().string());
    return names;
  }

  std::filesystem::path dir_;
  bool writes_;
  bool created_ = false;
  std::string command_;
  std::string replaced_;
  std::set<std::string> before_;
};

/// The --force flag, the same words on every command that writes files.
inline void add_force_flag(CLI::App& app, bool& force) {
  app.add_flag("--force", force,
               "write into --out even if it holds another command's run (whose files are then removed; files no "
               "wvs run wrote stay)");
}

}  // namespace wvs::detail
