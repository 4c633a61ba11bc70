#include "search/campaign_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_for_each.h>
#include <tbb/task_arena.h>

#include "search/system_factory.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

Case ClusterCase(System& system, const CampaignSpec& spec, const Cluster& cluster) {
  Case c = CaseFromTrace(system, spec.system, cluster.best.trace);
  c.solver = spec.solver;
  c.solver_seed = TreeSeed(spec.seed, cluster.best.tree);
  c.rank = 1;
  ast::SolverConfig config = spec.solver_config;
  config.budget = {static_cast<int>(TreeIterations(spec, cluster.best.tree)), 0, 0.0};
  c.solver_parameters = SolverParametersJson(config);
  return c;
}

std::vector<std::string> WriteClusterCases(const CampaignSpec& spec, const Clusters& clusters, const std::string& dir,
                                           std::map<ClusterKey, WrittenCase>& cases, int threads, int rank, int ranks,
                                           const SystemFactory* factory) {
  std::vector<const Cluster*> todo;
  for (const auto& [key, c] : clusters.map()) {
    const auto it = cases.find(key);
    if (it == cases.end() || !it->second.Holds(c.best)) todo.push_back(&c);
  }
  if (todo.empty()) return {};
  const std::filesystem::path folder = std::filesystem::path(dir) / CasesFolder(rank, ranks);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw sim::InputError(folder.string(), "", "", "cannot create the folder: " + ec.message());
  std::unique_ptr<SystemFactory> own;
  if (!factory) factory = (own = std::make_unique<SystemFactory>(spec.system, "search")).get();
  std::vector<std::string> problems(todo.size());
  std::vector<std::uint8_t> written(todo.size(), 0);  // not vector<bool>: threads write neighbours
  tbb::enumerable_thread_specific<std::unique_ptr<System>> systems;
  auto write = [&](std::size_t i) {
    std::unique_ptr<System>& system = systems.local();
    if (!system) system = factory->Make();
    const Cluster& cl = *todo[i];
    try {
      const Case c = ClusterCase(*system, spec, cl);
      WriteCase((std::filesystem::path(dir) / CaseFileName(cl.key, rank, ranks)).string(), c);
      written[i] = 1;
    } catch (const std::runtime_error& e) {
      problems[i] = KeyName(cl.key) + ": " + e.what();
    }
  };
  if (threads == 1) {
    for (std::size_t i = 0; i < todo.size(); ++i) write(i);
  } else {
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t i) { write(i); }); });
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < todo.size(); ++i) {
    if (written[i]) cases[todo[i]->key] = {CaseFileName(todo[i]->key, rank, ranks), todo[i]->best.tree, todo[i]->best.ordinal};
    else out.push_back(problems[i]);
  }
  return out;
}

namespace {

// One session of a campaign on this rank. A runner thread runs the trees on a TBB arena, each
// worker with its own system (all of one SystemFactory, sharing its world), taking the next
// tree as it finishes one; the calling thread coordinates: progress reports, checkpoints on an
// interval, Ctrl-C. Everything the two share is guarded by mu_.
class CampaignSession {
 public:
  CampaignSession(const CampaignSpec& spec, const RunOptions& o, Checkpoint ck)
      : spec_(spec),
        o_(o),
        factory_(spec.system, "search"),
        kinds_(factory_.Make()->EventKinds()),
        ck_(std::move(ck)),
        threads_(o.threads > 0 ? o.threads : static_cast<int>(tbb::info::default_concurrency())),
        total_(TreeCount(spec)),
        budget_s_(spec.hours * 3600.0),
        before_s_(ck_.elapsed_s),
        cases_(ck_.cases) {
    if (total_ >= 0) {
      // This rank's share of an iteration budget: trees rank, rank + ranks, ...
      my_trees_ = o.rank < total_ ? (total_ - o.rank + o.ranks - 1) / o.ranks : 0;
      my_iterations_ = my_trees_ * spec.tree_iterations;
      if (total_ > 0 && (total_ - 1) % o.ranks == o.rank)
        my_iterations_ -= spec.tree_iterations - TreeIterations(spec, total_ - 1);
    }
    cursor_ = o.rank;
    iterations_before_ = ck_.state.Iterations();
    steps_before_ = ck_.state.SimSteps();
    for (int k = 0; k < threads_ + 1; ++k) live_.push_back(std::make_unique<LiveTree>(kinds_.size()));
  }

