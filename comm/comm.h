// The processes a gear command runs on: one, or the ranks of an MPI job (`mpirun -np K
// gear ...`, docs/scaling.md). MPI is initialised only when the process was started by an
// MPI launcher and the build has MPI (GEAR_MPI), so a plain `gear ...` never touches it and
// a build without MPI behaves as a job of one rank. Collective calls must be made by every
// rank in the same order.
#pragma once
#include <string>
#include <vector>

namespace gear::comm {

// MPI_Init when launched by mpirun / srun (and built with MPI); call once, first in main
void init(int* argc, char*** argv);
// MPI_Finalize when init started MPI
void finalize();
int rank();
int size();
bool built_with_mpi();
// ends every rank of the job with this exit code (plain exit with one rank)
[[noreturn]] void abort(int code);

// every rank's bytes, in rank order, on every rank
std::vector<std::string> allgather(const std::string& mine);
// element-wise sum over ranks, in place, the same result on every rank
void allreduce_sum(std::vector<double>& v);

// whether `gear train` splits one training run over the ranks (data-parallel PPO,
// policies/trainer.h); off by default, so that `ablate train` ranks each train their own
// runs; set once by the command before any trainer is built
void set_split_training(bool on);
bool split_training();

// episodes [first, first + count) of n that rank r of k takes: contiguous blocks, the first
// n mod k ranks one longer
void block(long long n, int r, int k, long long* first, long long* count);

}  // namespace gear::comm
