// One process or MPI ranks (see comm.h). Without GEAR_MPI every call is the one-rank case.
#include "comm/comm.h"

#include <cstdlib>
#include <stdexcept>

#ifdef GEAR_MPI
#include <mpi.h>
#endif

namespace gear::comm {
namespace {
[[maybe_unused]] bool g_mpi = false;  // init() started MPI (always false without GEAR_MPI)
bool g_split = false;  // set_split_training()
}  // namespace

void set_split_training(bool on) { g_split = on; }
bool split_training() { return g_split && size() > 1; }

bool built_with_mpi() {
#ifdef GEAR_MPI
  return true;
#else
  return false;
#endif
}

void init(int* argc, char*** argv) {
#ifdef GEAR_MPI
  // Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMI/PMIx launchers (srun, hydra) PMI_SIZE
  // or PMIX_RANK. A plain start stays a single process without MPI's start-up cost.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
    MPI_Init(argc, argv);
    g_mpi = true;
  }
#else
  (void)argc;
  (void)argv;
#endif
}

void finalize() {
#ifdef GEAR_MPI
  if (g_mpi) MPI_Finalize();
  g_mpi = false;
#endif
}

int rank() {
#ifdef GEAR_MPI
  if (g_mpi) {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
#endif
  return 0;
}

int size() {
#ifdef GEAR_MPI
  if (g_mpi) {
    int k = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &k);
    return k;
  }
#endif
  return 1;
}

void abort(int code) {
#ifdef GEAR_MPI
  if (g_mpi) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

std::vector<std::string> allgather(const std::string& mine) {
#ifdef GEAR_MPI
  if (g_mpi) {
    const int k = size();
    if (mine.size() > static_cast<size_t>(1) << 30)
      throw std::runtime_error("comm::allgather: more than 1 GiB from one rank");
    int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<size_t>(k)), displs(static_cast<size_t>(k));
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    long long total = 0;
    for (int r = 0; r < k; ++r) {
      displs[static_cast<size_t>(r)] = static_cast<int>(total);
      total += counts[static_cast<size_t>(r)];
    }
    if (total > (1LL << 31) - 1) throw std::runtime_error("comm::allgather: more than 2 GiB in all");
    std::string all(static_cast<size_t>(total), '\0');
    MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                   MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (int r = 0; r < k; ++r)
      out.push_back(all.substr(static_cast<size_t>(displs[static_cast<size_t>(r)]),
                               static_cast<size_t>(counts[static_cast<size_t>(r)])));
    return out;
  }
#endif
  return {mine};
}

void allreduce_sum(std::vector<double>& v) {
#ifdef GEAR_MPI
  if (g_mpi)
    MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM,
                  MPI_COMM_WORLD);
#else
  (void)v;
#endif
}

void block(long long n, int r, int k, long long* first, long long* count) {
  const long long base = n / k, extra = n % k;
  *count = base + (r < extra ? 1 : 0);
  *first = r * base + (r < extra ? r : extra);
}

}  // namespace gear::comm