  RunOutcome Run() {
    t0_ = Clock::now();
    std::thread runner([this] { RunTrees(); });
    Coordinate();
    runner.join();
    const double search_s = Since(t0_);  // the trees' time, without the last cases' replays
    if (error_) std::rethrow_exception(error_);
    if (checkpoint_error_) std::rethrow_exception(checkpoint_error_);
    if (o_.interrupted && o_.interrupted()) interrupted_ = true;
    // Stopped (Ctrl-C, or stop_after_trees) before every tree was done.
    if (stop_.load() && !AllDone(ck_.state, before_s_ + Since(t0_))) interrupted_ = true;

    RunOutcome out;
    out.interrupted = interrupted_;
    out.checkpoint = SaveCheckpoint(true);
    out.partial = partial_;
    out.session_s = search_s;
    {
      std::lock_guard<std::mutex> lock(mu_);
      out.status = Status();
    }
    out.not_written = problems_;
    if (o_.progress) o_.progress(out.status, true);
    return out;
  }

 private:
  // Whether this rank's budget is spent: all its trees done, or (an hours budget) the time up.
  bool AllDone(const CampaignState& state, double elapsed_s) const {
    return total_ >= 0 ? static_cast<std::int64_t>(state.trees.size()) == my_trees_ : elapsed_s >= budget_s_;
  }

  // Under mu_: the next tree of this rank to run, or -1.
  std::int64_t NextTree() {
    if (stop_.load()) return -1;
    if (budget_s_ > 0.0 && before_s_ + Since(t0_) >= budget_s_) return -1;
    while (total_ < 0 || cursor_ < total_) {
      const std::int64_t i = cursor_;
      cursor_ += o_.ranks;
      if (!ck_.state.trees.count(i)) return i;
    }
    return -1;
  }

  // The runner thread: the trees, until none is left or the campaign stops.
  void RunTrees() {
    try {
      tbb::task_arena arena(threads_);
      arena.execute([&] {
        std::vector<std::int64_t> first;
        {
          std::lock_guard<std::mutex> lock(mu_);
          for (int k = 0; k < threads_; ++k) {
            const std::int64_t i = NextTree();
            if (i < 0) break;
            first.push_back(i);
          }
          running_ = static_cast<std::int64_t>(first.size());
        }
        tbb::enumerable_thread_specific<std::unique_ptr<System>> systems;
        tbb::parallel_for_each(first.begin(), first.end(), [&](std::int64_t i, tbb::feeder<std::int64_t>& feeder) {
          try {
            std::unique_ptr<System>& system = systems.local();
            if (!system) system = factory_.Make();
            const int slot = std::clamp(tbb::this_task_arena::current_thread_index(), 0, threads_);
            LiveTree* lt = live_[static_cast<std::size_t>(slot)].get();
            TreeResult r = RunTree(spec_, *system, i, stop_, lt, 1.0 / threads_);
            std::lock_guard<std::mutex> lock(mu_);
            lt->Clear();
            --running_;
            if (r.summary.complete) {
              ck_.state.Add(r);
              ++session_done_;
              if (o_.stop_after_trees > 0 && session_done_ >= o_.stop_after_trees) stop_ = true;
            } else {
              partial_.push_back(std::move(r));
            }
            const std::int64_t j = NextTree();
            if (j >= 0) {
              ++running_;
              feeder.add(j);
            }
          } catch (...) {
            stop_ = true;
            throw;
          }
        });
      });
    } catch (...) {
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu_);
    finished_ = true;
    done_cv_.notify_all();
  }

