// Risk-aware meta-level decision making, Algorithm 1 of the paper, as pure functions so that
// each branch can be checked on hand-built cases.
#pragma once

#include <deque>
#include <string>
#include <utility>

namespace mldm::planner {

struct MldmParams {
  double history_window_s = 10.0;  // h counts the cycles in this window that found the policy
  double j_max = 4.0;              // Algorithm 1's J_max (risk x metres)
  double d_max = 4.0;              // Algorithm 1's D_max (metres, summed over the N points)
  double j_floor = 0.05;           // J and D below these floors count as the floor: no division by zero
  double d_floor = 0.1;
};

// The terms of Algorithm 1 for one policy.
struct PolicyTerms {
  bool found = false;
  double utility = 0.0;      // U (Eq. 3)
  double risk = 0.0;         // J (Section IV-C)
  double discrepancy = 0.0;  // D (Eq. 9)
};

// h: the cycles within the window before `now` (inclusive) whose search found the policy.
int PolicyHistory(const std::deque<std::pair<double, bool>>& history, double now, double window_s);

// P_hat = h / (J D) (Eq. 8), with J and D floored; a policy not found has P_hat = 0.
double PHat(const PolicyTerms& t, int h, const MldmParams& p);

enum class Choice : unsigned char { kNone, kLocal, kGlobal };
struct Decided {
  Choice choice = Choice::kNone;
  std::string reason;  // argmax | j_max | d_max | only | none
};

// Algorithm 1: with both policies found, the argmax of P_hat U (ties to local); if the chosen
// one has J > J_max (checked first) or D > D_max, the other instead. With one found, that one;
// with none, none.
Decided Decide(const PolicyTerms& local, double p_local, const PolicyTerms& global, double p_global, const MldmParams& p);

}  // namespace mldm::planner
