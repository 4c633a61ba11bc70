#include "search/robot_system.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "planner/episode_runner.h"
#include "sim/input.h"
#include "sim/stats.h"

namespace mldm::search {

void RegisterDisturbanceParams(sim::ConfigRegistry& r, DisturbanceParams& p, const std::string& k) {
  r.Add(k + "terrain_bias_sigma", &p.terrain_bias_sigma, 0.0, 10.0,
        "per-step bias of every terrain risk-feature measurement, in units of that measurement's noise");
  r.Add(k + "hidden_hazard_p", &p.hidden_hazard_p, 0.0, 0.5, "per-step probability that lethal terrain near the robot becomes under-reported");
  r.Add(k + "hidden_radius_m", &p.hidden_radius_m, 0.0, 50.0, "a hidden hazard covers the lethal cells this near the robot");
  r.Add(k + "hidden_underreport", &p.hidden_underreport, 0.0, 1.0, "a hidden hazard's measured features are scaled by 1 - this");
  r.Add(k + "odometry_speed_sigma", &p.odometry_speed_sigma, 0.0, 1.0, "per-step multiplicative error of the measured speed");
  r.Add(k + "odometry_turn_sigma", &p.odometry_turn_sigma, 0.0, 1.0, "per-step bias of the measured turn rate (rad/s)");
  r.Add(k + "pose_jump_p", &p.pose_jump_p, 0.0, 0.5, "per-step probability that the pose estimate jumps");
  r.Add(k + "pose_jump_sigma_m", &p.pose_jump_sigma_m, 0.0, 20.0, "standard deviation of a pose jump in x and in y (m)");
  r.Add(k + "pose_jump_sigma_rad", &p.pose_jump_sigma_rad, 0.0, 3.14, "standard deviation of a pose jump in heading (rad)");
  r.Add(k + "graph_drop_p", &p.graph_drop_p, 0.0, 0.5, "per-step probability that one node or edge added to the global IRM is dropped for good");
  r.Add(k + "graph_delay_p", &p.graph_delay_p, 0.0, 0.5, "per-step probability that the global IRM's updates are held back");
  r.Add(k + "graph_delay_s", &p.graph_delay_s, 0.0, 600.0, "how long held-back graph updates wait (s)");
  r.Add(k + "graph_spurious_p", &p.graph_spurious_p, 0.0, 0.5, "per-step probability that a spurious frontier appears in the global IRM");
  r.Add(k + "spurious_range_m", &p.spurious_range_m, 0.0, 100.0, "a spurious frontier lies 4 m + |N(0, this^2)| from the robot");
  r.Add(k + "spurious_gain_m2", &p.spurious_gain_m2, 0.0, 10000.0, "the coverage gain a spurious frontier promises (m2)");
  r.Add(k + "spurious_life_s", &p.spurious_life_s, 0.0, 3600.0, "a spurious frontier stays this long unless reached (s)");
}

void RegisterStressParams(sim::ConfigRegistry& r, StressParams& p, const std::string& k) {
  r.Add(k + "step_s", &p.step_s, 0.05, 60.0, "simulated time per AST step (s)");
  r.Add(k + "horizon_s", &p.horizon_s, 1.0, 86400.0, "an episode without a failure ends after this long (s)");
  r.Add(k + "stuck_window_s", &p.stuck_window_s, 1.0, 3600.0, "stuck: no new coverage for this long while frontiers remain (s)");
  r.Add(k + "oscillation_switches", &p.oscillation_switches, 1, 100000, "stuck (oscillation): more policy switches than this within the window");
  r.Add(k + "oscillation_window_s", &p.oscillation_window_s, 1.0, 3600.0, "the window in which policy switches are counted (s)");
  r.Add(k + "clearance_scale_m", &p.clearance_scale_m, 0.01, 100.0, "the clearance that counts as distance 1 in the distance to failure (m)");
  r.Add(k + "distance", &p.distance, {"anticipating", "closest"},
        "the distance to failure: anticipating (clearances now and looked ahead, shrunk by the pose error and hidden hazards) or closest (closest approaches so far)");
  r.Add(k + "lookahead_s", &p.lookahead_s, 0.0, 10.0, "anticipating distance: how far ahead along the current motion clearances are looked at (s)");
  r.Add(k + "pose_error_scale_m", &p.pose_error_scale_m, 0.01, 100.0,
        "anticipating distance: the pose error that halves the collision and hazard distances (m)");
}

// ---------------------------------------------------------------------------------------------
// RobotSystem

namespace {

// The disturbance dimensions, each a standard normal, in this order (docs/STRESS.md).
enum Dim : std::size_t {
  kTerrainBias,
  kHiddenHazard,
  kOdometrySpeed,
  kOdometryTurn,
  kPoseJump,
  kPoseJumpX,
  kPoseJumpY,
  kPoseJumpTheta,
  kGraphDrop,
  kGraphDropPick,
  kGraphDelay,
  kGraphSpurious,
  kSpuriousRange,
  kSpuriousBearing,
  kDims
};

const char* const kDimNames[kDims] = {"terrain_bias",    "hidden_hazard", "odometry_speed", "odometry_turn",
                                      "pose_jump",       "pose_jump_x",   "pose_jump_y",    "pose_jump_theta",
                                      "graph_drop",      "graph_drop_pick", "graph_delay",  "graph_spurious",
                                      "spurious_range",  "spurious_bearing"};

enum Kind : int { kCollision, kHazard, kStuck, kOscillation };
const char* const kKindNames[] = {"collision", "hazard", "stuck", "oscillation"};

// z above this happens with probability p under N(0, 1).
double Threshold(double p) { return p <= 0.0 ? INFINITY : sim::NormalQuantile(1.0 - p); }

double StandardNormalLogDensity(double z) { return ast::NormalLogDensity(z, 0.0, 1.0); }

}  // namespace

RareEventThresholds::RareEventThresholds(const DisturbanceParams& d)
    : hidden_hazard_(Threshold(d.hidden_hazard_p)),
      pose_jump_(Threshold(d.pose_jump_p)),
      graph_drop_(Threshold(d.graph_drop_p)),
      graph_delay_(Threshold(d.graph_delay_p)),
      graph_spurious_(Threshold(d.graph_spurious_p)) {}

RareEvents RareEventThresholds::Of(std::span<const double> z) const {
  return {z[kHiddenHazard] > hidden_hazard_, z[kPoseJump] > pose_jump_, z[kGraphDrop] > graph_drop_,
          z[kGraphDelay] > graph_delay_, z[kGraphSpurious] > graph_spurious_};
}

double RankingLogLikelihood(std::span<const double> z, const DisturbanceParams& d) {
  return RankingLogLikelihood(z, d, RareEventThresholds(d).Of(z));
}

double RankingLogLikelihood(std::span<const double> z, const DisturbanceParams& d, const RareEvents& happened) {
  // A continuous disturbance by the density of its z (a dimension scaled to nothing has no
  // effect, and no say); a rare event by its probability, happening or not (one of
  // probability 0 never happens and has no say); what shapes an event only when it happens;
  // uniform picks (the dropped item, the spurious bearing) as the uniform they are, density 1
  // on [0, 1].
  double ll = 0.0;
  auto continuous = [&](double scale, double zi) {
    if (scale > 0.0) ll += StandardNormalLogDensity(zi);
  };
  auto event = [&](double p, bool happens) {
    if (p > 0.0) ll += happens ? std::log(p) : std::log1p(-p);
    return happens;
  };
  continuous(d.terrain_bias_sigma, z[kTerrainBias]);
  continuous(d.odometry_speed_sigma, z[kOdometrySpeed]);
  continuous(d.odometry_turn_sigma, z[kOdometryTurn]);
  event(d.hidden_hazard_p, happened.hidden_hazard);
  if (event(d.pose_jump_p, happened.pose_jump)) {
    continuous(d.pose_jump_sigma_m, z[kPoseJumpX]);
    continuous(d.pose_jump_sigma_m, z[kPoseJumpY]);
    continuous(d.pose_jump_sigma_rad, z[kPoseJumpTheta]);
  }
  event(d.graph_drop_p, happened.graph_drop);  // its pick is uniform: log 1
  event(d.graph_delay_p, happened.graph_delay);
  if (event(d.graph_spurious_p, happened.graph_spurious) && d.spurious_range_m > 0.0)
    ll += std::log(2.0) + StandardNormalLogDensity(z[kSpuriousRange]);  // the range's |z| (its bearing is uniform)
  return ll;
}

// The whole state of the robot under stress, a value: its default copy is a snapshot (the
// planner's state is a value too, planner/planner_state.h).
struct RobotSystem::State : ast::SimState {
  planner::EpisodeCursor episode;
  std::optional<planner::Planner> planner;
  int step = 0;
  std::uint64_t fingerprint = 0;
  // Stuck: the time coverage last grew, and the longest stretch without it (while frontiers remained).
  std::size_t covered_cells = 0;
  double progress_s = 0.0;
  double longest_idle_s = 0.0;
  // Oscillation: the times of recent policy switches, and the most within the window so far.
  int switches = 0;
  std::deque<double> switch_times;
  int most_switches = 0;
  EventInfo event;
  int event_kind = -1;
  std::size_t bytes = 0;  // a snapshot's own bytes, set by Save
  std::size_t Bytes() const override { return bytes; }
};

namespace {
template <typename T>
std::size_t VectorBytes(const std::vector<T>& v) { return v.capacity() * sizeof(T); }

// A snapshot's own bytes, just after it was copied from the live state: the grid tiles only the
// two of them hold (written since the last snapshot), every grid's tile pointers, and the
// vectors a copy duplicates.
std::size_t OwnBytes(const RobotSystem::State& s) {
  const sim::EpisodeState& ep = s.episode.state;
  std::size_t b = sizeof(s) + VectorBytes(ep.scan) + VectorBytes(ep.events) + VectorBytes(ep.disturbance.hidden);
  b += ep.coverage.cells().OwnBytes(2) + ep.terrain_belief.cells().OwnBytes(2);
  const planner::PlannerState& p = s.planner->state();
  b += p.map.OwnBytes(2) + p.frontiers.OwnBytes(2);
  // The cost grid of the latest planning cycle, unless an earlier snapshot holds it too.
  if (p.plan.costs && p.plan.costs.use_count() == 2) b += p.plan.costs->Bytes();
  b += VectorBytes(p.irm.nodes()) + VectorBytes(p.irm.edges());
  for (const auto& e : p.irm.edges()) b += VectorBytes(e.via);
  b += VectorBytes(p.plan.path) + VectorBytes(p.plan.local_plan) + VectorBytes(p.progress.target_time);
  b += VectorBytes(p.avoid.blacklist) + VectorBytes(p.avoid.failures) + VectorBytes(p.avoid.nogo);
  b += s.switch_times.size() * sizeof(double);
  return b;
}
}  // namespace

RobotSystem::RobotSystem(sim::ScenarioSpec scenario, const RobotSystemConfig& config)
    : RobotSystem(std::make_shared<const sim::World>(std::move(scenario), config.sim), config) {}

RobotSystem::RobotSystem(std::shared_ptr<const sim::World> world, const RobotSystemConfig& config)
    : world_(std::move(world)), config_(config), thresholds_(config.disturbance), state_(std::make_unique<State>()), values_(kDims, 0.0) {
  config_.sim = world_->params();  // the world's: it was built with them
  config_.sim.Validate();
  if (!planner::FindPlannerKind(config_.planner.kind))
    throw sim::InputError("configuration", "planner.kind", config_.planner.kind, "expected " + planner::PlannerKindList());
  Reset(0);
}

RobotSystem::~RobotSystem() = default;

std::vector<ast::Disturbance> RobotSystem::Disturbances() const {
  std::vector<ast::Disturbance> d;
  for (const char* name : kDimNames) d.push_back({name, 0.0, 1.0});
  return d;
}

std::vector<std::string> RobotSystem::EventKinds() const { return {std::begin(kKindNames), std::end(kKindNames)}; }

const sim::EpisodeState& RobotSystem::episode() const { return state_->episode.state; }
const planner::Planner& RobotSystem::planner() const { return *state_->planner; }

void RobotSystem::Reset(std::uint64_t seed) {
  State s;
  s.episode.state = sim::Reset(*world_, seed);
  s.planner.emplace(config_.planner, *world_, seed);
  s.covered_cells = s.episode.state.coverage.covered_cells();
  s.fingerprint = sim::Mix64(seed ^ 0x726F626F74ull);
  *state_ = std::move(s);
  if (recorder_) {
    recorder_->Start(*world_, *state_->planner, seed, state_->episode.state);
    state_->planner->RecordIrmPerCycle(record_irm_);
  }
}

double RobotSystem::Distance() const {
  const State& s = *state_;
  if (s.event.happened) return 0.0;
  const StressParams& p = config_.stress;
  const sim::EpisodeState& ep = s.episode.state;
  double collision = ep.min_obstacle_clearance_m / p.clearance_scale_m;
  double hazard = ep.min_lethal_clearance_m / p.clearance_scale_m;
  if (p.distance == "anticipating") {
    // Where the robot will be after lookahead_s at its current speed and turn rate, and the
    // clearances there: a robot heading into a wall is nearer to a collision than one beside it.
    const sim::World& w = *world_;
    const double cap = w.params().clearance_cap_m;
    const sim::Pose2& now = ep.robot.pose;
    const double tau = p.lookahead_s;
    const double mid = now.theta + 0.5 * ep.robot.omega_rps * tau;
    const sim::Pose2 ahead{now.x + ep.robot.v_mps * tau * std::cos(mid), now.y + ep.robot.v_mps * tau * std::sin(mid),
                           sim::WrapAngle(now.theta + ep.robot.omega_rps * tau)};
    // Half way between now and ahead when ahead is nearer: 0 only at a failure (the pose ahead
    // may overlap a wall the robot will brake or turn for).
    auto toward = [](double now_m, double ahead_m) { return std::min(now_m, 0.5 * (now_m + ahead_m)); };
    const double clearance = toward(ep.obstacle_clearance_m, w.FootprintClearance(w.Footprint(ahead), cap));
    const double lethal = toward(ep.lethal_clearance_m, w.terrain().DistanceToLethal(ahead.position(), cap));
    // The planner keeps its margins in the frame of its pose estimate: an error of e shrinks the
    // real margin it keeps, and a hidden hazard within reach takes lethal ground out of its sight.
    const double error = sim::Norm(ep.estimated_pose.position() - now.position());
    const double blind = 1.0 + error / p.pose_error_scale_m;
    bool hidden = false;
    for (const auto& h : ep.disturbance.hidden) hidden |= sim::Norm(now.position() - h.center) <= h.radius_m + lethal;
    collision = clearance / p.clearance_scale_m / blind;
    hazard = lethal / p.clearance_scale_m / (blind + (hidden ? 1.0 : 0.0));
  }
  const double stuck = 1.0 - std::min(1.0, s.longest_idle_s / p.stuck_window_s);
  const double oscillation = 1.0 - std::min(1.0, s.most_switches / static_cast<double>(p.oscillation_switches + 1));
  return std::max(0.0, std::min({collision, hazard, stuck, oscillation}));
}

ast::StepResult RobotSystem::Advance(std::uint64_t action_seed, const ast::Proposal* proposal) {
  State& s = *state_;
  if (s.event.happened) throw std::logic_error("RobotSystem::Step after a failure");
  static const std::vector<ast::Disturbance> nominal = [] {
    std::vector<ast::Disturbance> d;
    for (const char* name : kDimNames) d.push_back({name, 0.0, 1.0});
    return d;
  }();
  const ast::DisturbanceSample sample = ast::SampleDisturbance(action_seed, nominal, proposal, values_);
  const DisturbanceParams& d = config_.disturbance;
  const StressParams& sp = config_.stress;
  const sim::World& world = *world_;
  sim::EpisodeState& ep = s.episode.state;
  const double now = ep.time_s(world);

  // Terrain risk: this step's measurement bias; a hidden hazard from now on.
  ep.disturbance.terrain_bias = d.terrain_bias_sigma * values_[kTerrainBias];
  const RareEvents happened = thresholds_.Of(values_);
  if (happened.hidden_hazard) {
    ep.disturbance.hidden.push_back({ep.robot.pose.position(), d.hidden_radius_m, d.hidden_underreport});
  }
  // Localization: this step's odometry errors; a jump of the estimate now.
  ep.disturbance.odometry_speed_error = d.odometry_speed_sigma * values_[kOdometrySpeed];
  ep.disturbance.odometry_turn_bias_rps = d.odometry_turn_sigma * values_[kOdometryTurn];
  if (happened.pose_jump) {
    ep.estimated_pose.x += d.pose_jump_sigma_m * values_[kPoseJumpX];
    ep.estimated_pose.y += d.pose_jump_sigma_m * values_[kPoseJumpY];
    ep.estimated_pose.theta = sim::WrapAngle(ep.estimated_pose.theta + d.pose_jump_sigma_rad * values_[kPoseJumpTheta]);
  }
  // Graph updates.
  planner::GraphDisturbanceStep g;
  g.drop = happened.graph_drop;
  g.drop_pick = sim::NormalCdf(values_[kGraphDropPick]);
  if (happened.graph_delay) g.hold_s = d.graph_delay_s;
  if (happened.graph_spurious) {
    g.spurious = true;
    const double range = 4.0 + std::fabs(d.spurious_range_m * values_[kSpuriousRange]);
    const double bearing = 2.0 * std::numbers::pi * sim::NormalCdf(values_[kSpuriousBearing]);
    g.spurious_at = ep.estimated_pose.position() + sim::Vec2{range * std::cos(bearing), range * std::sin(bearing)};
    g.spurious_gain_m2 = d.spurious_gain_m2;
    g.spurious_life_s = d.spurious_life_s;
    last_spurious_at_ = g.spurious_at;
  }
  if (g.drop || g.hold_s > 0.0 || g.spurious) s.planner->DisturbGraph(g, now);

  // The step's ticks, through the one episode loop; a failure ends the step at its tick.
  const auto ticks = std::max<std::int64_t>(1, std::llround(sp.step_s * world.params().tick_hz));
  const auto horizon = static_cast<std::int64_t>(std::llround(sp.horizon_s * world.params().tick_hz));
  const std::size_t events_before = ep.events.size();
  planner::RunTicks(world, *s.planner, s.episode, std::min(ep.tick + ticks, horizon), true, recorder_.get());
  ++s.step;
  const double t = ep.time_s(world);
  s.fingerprint = sim::Mix64(s.fingerprint ^ sim::Fingerprint(ep));

  ast::StepResult out;
  out.log_likelihood = RankingLogLikelihood(values_, d, happened);
  out.sample_log_density = sample.log_likelihood;
  out.proposal_log_likelihood = sample.proposal_log_likelihood;

  // Failures, first come first served: the simulator's, then stuck and oscillation.
  if (ep.events.size() > events_before) {
    const sim::Event& e = ep.events[events_before];
    s.event_kind = e.kind == sim::EventKind::kCollision ? kCollision : kHazard;
    s.event = {true, kKindNames[s.event_kind], e.time_s, e.where.x, e.where.y};
  }
  const std::size_t covered = ep.coverage.covered_cells();
  if (covered > s.covered_cells || s.planner->global_irm().alive_frontiers() == 0) {
    s.covered_cells = std::max(covered, s.covered_cells);
    s.progress_s = t;
  }
  s.longest_idle_s = std::max(s.longest_idle_s, t - s.progress_s);
  const int switches = s.planner->switches_local_to_global() + s.planner->switches_global_to_local();
  for (; s.switches < switches; ++s.switches) s.switch_times.push_back(t);
  while (!s.switch_times.empty() && s.switch_times.front() <= t - sp.oscillation_window_s) s.switch_times.pop_front();
  s.most_switches = std::max(s.most_switches, static_cast<int>(s.switch_times.size()));
  if (!s.event.happened && s.longest_idle_s >= sp.stuck_window_s) {
    s.event_kind = kStuck;
    s.event = {true, kKindNames[kStuck], t, ep.robot.pose.x, ep.robot.pose.y};
  }
  if (!s.event.happened && s.most_switches > sp.oscillation_switches) {
    s.event_kind = kOscillation;
    s.event = {true, kKindNames[kOscillation], t, ep.robot.pose.x, ep.robot.pose.y};
  }
  out.event = s.event.happened;
  out.event_kind = out.event ? s.event_kind : 0;
  out.done = out.event || ep.tick >= horizon || !ep.alive;
  out.distance = Distance();
  return out;
}

nlohmann::json RobotSystem::DescribeLastDisturbance() const {
  const DisturbanceParams& d = config_.disturbance;
  const RareEvents happened = thresholds_.Of(values_);
  nlohmann::json events = nlohmann::json::array();
  if (happened.pose_jump)
    events.push_back({{"kind", "pose_jump"}, {"dx", d.pose_jump_sigma_m * values_[kPoseJumpX]}, {"dy", d.pose_jump_sigma_m * values_[kPoseJumpY]},
                      {"dtheta", d.pose_jump_sigma_rad * values_[kPoseJumpTheta]}});
  if (happened.hidden_hazard) {  // the step's hazard is the last one added
    const auto& h = state_->episode.state.disturbance.hidden.back();
    events.push_back({{"kind", "hidden_hazard"}, {"x", h.center.x}, {"y", h.center.y}, {"radius_m", h.radius_m}});
  }
  if (happened.graph_drop) events.push_back({{"kind", "graph_drop"}, {"pick", sim::NormalCdf(values_[kGraphDropPick])}});
  if (happened.graph_delay) events.push_back({{"kind", "graph_delay"}, {"hold_s", d.graph_delay_s}});
  if (happened.graph_spurious) events.push_back({{"kind", "graph_spurious"}, {"x", last_spurious_at_.x}, {"y", last_spurious_at_.y}});
  return {{"terrain_bias", d.terrain_bias_sigma * values_[kTerrainBias]},
          {"odometry_speed", d.odometry_speed_sigma * values_[kOdometrySpeed]},
          {"odometry_turn_rps", d.odometry_turn_sigma * values_[kOdometryTurn]},
          {"events", std::move(events)}};
}

std::shared_ptr<const ast::SimState> RobotSystem::Save() const {
  auto s = std::make_shared<State>(*state_);
  s->bytes = OwnBytes(*s);
  return s;
}

void RobotSystem::Restore(const ast::SimState& state) {
  const auto* s = dynamic_cast<const State*>(&state);
  if (!s) throw std::invalid_argument("RobotSystem::Restore: not a RobotSystem state");
  if (recorder_) throw std::logic_error("RobotSystem::Restore while recording: a log is of one straight run");
  *state_ = *s;
}

std::uint64_t RobotSystem::TrajectoryFingerprint() const { return state_->fingerprint; }

EventInfo RobotSystem::Event() const { return state_->event; }

std::string RobotSystem::FailureState() const {
  switch (state_->planner->active()) {
    case planner::PolicyKind::kLocal: return "local";
    case planner::PolicyKind::kGlobal: return "global";
    case planner::PolicyKind::kNone: break;
  }
  return "none";
}

void RobotSystem::StartRecording(bool irm_per_cycle) {
  recorder_ = std::make_unique<planner::EpisodeRecorder>();
  record_irm_ = irm_per_cycle;
}

sim::EpisodeLog RobotSystem::Log() const {
  if (!recorder_) throw std::logic_error("RobotSystem::Log without StartRecording");
  sim::EpisodeLog log = recorder_->Log(*world_, state_->episode.state, *state_->planner);
  log.summary["planner"] = config_.planner.kind;
  if (state_->event.happened)
    log.summary["failure"] = {{"kind", state_->event.kind}, {"time_s", state_->event.time_s},
                              {"x", state_->event.x}, {"y", state_->event.y}};
  return log;
}

}  // namespace mldm::search