  // Under mu_: the figures of a progress report, the running trees' included.
  CampaignStatus Status() const {
    CampaignStatus s;
    s.elapsed_s = before_s_ + Since(t0_);
    s.iterations = ck_.state.Iterations();
    s.sim_steps = ck_.state.SimSteps();
    s.failures_by_kind = ck_.state.FailuresByKind();
    double best = -INFINITY;
    for (const auto& [key, c] : ck_.state.clusters.map()) best = std::max(best, c.best.trace.log_likelihood);
    for (const auto& t : partial_) {
      s.iterations += t.summary.iterations;
      s.sim_steps += t.summary.sim_steps;
      for (const auto& [kind, n] : t.summary.failures_by_kind) s.failures_by_kind[kind] += n;
      best = std::max(best, t.summary.best_log_likelihood);
    }
    for (const auto& lt : live_) {
      s.iterations += lt->iterations.load(std::memory_order_relaxed);
      s.sim_steps += lt->sim_steps.load(std::memory_order_relaxed);
      for (std::size_t k = 0; k < kinds_.size(); ++k) {
        const std::int64_t n = lt->failures[k].load(std::memory_order_relaxed);
        if (n > 0) s.failures_by_kind[kinds_[k]] += n;
      }
      best = std::max(best, lt->best.load(std::memory_order_relaxed));
    }
    s.has_best = std::isfinite(best);
    s.best_log_likelihood = s.has_best ? best : 0.0;
    const double session = Since(t0_);
    if (session > 0) {
      s.iterations_per_s = static_cast<double>(s.iterations - iterations_before_) / session;
      s.sim_steps_per_s = static_cast<double>(s.sim_steps - steps_before_) / session;
    }
    if (budget_s_ > 0.0) s.remaining_s = std::max(0.0, budget_s_ - s.elapsed_s);
    else if (s.iterations_per_s > 0)
      s.remaining_s = static_cast<double>(std::max<std::int64_t>(0, my_iterations_ - s.iterations)) / s.iterations_per_s;
    s.trees_done = static_cast<std::int64_t>(ck_.state.trees.size());
    s.trees_total = my_trees_;
    s.trees_running = running_;
    s.clusters = ck_.state.clusters.size();
    s.cases_written = cases_.size();
    return s;
  }

  // Writes the case files of the clusters so far (the last one: of the trees stopped early too),
  // then the checkpoint that lists them, so that a checkpoint never lists a case that is not
  // there. Returns what it wrote.
  Checkpoint SaveCheckpoint(bool last) {
    Checkpoint copy;
    std::vector<TreeResult> extra;
    {
      std::lock_guard<std::mutex> lock(mu_);
      copy = ck_;
      if (last) extra = partial_;
    }
    copy.elapsed_s = before_s_ + Since(t0_);
    if (last) copy.complete = !interrupted_ && AllDone(copy.state, copy.elapsed_s);
    if (o_.write_cases) {
      Clusters all = copy.state.clusters;
      for (const auto& t : extra) all.Merge(t.clusters);
      std::vector<std::string> p =
          WriteClusterCases(spec_, all, o_.out, cases_, last ? threads_ : 1, o_.rank, o_.ranks, &factory_);
      problems_.insert(problems_.end(), p.begin(), p.end());
    }
    copy.cases = cases_;
    WriteCheckpoint(CheckpointPath(o_.out, o_.rank, o_.ranks), copy);
    return copy;
  }

