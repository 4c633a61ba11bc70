#include "ast/mcts.h"

#include <algorithm>
#include <cmath>

namespace mldm::ast {

namespace {
const SolverConfig& Validated(const SolverConfig& config) {
  config.Validate();
  return config;
}
}  // namespace

double UcbScore(double q, std::int64_t visits, std::int64_t parent_visits, double c) {
  return q + c * std::sqrt(std::log(static_cast<double>(parent_visits)) / static_cast<double>(visits));
}

double NormalizedQ(double q, double lo, double hi) {
  // A range or a Q that is not finite (a system reporting an infinite distance or likelihood)
  // must not turn every score into NaN: an infinite Q is the end it lies at, a NaN the bottom.
  if (std::isnan(q)) return 0.0;
  if (!(std::isfinite(lo) && std::isfinite(hi) && hi > lo)) return q == INFINITY ? 1.0 : q == -INFINITY ? 0.0 : 0.5;
  return std::clamp((q - lo) / (hi - lo), 0.0, 1.0);
}

Mcts::Mcts(Simulation& sim, const SolverConfig& config)
    : sim_(sim), config_(Validated(config)), progress_(config_, sim), rng_(config.seed, "ast.mcts") {
  if (config_.mcts.normalize == "tree") normalize_ = Normalize::kTree;
  else if (config_.mcts.normalize == "siblings") normalize_ = Normalize::kSiblings;
  sim_.Reset(config_.reset_seed);
  Node root;
  root.step.distance = sim_.Distance();
  root.snapshot = sim_.Save();
  stored_bytes_ = static_cast<std::int64_t>(root.snapshot->Bytes());
  nodes_.push_back(std::move(root));
  stored_snapshots_ = 1;
}

bool Mcts::MayStore() const {
  if (stored_snapshots_ > config_.mcts.max_snapshots) return false;
  const double cap = config_.mcts.max_snapshot_mb * config_.mcts.snapshot_share * 1048576.0;
  return config_.mcts.max_snapshot_mb <= 0.0 || static_cast<double>(stored_bytes_) < cap;
}

void Mcts::LoadState(std::size_t node) {
  std::size_t stored = node;
  replay_path_.clear();
  while (!nodes_[stored].snapshot) {
    replay_path_.push_back(stored);
    stored = nodes_[stored].parent;
  }
  sim_.Restore(*nodes_[stored].snapshot);
  for (auto it = replay_path_.rbegin(); it != replay_path_.rend(); ++it) progress_.Replay(sim_, nodes_[*it].action);
}

std::size_t Mcts::Expand(std::size_t parent) {
  LoadState(parent);
  Node child;
  child.parent = parent;
  child.action = rng_.NextU64();
  child.depth = nodes_[parent].depth + 1;
  child.step = progress_.Step(sim_, child.action);
  child.terminal = progress_.EndsEpisode(child.step, static_cast<std::size_t>(child.depth));
  // A terminal node is never stepped from, so its state is never needed.
  if (!child.terminal && child.depth % config_.mcts.snapshot_every == 0 && MayStore()) {
    child.snapshot = sim_.Save();
    ++stored_snapshots_;
    stored_bytes_ += static_cast<std::int64_t>(child.snapshot->Bytes());
  }
  const std::size_t index = nodes_.size();
  nodes_.push_back(std::move(child));
  nodes_[parent].children.push_back(index);
  return index;
}

std::size_t Mcts::SelectChild(std::size_t node) const {
  const Node& n = nodes_[node];
  const std::int64_t parent_visits = Descents(node);
  std::size_t best = n.children.front();
  double lo = return_lo_, hi = return_hi_;
  if (normalize_ == Normalize::kSiblings) {
    lo = INFINITY;
    hi = -INFINITY;
    for (std::size_t c : n.children) {
      if (!std::isfinite(nodes_[c].q)) continue;
      lo = std::min(lo, nodes_[c].q);
      hi = std::max(hi, nodes_[c].q);
    }
  }
  double best_score = -INFINITY;
  for (std::size_t c : n.children) {
    const double q = normalize_ == Normalize::kNone ? nodes_[c].q : NormalizedQ(nodes_[c].q, lo, hi);
    const double score = UcbScore(q, nodes_[c].visits, parent_visits, config_.mcts.c);
    if (score > best_score) {
      best_score = score;
      best = c;
    }
  }
  return best;
}

double Mcts::Rollout(std::size_t node) {
  const Node& start = nodes_[node];
  std::size_t steps = static_cast<std::size_t>(start.depth);
  double distance = start.step.distance;
  double ret = 0.0;
  while (true) {
    const std::uint64_t action = rng_.NextU64();
    const StepResult r = progress_.Step(sim_, action);
    ++steps;
    const bool last = progress_.EndsEpisode(r, steps);
    ret += StepReward(config_.reward, r, distance, last);
    distance = r.distance;
    rollout_actions_.push_back(action);
    rollout_log_likelihoods_.push_back(r.log_likelihood);
    if (last) {
      if (r.event) RecordFailure(r.event_kind, r.distance);
      return ret;
    }
  }
}

void Mcts::RecordFailure(int event_kind, double distance) {
  // The episode: the steps into the nodes of path_ after the root, then the rollout's.
  auto steps = [&](auto&& visit) {
    for (std::size_t i = 1; i < path_.size(); ++i) visit(nodes_[path_[i]].action, nodes_[path_[i]].step.log_likelihood);
    for (std::size_t i = 0; i < rollout_actions_.size(); ++i) visit(rollout_actions_[i], rollout_log_likelihoods_[i]);
  };
  double total = 0.0;
  steps([&](std::uint64_t, double ll) { total += ll; });
  progress_.RecordFailure(event_kind, total, distance, [&] {
    Trace t;
    steps([&](std::uint64_t action, double ll) {
      t.actions.push_back(action);
      t.log_likelihoods.push_back(ll);
    });
    return t;
  });
}

void Mcts::Iterate() {
  path_.assign(1, 0);
  // Empty unless this iteration rolls out: RecordFailure reads them.
  rollout_actions_.clear();
  rollout_log_likelihoods_.clear();
  double leaf_return = 0.0;
  while (true) {
    const std::size_t n = path_.back();
    if (nodes_[n].terminal) {
      progress_.CountTerminalRevisit();  // no step: a unit of a step budget all the same
      break;
    }
    if (nodes_[n].depth >= config_.mcts.max_depth) {
      LoadState(n);
      leaf_return = Rollout(n);
      break;
    }
    // Counting this pass, so that a node passed through N times has ceil(k N^alpha) children.
    const double widen_to = config_.mcts.k * std::pow(static_cast<double>(Descents(n) + 1), config_.mcts.alpha);
    if (static_cast<double>(nodes_[n].children.size()) < widen_to) {
      const std::size_t child = Expand(n);
      path_.push_back(child);
      const Node& c = nodes_[child];
      if (c.terminal) {
        if (c.step.event) RecordFailure(c.step.event_kind, c.step.distance);
      } else {
        leaf_return = Rollout(child);
      }
      break;
    }
    path_.push_back(SelectChild(n));
  }
  // Back up: each node's return is its step's reward plus the return below it.
  double ret = leaf_return;
  for (std::size_t i = path_.size(); i-- > 1;) {
    Node& node = nodes_[path_[i]];
    const Node& parent = nodes_[path_[i - 1]];
    ret += StepReward(config_.reward, node.step, parent.step.distance, node.terminal);
    if (std::isfinite(ret)) {
      return_lo_ = std::min(return_lo_, ret);
      return_hi_ = std::max(return_hi_, ret);
    }
    ++node.visits;
    node.q += (ret - node.q) / static_cast<double>(node.visits);
  }
  ++nodes_[0].visits;
  progress_.EndIteration();
}

SolverResult Mcts::Run() {
  while (progress_.BudgetLeft()) Iterate();
  SolverResult result = progress_.Result();
  result.stats.tree_nodes = static_cast<std::int64_t>(nodes_.size());
  result.stats.stored_snapshots = stored_snapshots_;
  result.stats.stored_snapshot_bytes = stored_bytes_;
  return result;
}

SolverResult RunMcts(Simulation& sim, const SolverConfig& config) { return Mcts(sim, config).Run(); }

}  // namespace mldm::ast
