/// @file
/// How the estimators run their work (ast/estimate.h): batches of indexed episodes or
/// splitting runs on this process's TBB threads, each worker with its own simulations (one per
/// system, each episode reset or restored to its start), and, with Processes (MPI ranks), each
/// batch spread over the processes, whose results travel as bytes (a wire format of their own:
/// the same machine type on every process) so that every process gets all of them. A batch's
/// results, and so an estimate, do not depend on the threads or processes. Internal to the estimators: namespace estimation.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "ast/estimate.h"
#include "sim/input.h"
#include "sim/rng.h"

namespace mldm::ast::estimation {

/// Where an episode, or a splitting particle, starts: the system (layout) it runs in and the
/// seed it is reset with.
struct Start {
  int system = 0;
  std::uint64_t reset_seed = 0;
};

/// Per worker thread, one simulation per system, made when first needed. Marginal (no reset
/// seed given): each start draws its system and reset seed from streams of its own seed, and
/// the simulation is Reset with it. Conditional: the simulation is Reset once with the given
/// seed and every start in that system restores that state.
class Workers {
 public:
  Workers(const SimulationFactories& systems, std::optional<std::uint64_t> reset_seed)
      : systems_(systems), reset_seed_(reset_seed), local_([n = systems.size()] { return Worker{std::vector<Slot>(n)}; }) {}
  struct Slot {
    std::unique_ptr<ast::Simulation> sim;
    std::shared_ptr<const ast::SimState> root;  ///< conditional only
  };
  struct Worker {
    std::vector<Slot> slots;
  };
  Worker& Local() { return local_.local(); }
  int systems() const { return static_cast<int>(systems_.size()); }

  /// The start of the episode (or particle) whose own seed is `seed`. Streams apart from the
  /// episode's actions: a conditional estimate over one system draws nothing.
  Start StartOf(std::uint64_t seed) const {
    Start s;
    if (systems_.size() > 1) s.system = static_cast<int>(sim::Rng(seed, "system").Below(systems_.size()));
    s.reset_seed = reset_seed_ ? *reset_seed_ : sim::SplitSeed(seed, "reset");
    return s;
  }
  /// Worker w's simulation of system `system`, made if it is not yet.
  ast::Simulation& Sim(Worker& w, int system) {
    Slot& slot = w.slots[static_cast<std::size_t>(system)];
    if (!slot.sim) {
      slot.sim = systems_[static_cast<std::size_t>(system)]();
      if (reset_seed_) {
        slot.sim->Reset(*reset_seed_);
        slot.root = slot.sim->Save();
      }
    }
    return *slot.sim;
  }
  /// Worker w's simulation of the start's system, in the start's state.
  ast::Simulation& Begin(Worker& w, const Start& s) {
    ast::Simulation& sim = Sim(w, s.system);
    if (reset_seed_) sim.Restore(*w.slots[static_cast<std::size_t>(s.system)].root);
    else sim.Reset(s.reset_seed);
    return sim;
  }

 private:
  const SimulationFactories& systems_;
  std::optional<std::uint64_t> reset_seed_;
  tbb::enumerable_thread_specific<Worker> local_;
};

inline bool Cancelled(const EstimateHooks& h) { return h.cancel && h.cancel->load(std::memory_order_relaxed); }

/// Results as bytes, to send between processes (the same machine type on every one: memcpy).
class Bytes {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void Put(const std::vector<double>& v) {
    Put<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  void PutText(const std::string& t) {
    Put<std::uint64_t>(t.size());
    out_ += t;
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& s) : s_(&s) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    Take(&v, sizeof v);
    return v;
  }
  std::string GetText() {
    const std::uint64_t n = Get<std::uint64_t>();
    if (n > s_->size() - pos_) throw std::runtime_error("estimate: a process sent a truncated result");
    std::string t = s_->substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return t;
  }
  bool AtEnd() const { return pos_ == s_->size(); }
  std::vector<double> GetVector() {
    const std::uint64_t n = Get<std::uint64_t>();
    if (n > (s_->size() - pos_) / sizeof(double)) throw std::runtime_error("estimate: a process sent a truncated result");
    std::vector<double> v(static_cast<std::size_t>(n));
    Take(v.data(), v.size() * sizeof(double));
    return v;
  }

