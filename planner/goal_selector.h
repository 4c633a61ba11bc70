/// @file
/// The planner contract: what a planner kind says, and only that. Every planning cycle the
/// shared executor (planner/planner.h) updates the robot map's frontiers and the global IRM,
/// then asks the kind's selector which policy to follow (local, global or none) and to which
/// goal. The selector answers with the shared solvers of the cycle (planner/planning_cycle.h:
/// the local and global IRMs' policies, A*, the kinodynamic planner). The executor then falls
/// back to a whole-map route if nothing was chosen, activates the plan, tracks it behind the
/// safety layer and watches it (docs/PLANNER.md, "Robustness").
///
/// A selector is part of the planner's state: whatever it keeps between cycles (MLDM's policy
/// histories, HCP's committed frontier, NBV's viewpoint and random stream) is copied with a
/// snapshot, so it must be a plain copyable value (`Selector<Derived>` gives the copy).
#pragma once

#include <memory>
#include <string>

#include "planner/frontier.h"
#include "planner/policy.h"

namespace mldm::planner {

class PlanningCycle;

class GoalSelector {
 public:
  virtual ~GoalSelector() = default;
  virtual std::unique_ptr<GoalSelector> Clone() const = 0;

  /// One planning cycle: fills the policies it evaluated (d.local, d.global), the choice
  /// (d.chosen, kNone for none) and its reason (d.reason).
  virtual void Select(PlanningCycle& cycle, Decision& d) = 0;

  /// The frontiers the cycle extracts from the robot map: `shared.source` ("coverage", the
  /// edge of the covered area) unless the kind has its own (HFE's planner.hfe.frontiers).
  virtual std::string FrontierSource(const FrontierParams& shared) const { return shared.source; }
  /// Whether the kind has a global layer: when it chose nothing while frontiers remain, the
  /// executor routes to the best of them over the whole map (and, if every frontier has failed
  /// once, forgives them and tries again). NBV has none.
  virtual bool HasGlobalLayer() const { return true; }
  /// Whether the idle watchdog watches the kind's local policy (a local policy that covers
  /// nothing for exec.idle_timeout_s has its goal area written off). NBV's viewpoints, reported
  /// as its local policy, are not a coverage policy, so they are not watched.
  virtual bool WatchesLocalIdle() const { return true; }
  /// Told when the executor's whole-map route (not the retry) became the plan: HCP and HFE keep
  /// its frontier as their committed one.
  virtual void OnWholeMapPlan(const PolicyEval& /*global*/) {}
};

/// The base of a concrete selector: its copy is its Clone, so nothing can be forgotten.
template <class Derived>
class Selector : public GoalSelector {
 public:
  std::unique_ptr<GoalSelector> Clone() const final {
    return std::make_unique<Derived>(static_cast<const Derived&>(*this));
  }
};

/// A polymorphic value: copies deep-copy the object (its Clone), so a struct holding one keeps
/// the default copy.
template <class T>
class ClonedPtr {
 public:
  ClonedPtr() = default;
  explicit ClonedPtr(std::unique_ptr<T> p) : p_(std::move(p)) {}
  ClonedPtr(const ClonedPtr& o) : p_(o.p_ ? o.p_->Clone() : nullptr) {}
  ClonedPtr(ClonedPtr&&) noexcept = default;
  ClonedPtr& operator=(const ClonedPtr& o) {
    if (this != &o) p_ = o.p_ ? o.p_->Clone() : nullptr;
    return *this;
  }
  ClonedPtr& operator=(ClonedPtr&&) noexcept = default;
  T* operator->() const { return p_.get(); }
  T& operator*() const { return *p_; }
  explicit operator bool() const { return p_ != nullptr; }

 private:
  std::unique_ptr<T> p_;
};

}  // namespace mldm::planner
