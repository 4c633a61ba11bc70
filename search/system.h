/// @file
/// A system under stress as the stress command, case files and replay see it: an ast::Simulation
/// that can also say what its trajectory was (a fingerprint) and where and when its failure
/// happened, so that a found failure can be kept as a case and checked again later.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "ast/simulation.h"

namespace mldm::search {

/// Where and when an episode's failure happened, in the system's own terms: for the robot,
/// simulated seconds and metres in the world frame; for walk1d, the step and the walk's value.
struct EventInfo {
  bool happened = false;
  std::string kind;     ///< one of EventKinds(), when happened
  double time_s = 0.0;  ///< robot: simulated time; walk1d: the step
  double x = 0.0, y = 0.0;  ///< robot: the robot's position; walk1d: x = the walk's value, y = 0
  bool operator==(const EventInfo&) const = default;
};

class System : public ast::Simulation {
 public:
  /// "robot" or "walk1d": the kind a case file names.
  virtual std::string Kind() const = 0;
  /// A 64-bit hash of the trajectory since Reset: two runs with equal fingerprints followed the
  /// same trajectory, barring a collision. Part of the state (Save/Restore keep it).
  virtual std::uint64_t TrajectoryFingerprint() const = 0;
  /// The failure of the current episode, if one happened.
  virtual EventInfo Event() const = 0;
  /// What the system was doing when its failure happened, as a short word that campaigns
  /// cluster failures by (docs/SEARCH.md): the robot's active policy ("local", "global" or
  /// "none"), walk1d's side of the crossing ("up" or "down"). Read right after the failure's
  /// step; "" where a system has no such notion.
  virtual std::string FailureState() const { return ""; }
};

/// A fingerprint as case files write it: 16 lower-case hex digits.
std::string FingerprintHex(std::uint64_t fingerprint);

}  // namespace mldm::search
