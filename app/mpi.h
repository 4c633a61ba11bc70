// Open MPI for `mldm-ast search` (docs/SEARCH.md), when the build has it (MLDM_HAVE_MPI): the
// processes of `mpirun -np N` share a campaign's trees and rank 0 gathers what they found.
// Without MPI, or when not started by mpirun, everything is one process of rank 0.
#pragma once

#include <string>
#include <vector>

namespace mldm {

// The rank and size mpirun gave this process, read from its environment before MPI starts
// (OMPI_COMM_WORLD_RANK and _SIZE, or PMIX_RANK and PMI_SIZE), so that bad input can be
// reported, and files named, before any communication; {0, 1} when not under mpirun.
struct MpiPlace {
  int rank = 0, size = 1;
};
MpiPlace MpiPlaceFromEnvironment();
// Whether this build can run under mpirun.
bool MpiAvailable();

// MPI for its lifetime (MPI_Init_thread, funneled: only this thread communicates), when
// size > 1; otherwise nothing.
class MpiSession {
 public:
  explicit MpiSession(const MpiPlace& place);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0 gets every rank's text, in rank order; the others get nothing.
  std::vector<std::string> Gather(const std::string& mine) const;
  // Every rank gets every rank's text, in rank order.
  std::vector<std::string> AllGather(const std::string& mine) const;

 private:
  int rank_ = 0, size_ = 1;
  bool started_ = false;
};

}  // namespace mldm
