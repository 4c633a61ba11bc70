/// @file
/// What one planning cycle decides: the coverage policies it evaluated, with the terms of
/// Algorithm 1 (the paper, Section IV), and which one it chose, and why.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "planner/kinodynamic.h"
#include "sim/geometry.h"

namespace mldm::planner {

enum class PolicyKind : std::uint8_t { kNone, kLocal, kGlobal };
const char* PolicyName(PolicyKind k);  ///< "none", "local", "global"

/// One policy as evaluated in a cycle: the terms of Algorithm 1.
struct PolicyEval {
  bool found = false;
  double utility = 0.0;      ///< U (Eq. 3)
  double risk = 0.0;         ///< J (Section IV-C)
  double discrepancy = 0.0;  ///< D (Eq. 9)
  double history = 0.0;      ///< h
  double p_hat = 0.0;        ///< h / (J D) (Eq. 8)
  sim::Vec2 goal;
  int frontier = -1;         ///< global: the frontier node
  std::vector<sim::Vec2> route;  ///< the policy itself: local path cells, or graph nodes to the frontier
  std::vector<sim::Vec2> astar_path;
  KinoResult kino;
};

struct Decision {
  double time_s = 0.0;
  PolicyKind chosen = PolicyKind::kNone;
  std::string reason;  ///< argmax | j_max | d_max | only | committed | none | ... (docs/PLANNER.md)
  PolicyEval local, global;
  std::vector<std::pair<sim::Vec2, double>> frontiers;  ///< the global IRM's frontier nodes and gains (recorded runs only)
  /// The global IRM then (recorded runs with RecordIrmPerCycle only): its live nodes, and its
  /// live edges as pairs of indices into them.
  std::vector<sim::Vec2> irm_nodes;
  std::vector<std::pair<int, int>> irm_edges;
  /// The evaluation of the chosen policy (the local one when none was chosen).
  const PolicyEval& Chosen() const { return chosen == PolicyKind::kGlobal ? global : local; }
};

}  // namespace mldm::planner