 private:
  void Take(void* to, std::size_t n) {
    if (n > s_->size() - pos_) throw std::runtime_error("estimate: a process sent a truncated result");
    if (n > 0) std::memcpy(to, s_->data() + pos_, n);
    pos_ += n;
  }
  const std::string* s_;
  std::size_t pos_ = 0;
};

/// Runs batches of indexed work (episodes, splitting runs) on this process's threads and, with
/// Processes, spreads each batch over the processes and gives every one all the results. The
/// results of a batch, and so the estimate, do not depend on threads or processes.
class Runner {
 public:
  Runner(tbb::task_arena& arena, const EstimateHooks& hooks, std::int64_t budget)
      : arena_(arena), hooks_(hooks), budget_(budget) {
    concurrency_ = arena.max_concurrency();
    if (Spread()) {
      // Every process must make the same batches: they agree on the sum of their threads.
      concurrency_ = 0;
      for (const std::string& n : hooks_.processes->all_gather(std::to_string(arena.max_concurrency())))
        concurrency_ += std::stoi(n);
    }
  }
  int Concurrency() const { return concurrency_; }
  bool stopped() const { return stopped_; }
  const EstimateHooks& hooks() const { return hooks_; }

  /// Starts the next stage of the estimate: the Map calls that follow, until the next
  /// BeginStage, cover contiguous indices from the first one's, and the journal keeps them as one
  /// stage. Stages begin in the same order whatever the threads or processes.
  void BeginStage() { ++stage_; }

  /// out[j] = run(first + j) for j < n, each process running the j with j mod size = its rank.
  /// False (and nothing in `out`) when the batch was cancelled on any process: the estimate
  /// stops there. An error on any process is thrown on every one, after the exchange (so that
  /// none waits for the others for ever). With a journal, the results it holds are decoded from
  /// it (and checked: `check(result)` returns a problem, or nullptr) instead of run, and the
  /// others are appended to it.
  template <typename T, typename Run, typename Encode, typename Decode, typename Check>
  bool Map(std::int64_t first, std::int64_t n, Run run, Encode encode, Decode decode, Check check, std::vector<T>& out) {
    EstimateJournal* journal = hooks_.journal;
    if (!journal) return RunBatch(first, n, run, encode, decode, out);
    if (stage_ < 0) throw std::logic_error("Runner::Map before BeginStage");
    const auto k = static_cast<std::size_t>(stage_);
    if (journal->stages.size() < k) throw std::logic_error("Runner: a stage was skipped");
    if (journal->stages.size() == k) journal->stages.push_back({first, {}});
    EstimateJournal::Stage& st = journal->stages[k];
    const std::int64_t end = st.first + static_cast<std::int64_t>(st.records.size());
    if (first < st.first || first > end)
      throw sim::InputError(journal->origin, "stage " + std::to_string(k), std::to_string(st.first),
                            "does not begin where this estimate's stage begins (index " + std::to_string(first) +
                                "): the checkpoint is of another estimate");
    out.clear();
    const std::int64_t held = std::min(n, end - first);
    for (std::int64_t j = 0; j < held; ++j) {
      const std::string& rec = st.records[static_cast<std::size_t>(first - st.first + j)];
      const char* problem = nullptr;
      try {
        Reader r(rec);
        out.push_back(decode(r));
        if (!r.AtEnd()) problem = "has bytes past its end";
        else problem = check(out.back());
      } catch (const std::runtime_error&) {
        problem = "is truncated";
      }
      if (problem)
        throw sim::InputError(journal->origin, "stage " + std::to_string(k) + " record " + std::to_string(first + j), "",
                              std::string("does not decode as this estimate's result: it ") + problem);
    }
    if (held == n) return true;
    std::vector<T> rest;
    if (!RunBatch(first + held, n - held, run, encode, decode, rest)) {
      out.clear();
      return false;
    }
    for (T& v : rest) {
      Bytes b;
      encode(b, v);
      st.records.push_back(b.str());
      out.push_back(std::move(v));
    }
    if (hooks_.journaled) hooks_.journaled(*journal);
    return true;
  }

