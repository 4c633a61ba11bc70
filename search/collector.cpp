#include "search/collector.h"

#include <algorithm>
#include <stdexcept>

namespace mldm::search {

void Collector::After(std::uint64_t action, const ast::StepResult& r, const ast::Proposal* proposal) {
  actions_.push_back(action);
  log_likelihoods_.push_back(r.log_likelihood);
  if (proposal) proposals_.push_back(*proposal);
  if (!r.event) return;
  const EventInfo event = system_.Event();
  Failure f;
  f.kind = kinds_.at(static_cast<std::size_t>(r.event_kind));
  f.x = event.x;
  f.y = event.y;
  f.time_s = event.time_s;
  f.state = system_.FailureState();
  f.tree = tree_;
  f.ordinal = failures_++;
  ++by_kind_[static_cast<std::size_t>(r.event_kind)];
  const double ll = ast::TotalLogLikelihood(log_likelihoods_);
  best_ = std::max(best_, ll);
  const ClusterKey key = KeyOf(f, clusters_.cell());
  if (!clusters_.WouldKeep(key, ll, f.tree, f.ordinal)) {
    clusters_.Count(key);
    return;
  }
  ast::Trace& t = f.trace;
  t.reset_seed = reset_seed_;
  t.actions = actions_;
  // An episode is replayed under proposals only if every step had one (the cross-entropy
  // method's always do); a mix cannot be written as a case.
  if (proposals_.size() == actions_.size()) t.proposals = proposals_;
  else if (!proposals_.empty()) throw std::logic_error("campaign: an episode mixes nominal steps and proposals");
  t.log_likelihoods = log_likelihoods_;
  t.log_likelihood = ll;
  t.event = true;
  t.event_kind = f.kind;
  t.distance = r.distance;
  clusters_.Add(f);
}

}  // namespace mldm::search
