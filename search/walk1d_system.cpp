#include "search/walk1d_system.h"

#include <bit>
#include <stdexcept>

namespace mldm::search {

namespace {

// One round of the splitmix64 finalizer over the running hash and the next value: every bit of
// either changes about half the bits of the result.
std::uint64_t Mix(std::uint64_t hash, double value) {
  std::uint64_t z = hash ^ std::bit_cast<std::uint64_t>(value);
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr std::uint64_t kFingerprintStart = 0x77616c6b31640000ULL;  // "walk1d"

}  // namespace

struct Walk1dSystem::State : ast::SimState {
  std::shared_ptr<const ast::SimState> walk;
  std::uint64_t fingerprint = 0;
  EventInfo event;
};

Walk1dSystem::Walk1dSystem(const ast::Walk1dParams& params) : params_(params), walk_(params) { Reset(0); }

void Walk1dSystem::Reset(std::uint64_t seed) {
  walk_.Reset(seed);
  fingerprint_ = Mix(kFingerprintStart, walk_.x());
  event_ = EventInfo{};
}

ast::StepResult Walk1dSystem::After(const ast::StepResult& r) {
  fingerprint_ = Mix(fingerprint_, walk_.x());
  if (r.event && !event_.happened) {
    event_.happened = true;
    event_.kind = walk_.EventKinds().at(static_cast<std::size_t>(r.event_kind));
    event_.time_s = walk_.t();
    event_.x = walk_.x();
    event_.y = 0.0;
  }
  return r;
}

std::shared_ptr<const ast::SimState> Walk1dSystem::Save() const {
  auto s = std::make_shared<State>();
  s->walk = walk_.Save();
  s->fingerprint = fingerprint_;
  s->event = event_;
  return s;
}

void Walk1dSystem::Restore(const ast::SimState& state) {
  const auto* s = dynamic_cast<const State*>(&state);
  if (!s) throw std::invalid_argument("Walk1dSystem::Restore: not a Walk1dSystem state");
  walk_.Restore(*s->walk);
  fingerprint_ = s->fingerprint;
  event_ = s->event;
}

}  // namespace mldm::search