  /// Map without a journal.
  template <typename T, typename Run, typename Encode, typename Decode>
  bool RunBatch(std::int64_t first, std::int64_t n, Run run, Encode encode, Decode decode, std::vector<T>& out) {
    const int rank = Spread() ? hooks_.processes->rank : 0, size = Spread() ? hooks_.processes->size : 1;
    std::vector<std::int64_t> mine;
    for (std::int64_t j = rank; j < n; j += size) mine.push_back(j);
    std::vector<T> got(mine.size());
    std::string error;
    try {
      if (!stopped_ && !Cancelled(hooks_))
        arena_.execute([&] {
          tbb::parallel_for(std::size_t{0}, mine.size(), [&](std::size_t k) {
            if (!Cancelled(hooks_)) got[k] = run(first + mine[k]);
          });
        });
    } catch (const std::exception& e) {
      if (!Spread()) throw;
      error = e.what();
    }
    const bool complete = !stopped_ && !Cancelled(hooks_);
    out.clear();
    if (!Spread()) {
      if (complete) out = std::move(got);
      else stopped_ = true;
      return complete;
    }
    // Each process's status first: 0 cancelled, 1 done (its results follow), 2 failed (the
    // error follows).
    Bytes b;
    b.Put<std::uint8_t>(!error.empty() ? 2 : complete ? 1 : 0);
    if (!error.empty()) b.PutText(error);
    else if (complete)
      for (const T& g : got) encode(b, g);
    const std::vector<std::string> all = hooks_.processes->all_gather(b.str());
    std::vector<Reader> readers;
    for (std::size_t r = 0; r < all.size(); ++r) {
      readers.emplace_back(all[r]);
      const std::uint8_t status = readers.back().Get<std::uint8_t>();
      if (status == 2) throw std::runtime_error("process " + std::to_string(r) + ": " + readers.back().GetText());
      if (status == 0) stopped_ = true;
    }
    if (stopped_) return false;
    out.resize(static_cast<std::size_t>(n));
    for (std::int64_t j = 0; j < n; ++j) out[static_cast<std::size_t>(j)] = decode(readers[static_cast<std::size_t>(j % size)]);
    return true;
  }

  /// Rank 0's `value` on every process (encode it, decode it back): what a process computed from
  /// the shared results, when the processes' arithmetic may differ in the last bits (other
  /// machines, another libm) and what follows must not.
  template <typename T, typename Encode, typename Decode>
  T RankZeros(const T& value, Encode encode, Decode decode) {
    if (!Spread()) return value;
    Bytes b;
    if (hooks_.processes->rank == 0) encode(b, value);
    const std::vector<std::string> all = hooks_.processes->all_gather(b.str());
    Reader r(all.front());
    return decode(r);
  }

  /// Episodes run, and splitting runs (0 for the other methods), as EstimateProgress counts them.
  void Report(const std::string& stage, std::int64_t sim_steps, std::int64_t episodes, std::int64_t runs, std::int64_t failures,
              std::int64_t planned = 0) const {
    if (hooks_.progress) hooks_.progress({stage, sim_steps, budget_, episodes, runs, failures, planned});
  }

 private:
  bool Spread() const { return hooks_.processes && hooks_.processes->size > 1; }
  tbb::task_arena& arena_;
  const EstimateHooks& hooks_;
  std::int64_t budget_;
  int concurrency_ = 1;
  bool stopped_ = false;
  int stage_ = -1;
};

}  // namespace mldm::ast::estimation
