#pragma once
/// @file runs.hpp
/// Indexed runs spread over threads and processes: `run(i)` for every i in [0, count), each a
/// pure function of its index (a sweep seeds variant i with (seed, i)), so that where it ran does
/// not change what it returns. Index i runs on process i mod P (cyclic: neighbouring indices,
/// often of similar cost, go to different processes), the indices of a process on its threads;
/// then every process receives every result, in index order. A run on one process with K threads
/// and one under `mpirun -np P` with K threads each therefore return the same bytes.
///
/// Processes exist only when wvs is built with MPI (WVS_WITH_MPI, OpenMPI from Debian) and started
/// by mpirun; otherwise there is one, and the gathering is a no-op.

#include <functional>
#include <string>
#include <vector>

#include "wvs/parallel/byte_archive.hpp"

namespace wvs {

/// The processes of this program: MPI's ranks when built with MPI, one otherwise. Construct one,
/// first thing in main, and keep it until main returns (MPI_Init / MPI_Finalize); without it the
/// program is one process. Only the main thread talks to the other processes.
class Processes {
 public:
  Processes(int& argc, char**& argv);
  ~Processes();
  Processes(const Processes&) = delete;
  Processes& operator=(const Processes&) = delete;

  /// This process's rank, 0 .. count() - 1 (0 without MPI).
  static int rank();
  /// The number of processes (1 without MPI or outside mpirun).
  static int count();
  /// Rank 0: the one that prints and writes files.
  static bool is_root() { return rank() == 0; }
  /// Whether this binary was built with MPI.
  static bool built_with_mpi();
};

/// What one index returned: its bytes, or the message of what it threw.
struct IndexedResult {
  std::string bytes;
  std::string error;  ///< empty if the run succeeded
  bool ok() const { return error.empty(); }
};

struct IndexedRunOptions {
  int threads = 0;  ///< per process; 0: std::thread::hardware_concurrency()
  /// Called on rank 0's main thread about ten times a second: indices done and assigned on this
  /// process (its share of the whole; the others progress alike).
  std::function<void(int done, int total)> progress;

  /// @throws wvs::InvalidInput ("threads") if threads < 0.
  void validate() const;
};

/// Runs `run(i)` for i in [0, count) over the threads of this process and the processes of the
/// program, and returns every result in index order, on every process. An exception thrown by
/// run(i) is caught and returned as result i's error (the others still run): the caller decides,
/// from the lowest failing index, what to report, the same on every process.
/// Every process must call it with the same count (a collective call under MPI).
/// @throws wvs::InvalidInput if count < 0 or the options are invalid.
std::vector<IndexedResult> run_indexed(int count, const IndexedRunOptions& options,
                                       const std::function<std::string(int index)>& run);

/// The typed form: `encode` writes a T into a ByteWriter, `decode` reads it back; throws the
/// lowest failing index's error as wvs::InvalidInput (`what`: "sample 12: ...").
template <typename T>
std::vector<T> run_indexed(int count, const IndexedRunOptions& options, const std::function<T(int)>& run,
                           const std::function<void(const T&, ByteWriter&)>& encode,
                           const std::function<T(ByteReader&)>& decode, const std::string& what = "run") {
  const std::vector<IndexedResult> raw = run_indexed(count, options, [&](int i) {
    ByteWriter writer;
    encode(run(i), writer);
    return writer.take();
  });
  std::vector<T> results;
  results.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (!raw[i].ok())
      throw InvalidInput(what, "runs that complete", what + " " + std::to_string(i) + ": " + raw[i].error);
    ByteReader reader(raw[i].bytes);
    results.push_back(decode(reader));
  }
  return results;
}

}  // namespace wvs
