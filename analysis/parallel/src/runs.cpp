#include "wvs/parallel/runs.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <limits>
#include <thread>

#ifdef WVS_HAVE_MPI
#include <mpi.h>
#endif

namespace wvs {
namespace {

int g_rank = 0;
int g_count = 1;
#ifdef WVS_HAVE_MPI
bool g_initialised_mpi = false;  // this program called MPI_Init (and so calls MPI_Finalize)
#endif

// The indices of this process: rank, rank + P, rank + 2P, ...
std::vector<int> own_indices(int count) {
  std::vector<int> indices;
  for (int i = Processes::rank(); i < count; i += Processes::count()) indices.push_back(i);
  return indices;
}

// Runs the given indices on `threads` threads; results[k] is that of indices[k].
std::vector<IndexedResult> run_on_threads(const std::vector<int>& indices, const IndexedRunOptions& options,
                                          const std::function<std::string(int)>& run) {
  const int total = static_cast<int>(indices.size());
  std::vector<IndexedResult> results(indices.size());
  if (total == 0) return results;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, total);
  std::atomic<int> next{0}, done{0};
  auto worker = [&] {
    for (int k = next++; k < total; k = next++) {
      try {
        results[k].bytes = run(indices[k]);
      } catch (const std::exception& e) {
        results[k].error = e.what();
        if (results[k].error.empty()) results[k].error = "an exception without a message";
      }
      ++done;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  const bool report = options.progress && Processes::is_root();
  while (done.load() < total) {
    if (report) options.progress(done.load(), total);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::thread& t : pool) t.join();
  if (report) options.progress(total, total);
  return results;
}

#ifdef WVS_HAVE_MPI
// Every process sends its results (index, ok, bytes) and receives everyone's, in index order.
std::vector<IndexedResult> gather_all(int count, const std::vector<int>& indices, std::vector<IndexedResult>& local) {
  ByteWriter writer;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    writer.put(static_cast<std::int64_t>(indices[k]));
    writer.put(static_cast<std::uint8_t>(local[k].ok() ? 1 : 0));
    writer.put(local[k].ok() ? local[k].bytes : local[k].error);
  }
  const std::string mine = writer.take();
  if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InvalidInput("results", "at most 2^31 bytes per process", std::to_string(mine.size()));
  const int processes = Processes::count();
  std::vector<int> sizes(processes), offsets(processes);
  const int my_size = static_cast<int>(mine.size());
  MPI_Allgather(&my_size, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
  long long total = 0;
  for (int p = 0; p < processes; ++p) {
    offsets[p] = static_cast<int>(total);
    total += sizes[p];
  }
  if (total > std::numeric_limits<int>::max())
    throw InvalidInput("results", "at most 2^31 bytes in all", std::to_string(total));
  std::string everything(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(mine.data(), my_size, MPI_CHAR, everything.data(), sizes.data(), offsets.data(), MPI_CHAR,
                 MPI_COMM_WORLD);
  std::vector<IndexedResult> results(static_cast<std::size_t>(count));
  ByteReader reader(everything);
  for (int k = 0; k < count; ++k) {
    const auto index = reader.get<std::int64_t>();
    const bool ok = reader.get<std::uint8_t>() == 1;
    std::string payload = reader.get_string();
    if (index < 0 || index >= count) throw InvalidInput("results", "indices in [0, count)", std::to_string(index));
    (ok ? results[index].bytes : results[index].error) = std::move(payload);
  }
  return results;
}
#endif

}  // namespace

Processes::Processes(int& argc, char**& argv) {
#ifdef WVS_HAVE_MPI
  // MPI only under a launcher (OpenMPI's mpirun sets OMPI_COMM_WORLD_SIZE, PMIx launchers
  // PMIX_RANK): a plain `wvs` run stays one process, without MPI's start-up or its messages.
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMIX_RANK") && !std::getenv("PMI_SIZE")) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    // Threads compute, the main thread alone communicates.
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    g_initialised_mpi = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_count);
#else
  (void)argc;
  (void)argv;
#endif
}

Processes::~Processes() {
#ifdef WVS_HAVE_MPI
  if (g_initialised_mpi) MPI_Finalize();
  g_initialised_mpi = false;
#endif
  g_rank = 0;
  g_count = 1;
}

int Processes::rank() { return g_rank; }
int Processes::count() { return g_count; }
bool Processes::built_with_mpi() {
#ifdef WVS_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void IndexedRunOptions::validate() const {
  if (threads < 0) throw InvalidInput("threads", "a count >= 0 (0: all cores)", std::to_string(threads));
}

std::vector<IndexedResult> run_indexed(int count, const IndexedRunOptions& options,
                                       const std::function<std::string(int)>& run) {
  options.validate();
  if (count < 0) throw InvalidInput("count", "a count >= 0", std::to_string(count));
  const std::vector<int> indices = own_indices(count);
  std::vector<IndexedResult> local = run_on_threads(indices, options, run);
#ifdef WVS_HAVE_MPI
  if (Processes::count() > 1) return gather_all(count, indices, local);
#endif
  return local;  // one process: its indices are 0 .. count - 1 in order
}

}  // namespace wvs
