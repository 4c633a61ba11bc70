/// @file
/// The campaign's watching layer: the system as a solver sees it, with every failure the
/// solver's episodes reach clustered as it happens (docs/SEARCH.md). A watching layer rather
/// than the solvers' own top k, because the clusters need every failure's place and planner
/// state, which only the system knows right after the failure's step.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ast/simulation.h"
#include "search/cluster.h"
#include "search/system.h"

namespace mldm::search {

/// The system as the solver sees it, watching every step: at each step into a failure it asks
/// the system where it happened and in which state, and clusters it, building the failure's
/// trace (the actions and per-step log-likelihoods since Reset, which it keeps in step with
/// Save and Restore) only when it would become its cluster's representative. Each failure the
/// solver counts is exactly one such step: the solvers end an episode at its failure, and MCTS
/// never steps again from a terminal node, so every failure is seen once.
class Collector final : public ast::Simulation {
 public:
  Collector(System& system, double cell, std::int64_t tree)
      : system_(system), kinds_(system.EventKinds()), clusters_(cell), tree_(tree), by_kind_(kinds_.size(), 0) {}

  std::vector<ast::Disturbance> Disturbances() const override { return system_.Disturbances(); }
  std::vector<std::string> EventKinds() const override { return kinds_; }
  void Reset(std::uint64_t seed) override {
    system_.Reset(seed);
    reset_seed_ = seed;
    actions_.clear();
    log_likelihoods_.clear();
    proposals_.clear();
  }
  ast::StepResult Step(std::uint64_t action_seed) override {
    const ast::StepResult r = system_.Step(action_seed);
    After(action_seed, r, nullptr);
    return r;
  }
  bool AcceptsProposal() const override { return system_.AcceptsProposal(); }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    const ast::StepResult r = system_.StepUnder(action_seed, proposal);
    After(action_seed, r, &proposal);
    return r;
  }
  std::span<const double> LastDisturbance() const override { return system_.LastDisturbance(); }
  double Distance() const override { return system_.Distance(); }
  std::shared_ptr<const ast::SimState> Save() const override {
    auto s = std::make_shared<State>();
    s->inner = system_.Save();
    s->actions = actions_;
    s->log_likelihoods = log_likelihoods_;
    s->proposals = proposals_;
    return s;
  }
  void Restore(const ast::SimState& state) override {
    const auto* s = dynamic_cast<const State*>(&state);
    if (!s) throw std::invalid_argument("campaign: not a state of this system");
    system_.Restore(*s->inner);
    actions_ = s->actions;
    log_likelihoods_ = s->log_likelihoods;
    proposals_ = s->proposals;
  }

  const Clusters& clusters() const { return clusters_; }
  std::int64_t failures() const { return failures_; }
  const std::vector<std::int64_t>& by_kind() const { return by_kind_; }
  double best() const { return best_; }

 private:
  struct State : ast::SimState {
    std::shared_ptr<const ast::SimState> inner;
    std::vector<std::uint64_t> actions;
    std::vector<double> log_likelihoods;
    std::vector<ast::Proposal> proposals;
    std::size_t Bytes() const override {
      std::size_t b = inner->Bytes() + actions.capacity() * sizeof(std::uint64_t) + log_likelihoods.capacity() * sizeof(double);
      for (const auto& p : proposals) b += sizeof(p) + (p.mean.capacity() + p.stddev.capacity()) * sizeof(double);
      return b;
    }
  };

  /// Keeps the step in the trace being built; at a failure, clusters it.
  void After(std::uint64_t action, const ast::StepResult& r, const ast::Proposal* proposal);

  System& system_;
  std::vector<std::string> kinds_;
  Clusters clusters_;
  std::int64_t tree_;
  std::uint64_t reset_seed_ = 0;
  std::vector<std::uint64_t> actions_;
  std::vector<double> log_likelihoods_;
  std::vector<ast::Proposal> proposals_;
  std::int64_t failures_ = 0;
  std::vector<std::int64_t> by_kind_;
  double best_ = -INFINITY;
};

}  // namespace mldm::search
