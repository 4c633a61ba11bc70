#include "ast/simulation.h"

#include <stdexcept>

namespace mldm::ast {

StepResult Simulation::StepUnder(std::uint64_t, const Proposal&) {
  throw std::logic_error("this simulation does not sample under a proposal (AcceptsProposal() is false)");
}

}  // namespace mldm::ast
