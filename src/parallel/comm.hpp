// The processes of a study: one, or the ranks of an MPI job. MPI is
// initialised only by the ensemble commands (montecarlo, optimize, pareto)
// and only when the process was
// started by an MPI launcher (mpirun, mpiexec, srun: recognised by the
// variables they set, e.g. OMPI_COMM_WORLD_SIZE or PMI_SIZE); a plain
// `tra montecarlo` never touches MPI, so it runs where no MPI runtime works.
// MPI_Finalize runs at exit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tra::parallel {

class Comm {
 public:
  /// The world: initialises MPI (MPI_THREAD_FUNNELED: only the calling
  /// thread makes MPI calls) on first use when an MPI launcher started this
  /// process (a singleton launch included) and this build has MPI
  /// (TRA_HAVE_MPI at configure time); otherwise a single process.
  /// @throws std::runtime_error if launched by MPI but built without it and
  ///         the launcher asked for more than one rank (each would run the whole study).
  static Comm& World();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  bool distributed() const { return size_ > 1; }

  /// Rank `root` sends, every rank returns the root's value.
  void Broadcast(std::string& text, int root = 0);
  void Broadcast(std::uint64_t& value, int root = 0);
  /// Maximum of every rank's value, on every rank.
  std::uint64_t AllMax(std::uint64_t value);
  /// Every rank's bytes, on rank 0 (index = rank); empty elsewhere.
  std::vector<std::string> GatherToRoot(const std::string& bytes);
  /// Every rank's bytes, on every rank (index = rank).
  std::vector<std::string> AllGather(const std::string& bytes);
  /// Ends every rank of the job (MPI_Abort); plain exit when not distributed.
  [[noreturn]] void Abort(int code);

 private:
  Comm() = default;
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

}  // namespace tra::parallel
