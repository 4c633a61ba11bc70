// `mldm-ast search`: a failure-search campaign (search/campaign.h) with progress, checkpoints,
// resume, clustering and a report; across processes under mpirun (docs/SEARCH.md).
#pragma once

#include <cstdint>
#include <string>

#include "app/common.h"

namespace mldm {

struct SearchArgs : SystemArgs {
  std::string solver;   // empty: mcts
  std::int64_t iterations = 0;
  double hours = 0.0;
  std::int64_t tree_iterations = 0;  // 0: 100 on the robot, 1000 on walk1d
  double cell = 0.0;                 // 0: 5 m on the robot, 1 on walk1d
  int threads = 0;                   // 0: all cores
  std::uint64_t seed = 1;
  bool seed_given = false;
  std::uint64_t reset_seed = 1;
  bool reset_seed_given = false;
  std::string out;
  std::string resume;  // a campaign directory
  double checkpoint_s = 60.0;
  int pictures = -1;   // -1: every cluster
  bool json = false;
};

int Search(const SearchArgs& args);

}  // namespace mldm