  // The calling thread, until the runner has finished: progress, interruptions, checkpoints.
  void Coordinate() {
    auto last_checkpoint = Clock::now();
    std::unique_lock<std::mutex> lock(mu_);
    while (!finished_) {
      done_cv_.wait_for(lock, std::chrono::duration<double>(o_.progress_s));
      if (finished_) break;
      if (o_.interrupted && o_.interrupted() && !interrupted_) {
        interrupted_ = true;
        stop_ = true;
      }
      if (o_.progress) {
        const CampaignStatus s = Status();
        lock.unlock();
        o_.progress(s, false);
        lock.lock();
      }
      if (Since(last_checkpoint) >= o_.checkpoint_s && !finished_) {
        lock.unlock();
        try {
          SaveCheckpoint(false);
        } catch (...) {
          // A checkpoint that cannot be written (a full disk, a folder made read-only): the
          // trees stop, and the error goes on once the runner has ended.
          checkpoint_error_ = std::current_exception();
          stop_ = true;
        }
        last_checkpoint = Clock::now();
        lock.lock();
        if (checkpoint_error_) break;
      }
    }
  }

  const CampaignSpec& spec_;
  const RunOptions& o_;
  const SystemFactory factory_;
  const std::vector<std::string> kinds_;
  Checkpoint ck_;  // the completed trees (mu_)
  const int threads_;
  const std::int64_t total_;  // trees in all (-1: an hours budget)
  const double budget_s_;
  const double before_s_;     // seconds of earlier sessions
  std::int64_t my_trees_ = -1, my_iterations_ = 0;  // this rank's share of an iteration budget
  std::int64_t iterations_before_ = 0, steps_before_ = 0;
  Clock::time_point t0_ = Clock::now();

  mutable std::mutex mu_;  // guards ck_.state, cursor_, running_, partial_, session_done_, finished_
  std::condition_variable done_cv_;
  std::atomic<bool> stop_{false};
  bool finished_ = false, interrupted_ = false;
  std::int64_t cursor_ = 0, running_ = 0, session_done_ = 0;
  std::vector<TreeResult> partial_;  // trees stopped early
  std::vector<std::unique_ptr<LiveTree>> live_;  // by worker slot
  std::exception_ptr error_;             // the runner's
  std::exception_ptr checkpoint_error_;  // the coordinator's
  std::map<ClusterKey, WrittenCase> cases_;  // the case files written (the coordinator's)
  std::vector<std::string> problems_;        // representatives whose replay differed
};

}  // namespace

RunOutcome RunCampaign(const CampaignSpec& spec, const RunOptions& o, const Checkpoint* resume) {
  spec.Validate();
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks) throw std::invalid_argument("RunCampaign: bad rank");
  if (o.out.empty()) throw sim::InputError("search", "--out", "", "give the campaign's directory");
  Checkpoint ck;
  if (resume) {
    ck = *resume;
    if (ck.rank != o.rank || ck.ranks != o.ranks)
      throw sim::InputError(CheckpointPath(o.out, o.rank, o.ranks), "ranks", std::to_string(ck.ranks),
                            "the checkpoint is of another number of processes than " + std::to_string(o.ranks));
  } else {
    ck.spec = spec;
    ck.state = CampaignState(spec.cell);
    ck.rank = o.rank;
    ck.ranks = o.ranks;
  }
  sim::PrepareOutputDirectory(o.out, "--out");
  if (resume) {
    // The temporary files of writes that a kill -9 cut short: this rank's checkpoint's and
    // cases', and on rank 0 the merged cases' and the pictures'.
    sim::RemoveStaleTemporaries(o.out, std::filesystem::path(CheckpointPath(o.out, o.rank, o.ranks)).filename().string());
    if (o.ranks > 1) sim::RemoveStaleTemporaries((std::filesystem::path(o.out) / CasesFolder(o.rank, o.ranks)).string());
    if (o.rank == 0) {
      sim::RemoveStaleTemporaries((std::filesystem::path(o.out) / "cases").string());
      sim::RemoveStaleTemporaries((std::filesystem::path(o.out) / "pictures").string());
    }
  }
  CampaignSession session(spec, o, std::move(ck));
  return session.Run();
}

}  // namespace mldm::search
