#include "parallel/comm.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#ifdef TRA_HAVE_MPI
#include <mpi.h>
#endif

#include "base/bytes.hpp"

namespace tra::parallel {
namespace {

long EnvLong(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : -1;
}

long LauncherSize() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"}) {
    const long n = EnvLong(name);
    if (n > 0) return n;
  }
  if (std::getenv("PMIX_RANK") || std::getenv("PMI_RANK")) return 1;
  return 0;
}

#ifdef TRA_HAVE_MPI
// Finalises MPI when the program ends (after main returns), once.
struct MpiFinalizer {
  ~MpiFinalizer() {
    int initialized = 0, finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    if (initialized && !finalized) MPI_Finalize();
  }
};
#endif

}  // namespace

Comm& Comm::World() {
  static Comm world = [] {
    Comm c;
    const long launcher = LauncherSize();
    if (launcher == 0) return c;
#ifdef TRA_HAVE_MPI
    static MpiFinalizer finalizer;
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
    c.mpi_ = true;
#else
    if (launcher > 1)
      throw std::runtime_error("this tra was built without MPI (libopenmpi-dev was not found at configure time): "
                               "run it without mpirun, or rebuild with MPI");
#endif
    return c;
  }();
  return world;
}

void Comm::Broadcast(std::string& text, int root) {
#ifdef TRA_HAVE_MPI
  if (!distributed()) return;
  std::uint64_t n = text.size();
  Broadcast(n, root);
  text.resize(n);
  if (n) MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
#else
  (void)text;
  (void)root;
#endif
}

void Comm::Broadcast(std::uint64_t& value, int root) {
#ifdef TRA_HAVE_MPI
  if (!distributed()) return;
  unsigned long long v = value;
  MPI_Bcast(&v, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  value = v;
#else
  (void)value;
  (void)root;
#endif
}

std::uint64_t Comm::AllMax(std::uint64_t value) {
#ifdef TRA_HAVE_MPI
  if (!distributed()) return value;
  unsigned long long in = value, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
  return out;
#else
  return value;
#endif
}

std::vector<std::string> Comm::GatherToRoot(const std::string& bytes) {
  std::vector<std::string> out;
  if (!distributed()) {
    out.push_back(bytes);
    return out;
  }
#ifdef TRA_HAVE_MPI
  // Sizes first (in bytes, as 64-bit), then the bytes in chunks below 2^31
  // so that a large block cannot overflow MPI's int counts.
  unsigned long long mine = bytes.size();
  std::vector<unsigned long long> sizes(root() ? static_cast<size_t>(size_) : 0);
  MPI_Gather(&mine, 1, MPI_UNSIGNED_LONG_LONG, root() ? sizes.data() : nullptr, 1, MPI_UNSIGNED_LONG_LONG, 0,
             MPI_COMM_WORLD);
  constexpr int kTag = 7171;
  constexpr std::uint64_t kChunk = 1u << 30;
  if (root()) {
    out.resize(static_cast<size_t>(size_));
    out[0] = bytes;
    for (int r = 1; r < size_; ++r) {
      std::string& buffer = out[static_cast<size_t>(r)];
      buffer.resize(sizes[static_cast<size_t>(r)]);
      for (std::uint64_t offset = 0; offset < buffer.size(); offset += kChunk) {
        const int n = static_cast<int>(std::min<std::uint64_t>(kChunk, buffer.size() - offset));
        MPI_Recv(buffer.data() + offset, n, MPI_CHAR, r, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      }
    }
  } else {
    for (std::uint64_t offset = 0; offset < bytes.size(); offset += kChunk) {
      const int n = static_cast<int>(std::min<std::uint64_t>(kChunk, bytes.size() - offset));
      MPI_Send(bytes.data() + offset, n, MPI_CHAR, 0, kTag, MPI_COMM_WORLD);
    }
  }
#endif
  return out;
}

std::vector<std::string> Comm::AllGather(const std::string& bytes) {
  std::vector<std::string> parts = GatherToRoot(bytes);
  if (!distributed()) return parts;
  // The root packs each part behind its size and broadcasts the whole.
  std::string packed;
  if (root())
    for (const std::string& part : parts) PutString(packed, part);
  Broadcast(packed);
  parts.assign(static_cast<size_t>(size_), std::string());
  size_t at = 0;
  for (std::string& part : parts) part = GetString(packed, at);
  return parts;
}

void Comm::Abort(int code) {
#ifdef TRA_HAVE_MPI
  if (mpi_ && distributed()) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace tra::parallel
