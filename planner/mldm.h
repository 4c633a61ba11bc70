/// @file
/// Risk-aware meta-level decision making, Algorithm 1 of the paper, as pure functions so that
/// each branch can be checked on hand-built cases.
#pragma once

#include <deque>
#include <string>
#include <utility>

namespace mldm::planner {

struct MldmParams {
  double history_window_s = 10.0;  ///< h counts the cycles in this window that found the policy
  double j_max = 4.0;              ///< Algorithm 1's J_max (risk x metres)
  double d_max = 4.0;              ///< Algorithm 1's D_max (metres, summed over the N points)
  double j_floor = 0.05;           ///< J and D below these floors count as the floor: no division by zero
  double d_floor = 0.1;
  /// Hysteresis beyond the paper: the policy being followed keeps the argmax unless the other's
  /// P_hat U is more than (1 + switch_margin) times its own (0: Algorithm 1 as written). 0.25
  /// cuts the switches by a quarter without losing coverage (docs/PLANNER.md, "Switching").
  double switch_margin = 0.25;
  /// Beyond the paper: while the global policy is followed, its candidate stays the frontier it
  /// set out for (until within keep_reach_m, gone or unreachable) rather than the best frontier
  /// of each cycle; the local policy can still win the argmax on the way (Sec. V's global to
  /// local). 0: a fresh global candidate every cycle, Algorithm 1 as written.
  int keep_global = 1;
  double keep_reach_m = 3.0;
};

/// The terms of Algorithm 1 for one policy.
struct PolicyTerms {
  bool found = false;
  double utility = 0.0;      ///< U (Eq. 3)
  double risk = 0.0;         ///< J (Section IV-C)
  double discrepancy = 0.0;  ///< D (Eq. 9)
};

/// h: the cycles within the window before `now` (inclusive) whose search found the policy.
int PolicyHistory(const std::deque<std::pair<double, bool>>& history, double now, double window_s);

/// P_hat = h / (J D) (Eq. 8), with J and D floored; a policy not found has P_hat = 0.
double PHat(const PolicyTerms& t, int h, const MldmParams& p);

enum class Choice : unsigned char { kNone, kLocal, kGlobal };
struct Decided {
  Choice choice = Choice::kNone;
  std::string reason;  ///< argmax | j_max | d_max | only | none
};

/// Algorithm 1: with both policies found, the argmax of P_hat U (ties to local; the incumbent,
/// the policy being followed, with its P_hat U times 1 + switch_margin); if the chosen one has
/// J > J_max (checked first) or D > D_max, the other instead. With one found, that one; with
/// none, none.
Decided Decide(const PolicyTerms& local, double p_local, const PolicyTerms& global, double p_global, const MldmParams& p,
               Choice incumbent = Choice::kNone);

}  // namespace mldm::planner
