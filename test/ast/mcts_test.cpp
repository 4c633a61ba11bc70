#include "ast/mcts.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ast/walk1d.h"
#include "sim/input.h"
#include "test_support.h"

namespace mldm::ast {
namespace {

// A walk that never fails within its horizon, so that every node below max_depth widens.
Walk1dParams NoFailure() {
  Walk1dParams p;
  p.threshold = 1e9;
  p.horizon = 30;
  return p;
}

SolverConfig Iterations(int n) {
  SolverConfig c;
  c.budget.iterations = n;
  return c;
}

TEST(Mcts, ProgressiveWideningGivesCeilKNAlphaChildren) {
  for (const auto& [k, alpha] : {std::pair{1.0, 0.5}, {0.5, 0.7}, {1.0, 0.0}, {0.3, 1.0}}) {
    for (int n : {1, 2, 5, 37, 200}) {
      Walk1d w(NoFailure());
      SolverConfig c = Iterations(n);
      c.mcts.k = k;
      c.mcts.alpha = alpha;
      c.mcts.max_depth = 8;
      Mcts mcts(w, c);
      mcts.Run();
      const auto& nodes = mcts.nodes();
      EXPECT_EQ(nodes[0].children.size(), std::ceil(k * std::pow(n, alpha))) << k << " " << alpha << " " << n;
      // Every other node: N is its visits less the one that created it, and a node never
      // passed through (N = 0) or at the depth limit has no children.
      for (std::size_t i = 1; i < nodes.size(); ++i) {
        const auto& node = nodes[i];
        const auto passes = static_cast<double>(node.visits - 1);
        const double expected = node.depth >= 8 || passes == 0 ? 0.0 : std::ceil(k * std::pow(passes, alpha));
        ASSERT_EQ(static_cast<double>(node.children.size()), expected) << "node " << i << " k " << k << " alpha " << alpha;
      }
    }
  }
}

TEST(Mcts, UcbScoreIsMeanPlusExplorationBonus) {
  EXPECT_DOUBLE_EQ(UcbScore(-2.0, 4, 100, 3.0), -2.0 + 3.0 * std::sqrt(std::log(100.0) / 4.0));
  EXPECT_DOUBLE_EQ(UcbScore(-2.0, 4, 1, 3.0), -2.0);  // ln 1 = 0: the first choice is greedy
}

TEST(Mcts, UcbConcentratesOnTheBestFirstSeedOfATwoStepProblem) {
  testing::TwoStep sim;
  SolverConfig c = Iterations(400);
  c.mcts.c = 0.01;  // the values differ by hundredths: a small c exploits them
  Mcts mcts(sim, c);
  const SolverResult result = mcts.Run();
  const auto& nodes = mcts.nodes();
  ASSERT_EQ(nodes[0].children.size(), 20u);  // ceil(sqrt(400))
  std::size_t best = 0, most_visited = 0;
  for (std::size_t child : nodes[0].children) {
    const auto& n = nodes[child];
    // Every continuation fails at once, with log-likelihood 0: Q is exactly the first step's.
    EXPECT_EQ(n.q, testing::TwoStep::FirstStepLogLikelihood(n.action));
    if (best == 0 || n.q > nodes[best].q) best = child;
    if (most_visited == 0 || n.visits > nodes[most_visited].visits) most_visited = child;
  }
  // Greedy but for a small bonus, the search moves to each better child as widening finds it,
  // and the best one, once found, takes most of the iterations.
  EXPECT_EQ(most_visited, best);
  ASSERT_FALSE(result.failures.empty());
  EXPECT_EQ(result.failures[0].actions.front(), nodes[best].action);
  EXPECT_EQ(result.failures[0].log_likelihood, nodes[best].q);
  EXPECT_EQ(result.failures[0].EventStep(), 2u);
}

TEST(Mcts, AMemoryCapReplaysFromTheNearestSnapshotWithTheSameResult) {
  SolverConfig c = Iterations(3000);
  c.mcts.max_depth = 20;
  c.mcts.snapshot_every = 1;  // every node may keep one, up to the caps
  Walk1d free_sim, capped_sim, none_sim;
  Mcts free(free_sim, c);
  const SolverResult uncapped = free.Run();
  c.mcts.max_snapshots = 40;
  Mcts capped(capped_sim, c);
  const SolverResult with_cap = capped.Run();
  c.mcts.max_snapshots = 0;
  Mcts none(none_sim, c);
  const SolverResult without_snapshots = none.Run();

  ASSERT_FALSE(uncapped.failures.empty());
  EXPECT_EQ(uncapped.stats.replay_steps, 0);
  EXPECT_EQ(with_cap.stats.stored_snapshots, 41);  // the root's and 40 more
  EXPECT_EQ(without_snapshots.stats.stored_snapshots, 1);
  EXPECT_GT(with_cap.stats.replay_steps, 0);
  EXPECT_GT(without_snapshots.stats.replay_steps, with_cap.stats.replay_steps);
  testing::ExpectSameSearch(uncapped, with_cap, false);
  testing::ExpectSameSearch(uncapped, without_snapshots, false);
  // The byte cap: snapshots of sizeof(State) bytes each, stored until they add up to the cap.
  c.mcts.max_snapshots = 1000000;
  const double one = static_cast<double>(uncapped.stats.stored_snapshot_bytes) / static_cast<double>(uncapped.stats.stored_snapshots);
  c.mcts.max_snapshot_mb = 30.5 * one / 1048576.0;  // room for 31 (the root's among them)
  Walk1d bytes_sim;
  const SolverResult byte_capped = Mcts(bytes_sim, c).Run();
  EXPECT_GT(one, 0.0);
  EXPECT_EQ(byte_capped.stats.stored_snapshots, 31);
  EXPECT_EQ(byte_capped.stats.stored_snapshot_bytes, static_cast<std::int64_t>(31 * one));
  EXPECT_GT(byte_capped.stats.replay_steps, 0);
  testing::ExpectSameSearch(uncapped, byte_capped, false);
  // Half of the cap for this tree (a campaign's share) stores half as many.
  c.mcts.max_snapshot_mb = 61.0 * one / 1048576.0;
  c.mcts.snapshot_share = 0.5;
  Walk1d share_sim;
  EXPECT_EQ(Mcts(share_sim, c).Run().stats.stored_snapshots, 31);
  // The same tree, and the same state loaded for its deepest node.
  ASSERT_EQ(free.nodes().size(), none.nodes().size());
  std::size_t deepest = 0;
  for (std::size_t i = 0; i < free.nodes().size(); ++i) {
    ASSERT_EQ(free.nodes()[i].action, none.nodes()[i].action);
    ASSERT_EQ(free.nodes()[i].visits, none.nodes()[i].visits);
    ASSERT_EQ(free.nodes()[i].q, none.nodes()[i].q);
    if (!free.nodes()[i].terminal && free.nodes()[i].depth > free.nodes()[deepest].depth) deepest = i;
  }
  EXPECT_GE(free.nodes()[deepest].depth, 5);
  free.LoadState(deepest);
  none.LoadState(deepest);
  EXPECT_EQ(free_sim.x(), none_sim.x());
  EXPECT_EQ(none_sim.t(), free.nodes()[deepest].depth);
}

TEST(Mcts, SparseSnapshotsKeepOnlyEveryKthDepthAndReplayTheRestWithTheSameResult) {
  SolverConfig c = Iterations(3000);
  c.mcts.max_depth = 20;
  c.mcts.snapshot_every = 1;
  Walk1d dense_sim, sparse_sim;
  Mcts dense(dense_sim, c);
  const SolverResult every = dense.Run();
  c.mcts.snapshot_every = 4;
  Mcts sparse(sparse_sim, c);
  const SolverResult fourth = sparse.Run();
  ASSERT_FALSE(every.failures.empty());
  testing::ExpectSameSearch(every, fourth, false);
  std::int64_t dense_stored = 0, sparse_stored = 0;
  for (std::size_t i = 0; i < sparse.nodes().size(); ++i) {
    const auto& n = sparse.nodes()[i];
    dense_stored += dense.nodes()[i].snapshot ? 1 : 0;
    sparse_stored += n.snapshot ? 1 : 0;
    // Exactly the non-terminal nodes at depths 0, 4, 8, ... keep one.
    EXPECT_EQ(static_cast<bool>(n.snapshot), !n.terminal && n.depth % 4 == 0) << "node " << i << " depth " << n.depth;
  }
  EXPECT_EQ(sparse_stored, fourth.stats.stored_snapshots);
  EXPECT_LT(4 * sparse_stored, 2 * dense_stored);  // far fewer than half
  EXPECT_GT(fourth.stats.replay_steps, 0);
  // Each node's state, loaded by replay from its nearest stored ancestor, is the dense tree's.
  for (std::size_t i = 0; i < sparse.nodes().size(); ++i) {
    if (sparse.nodes()[i].terminal) continue;
    dense.LoadState(i);
    sparse.LoadState(i);
    ASSERT_EQ(dense_sim.x(), sparse_sim.x()) << "node " << i;
    ASSERT_EQ(dense_sim.t(), sparse_sim.t()) << "node " << i;
  }
}

TEST(Mcts, TerminalNodesKeepNoSnapshotAndTheTreeStaysWithinMaxDepth) {
  Walk1d w;
  SolverConfig c = Iterations(2000);
  c.mcts.max_depth = 4;
  c.mcts.snapshot_every = 1;  // otherwise only some of the non-terminal nodes keep one
  Mcts mcts(w, c);
  mcts.Run();
  for (const auto& n : mcts.nodes()) {
    EXPECT_LE(n.depth, 4);
    EXPECT_EQ(n.snapshot == nullptr, n.terminal);
  }
}


std::vector<std::int64_t> RootVisits(double scale, const std::string& normalize, double c) {
  testing::TwoStep sim(scale);
  SolverConfig config = Iterations(400);
  config.mcts.normalize = normalize;
  config.mcts.c = c;
  Mcts mcts(sim, config);
  mcts.Run();
  std::vector<std::int64_t> visits;
  for (std::size_t child : mcts.nodes()[0].children) visits.push_back(mcts.nodes()[child].visits);
  return visits;
}

TEST(Mcts, NormalizedQMakesTheExplorationConstantScaleFree) {
  EXPECT_EQ(NormalizedQ(-4.0, -4.0, 0.0), 0.0);
  EXPECT_EQ(NormalizedQ(0.0, -4.0, 0.0), 1.0);
  EXPECT_EQ(NormalizedQ(-1.0, -4.0, 0.0), 0.75);
  EXPECT_EQ(NormalizedQ(-3.0, -3.0, -3.0), 0.5);  // an empty range: every child alike
  // Returns scaled by 1024 (a power of two, so that the scaled arithmetic is exact): the same
  // tree with normalized Q, whatever c.
  for (const std::string normalize : {"siblings", "tree"}) {
    for (double c : {0.05, 0.3, 2.0}) {
      const auto a = RootVisits(1.0, normalize, c), b = RootVisits(1024.0, normalize, c);
      EXPECT_EQ(a, b) << normalize << " c " << c;
    }
  }
  // Raw Q: a c of 30 nats explores first steps worth up to 10 nats apart, and only exploits
  // those worth 10240 apart.
  EXPECT_NE(RootVisits(1.0, "none", 30.0), RootVisits(1024.0, "none", 30.0));
  // An unknown normalization is an input error.
  SolverConfig bad;
  bad.mcts.normalize = "minmax";
  testing::TwoStep sim(1.0);
  EXPECT_THROW(Mcts(sim, bad), sim::InputError);
}

TEST(Mcts, NormalizedQIsNeverNaN) {
  // A system may report an infinite distance or likelihood: the scores stay ordered.
  EXPECT_EQ(NormalizedQ(-INFINITY, -4.0, 0.0), 0.0);
  EXPECT_EQ(NormalizedQ(INFINITY, -4.0, 0.0), 1.0);
  EXPECT_EQ(NormalizedQ(std::nan(""), -4.0, 0.0), 0.0);
  EXPECT_EQ(NormalizedQ(-2.0, -INFINITY, 0.0), 0.5);
  EXPECT_EQ(NormalizedQ(-INFINITY, -INFINITY, -INFINITY), 0.0);
  EXPECT_EQ(NormalizedQ(-2.0, -4.0, 0.0), 0.5);
}

}  // namespace
}  // namespace mldm::ast
