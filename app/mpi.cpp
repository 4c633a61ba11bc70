#include "app/mpi.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef MLDM_HAVE_MPI
#include <mpi.h>
#endif

namespace mldm {

namespace {
int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return (*end == '\0' && n >= 0 && n < 1000000) ? static_cast<int>(n) : fallback;
}
}  // namespace

MpiPlace MpiPlaceFromEnvironment() {
  MpiPlace p;
  p.size = EnvInt("OMPI_COMM_WORLD_SIZE", EnvInt("PMI_SIZE", 1));
  p.rank = EnvInt("OMPI_COMM_WORLD_RANK", EnvInt("PMIX_RANK", EnvInt("PMI_RANK", 0)));
  if (p.size < 1 || p.rank >= p.size) return {};
  return p;
}

bool MpiAvailable() {
#ifdef MLDM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

MpiSession::MpiSession(const MpiPlace& place) {
  if (place.size <= 1) return;
#ifdef MLDM_HAVE_MPI
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  started_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (rank_ != place.rank || size_ != place.size)
    throw std::runtime_error("MPI's rank and size differ from mpirun's environment");
#else
  throw std::runtime_error("started by mpirun with " + std::to_string(place.size) +
                           " processes, but this build has no MPI (install libopenmpi-dev and rebuild)");
#endif
}

MpiSession::~MpiSession() {
#ifdef MLDM_HAVE_MPI
  if (started_) MPI_Finalize();
#endif
}

#ifdef MLDM_HAVE_MPI
namespace {
// Where each rank's text starts in the concatenation of all of them.
std::vector<int> Offsets(const std::vector<int>& sizes) {
  std::vector<int> offsets(sizes.size());
  long long total = 0;
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    offsets[r] = static_cast<int>(total);
    total += sizes[r];
    if (total > 2000000000LL) throw std::runtime_error("MPI: the ranks' results are over 2 GB");
  }
  return offsets;
}

std::vector<std::string> Split(const std::string& all, const std::vector<int>& sizes, const std::vector<int>& offsets) {
  std::vector<std::string> out;
  for (std::size_t r = 0; r < sizes.size(); ++r)
    out.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(sizes[r])));
  return out;
}

int CheckedSize(const std::string& mine) {
  if (mine.size() > 2000000000u) throw std::runtime_error("MPI: a rank's result is over 2 GB");
  return static_cast<int>(mine.size());
}
}  // namespace
#endif

std::vector<std::string> MpiSession::Gather(const std::string& mine) const {
  if (size_ <= 1) return {mine};
#ifdef MLDM_HAVE_MPI
  int n = CheckedSize(mine);
  std::vector<int> sizes(static_cast<std::size_t>(size_)), offsets;
  MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank_ == 0) {
    offsets = Offsets(sizes);
    all.resize(static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(sizes.back()));
  }
  MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (rank_ != 0) return {};
  return Split(all, sizes, offsets);
#else
  return {mine};
#endif
}

std::vector<std::string> MpiSession::AllGather(const std::string& mine) const {
  if (size_ <= 1) return {mine};
#ifdef MLDM_HAVE_MPI
  int n = CheckedSize(mine);
  std::vector<int> sizes(static_cast<std::size_t>(size_));
  MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
  const std::vector<int> offsets = Offsets(sizes);
  std::string all(static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(sizes.back()), '\0');
  MPI_Allgatherv(mine.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD);
  return Split(all, sizes, offsets);
#else
  return {mine};
#endif
}

}  // namespace mldm
