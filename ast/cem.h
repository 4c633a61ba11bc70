/// @file
/// The cross-entropy method over the disturbances' Gaussian proposals (Rubinstein): each
/// generation samples episodes under the current proposal, ranks them by failure and distance,
/// and refits the proposal to the elite. The failures found are reported with their nominal
/// log-likelihoods; the proposal itself is what importance sampling later builds on.
#pragma once

#include <vector>

#include "ast/simulation.h"
#include "ast/solver.h"

namespace mldm::ast {

/// The simulation must accept proposals and expose its last disturbance (sim::InputError
/// otherwise). When `fitted` is given it receives the last proposal: one for every step, or
/// with CemParams::per_step one per step (steps beyond its end are nominal).
SolverResult RunCem(Simulation& sim, const SolverConfig& config, std::vector<Proposal>* fitted = nullptr);

}  // namespace mldm::ast
