#include "search/plugin.h"

#include <dlfcn.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <deque>
#include <mutex>
#include <stdexcept>

#include "sim/config.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

struct Loaded {
  ast::SystemKind kind;
  std::string library;
};

// Every plugin system of the process. Written only by LoadPlugin, before the threads that read
// it start; the mutex keeps two loads apart.
struct Catalog {
  std::mutex mutex;
  std::deque<Loaded> systems;  // a deque: what FindPluginSystem points to stays put when more load
  std::vector<std::string> libraries;  // canonical paths, loaded
};

Catalog& TheCatalog() {
  static Catalog catalog;
  return catalog;
}

const Loaded* Find(const std::string& name) {
  for (const auto& s : TheCatalog().systems)
    if (s.kind.name == name) return &s;
  return nullptr;
}

bool NameIsValid(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (const char ch : name)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.'))
      return false;
  return true;
}

class Registrar final : public ast::PluginRegistrar {
 public:
  void Add(ast::SystemKind kind) override { kinds.push_back(std::move(kind)); }
  std::vector<ast::SystemKind> kinds;
};

std::uint64_t Mix(std::uint64_t hash, std::uint64_t value) {
  std::uint64_t z = hash ^ value;
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t Mix(std::uint64_t hash, double value) { return Mix(hash, std::bit_cast<std::uint64_t>(value)); }

// A plugin's simulation as a search::System. What it adds, it derives from what the simulation
// reports: the fingerprint hashes every step's result and disturbance values, and the event is
// the step at which the failure happened (x: that step too, so that campaigns cluster a plugin's
// failures by kind and by when they happen).
class PluginSystem final : public System {
 public:
  PluginSystem(std::string name, std::vector<std::string> event_kinds, std::unique_ptr<ast::Simulation> sim)
      : name_(std::move(name)), event_kinds_(std::move(event_kinds)), sim_(std::move(sim)) {}

  std::string Kind() const override { return name_; }
  std::vector<ast::Disturbance> Disturbances() const override { return sim_->Disturbances(); }
  std::vector<std::string> EventKinds() const override { return event_kinds_; }
  void Reset(std::uint64_t seed) override {
    sim_->Reset(seed);
    state_ = Extra{};
    state_.fingerprint = Mix(kStart ^ seed, sim_->Distance());
  }
  ast::StepResult Step(std::uint64_t action_seed) override { return After(sim_->Step(action_seed)); }
  bool AcceptsProposal() const override { return sim_->AcceptsProposal(); }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    return After(sim_->StepUnder(action_seed, proposal));
  }
  std::span<const double> LastDisturbance() const override { return sim_->LastDisturbance(); }
  double Distance() const override { return sim_->Distance(); }
  std::shared_ptr<const ast::SimState> Save() const override {
    auto s = std::make_shared<State>();
    s->inner = sim_->Save();
    if (!s->inner) throw std::runtime_error("plugin system " + name_ + ": Save() returned no state");
    s->extra = state_;
    return s;
  }
  void Restore(const ast::SimState& state) override {
    const auto* s = dynamic_cast<const State*>(&state);
    if (!s) throw std::invalid_argument("PluginSystem::Restore: not a state of this system");
    sim_->Restore(*s->inner);
    state_ = s->extra;
  }
  std::uint64_t TrajectoryFingerprint() const override { return state_.fingerprint; }
  EventInfo Event() const override { return state_.event; }

 private:
  static constexpr std::uint64_t kStart = 0x706c7567696e0000ULL;  // "plugin"
  struct Extra {
    std::uint64_t fingerprint = 0;
    int steps = 0;
    EventInfo event;
  };
  struct State : ast::SimState {
    std::shared_ptr<const ast::SimState> inner;
    Extra extra;
    std::size_t Bytes() const override { return inner ? inner->Bytes() : 0; }
  };

  ast::StepResult After(const ast::StepResult& r) {
    ++state_.steps;
    std::uint64_t h = Mix(state_.fingerprint, r.log_likelihood);
    h = Mix(h, static_cast<std::uint64_t>(r.event) | static_cast<std::uint64_t>(r.done) << 1 |
                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(r.event_kind)) << 2);
    h = Mix(h, r.distance);
    for (const double v : sim_->LastDisturbance()) h = Mix(h, v);
    state_.fingerprint = h;
    if (r.event && !state_.event.happened) {
      if (r.event_kind < 0 || static_cast<std::size_t>(r.event_kind) >= event_kinds_.size())
        throw std::runtime_error("plugin system " + name_ + ": event_kind " + std::to_string(r.event_kind) + " is not an index into its " +
                                 std::to_string(event_kinds_.size()) + " EventKinds()");
      state_.event.happened = true;
      state_.event.kind = event_kinds_[static_cast<std::size_t>(r.event_kind)];
      state_.event.time_s = state_.steps;
      state_.event.x = state_.steps;
      state_.event.y = 0.0;
    }
    return r;
  }

  std::string name_;
  std::vector<std::string> event_kinds_;
  std::unique_ptr<ast::Simulation> sim_;
  Extra state_;
};

}  // namespace

void LoadPlugin(const std::string& path) {
  const auto fail = [&](const std::string& why) { throw sim::InputError("--plugin", "", path, why); };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(std::filesystem::exists(path, ec) ? "not a file" : "no such file");
  const std::string canonical = std::filesystem::canonical(path, ec).string();
  Catalog& catalog = TheCatalog();
  const std::lock_guard lock(catalog.mutex);
  for (const auto& l : catalog.libraries)
    if (l == canonical) return;
  // A path without a slash would be looked up in the library path; this one is the file named.
  const std::string open = path.find('/') == std::string::npos ? "./" + path : path;
  void* handle = dlopen(open.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    fail(std::string("cannot be loaded: ") + (why ? why : "dlopen failed"));
  }
  using VersionFn = int (*)();
  using RegisterFn = void (*)(ast::PluginRegistrar*);
  const auto version = reinterpret_cast<VersionFn>(dlsym(handle, "mldm_ast_plugin_abi_version"));
  const auto enrol = reinterpret_cast<RegisterFn>(dlsym(handle, "mldm_ast_plugin_register"));
  if (!version || !enrol)
    fail("not an mldm-ast plugin: it does not export mldm_ast_plugin_abi_version and mldm_ast_plugin_register (MLDM_AST_PLUGIN, ast/plugin.h)");
  const int v = version();
  if (v != MLDM_AST_PLUGIN_ABI_VERSION)
    fail("built for plugin interface version " + std::to_string(v) + ", but this mldm-ast loads version " +
         std::to_string(MLDM_AST_PLUGIN_ABI_VERSION) + ": rebuild it against this mldm-ast");
  Registrar registrar;
  try {
    enrol(&registrar);
  } catch (const std::exception& e) {
    fail(std::string("its registration failed: ") + e.what());
  } catch (...) {
    fail("its registration failed: it threw something that is not a std::exception");
  }
  if (registrar.kinds.empty()) fail("registers no system");
  std::vector<std::string> names;
  for (const auto& k : registrar.kinds) {
    if (!NameIsValid(k.name))
      fail("registers a system named \"" + k.name + "\": a name is 1 to 64 letters, digits, '_', '-' or '.'");
    if (k.name == "walk1d" || k.name == "robot") fail("registers a system named \"" + k.name + "\", a built-in system's name");
    if (const Loaded* other = Find(k.name)) fail("registers \"" + k.name + "\", which " + other->library + " registered already");
    for (const auto& n : names)
      if (n == k.name) fail("registers \"" + k.name + "\" twice");
    if (!k.builder) fail("registers \"" + k.name + "\" without a builder");
    if (!k.solver.empty() && k.solver != "mcts" && k.solver != "random" && k.solver != "cem")
      fail("registers \"" + k.name + "\" with the solver \"" + k.solver + "\": expected mcts, random, cem or none");
    names.push_back(k.name);
  }
  for (auto& k : registrar.kinds) catalog.systems.push_back({std::move(k), path});
  catalog.libraries.push_back(canonical);
}

void RegisterPluginParams(ast::SystemBuilder& builder, const std::string& system, sim::ConfigRegistry& registry) {
  const std::size_t before = registry.Keys().size();
  builder.RegisterParams(registry);
  const std::vector<std::string> keys = registry.Keys();
  for (std::size_t i = before; i < keys.size(); ++i) {
    const std::string& key = keys[i];
    const auto why = [&](const std::string& what) {
      throw sim::InputError("--plugin", "", PluginOfSystem(system), "system " + system + " registers the parameter \"" + key + "\", " + what);
    };
    if (key.empty()) why("an empty key");
    if (key == "format" || key.rfind("format.", 0) == 0) why("a key of the file format");
    if (key == "ast" || key.rfind("ast.", 0) == 0) why("in the solver's namespace ast.*");
    for (std::size_t j = 0; j < i; ++j)
      if (keys[j] == key) why("twice");
  }
}

const ast::SystemKind* FindPluginSystem(const std::string& name) {
  const Loaded* s = Find(name);
  return s ? &s->kind : nullptr;
}

std::vector<std::string> PluginSystemNames() {
  std::vector<std::string> names;
  for (const auto& s : TheCatalog().systems) names.push_back(s.kind.name);
  return names;
}

std::string PluginOfSystem(const std::string& name) {
  const Loaded* s = Find(name);
  return s ? s->library : "";
}

PluginSystemFactory::PluginSystemFactory(const std::string& name, const nlohmann::json& configuration, const std::string& origin)
    : name_(name) {
  const ast::SystemKind* kind = FindPluginSystem(name);
  if (!kind) throw sim::InputError(origin, "system", "\"" + name + "\"", "no plugin loaded registers it");
  builder_ = kind->builder();
  if (!builder_) throw sim::InputError(origin, "system", "\"" + name + "\"", "its plugin's builder returned nothing");
  sim::ConfigRegistry registry;
  RegisterPluginParams(*builder_, name, registry);
  registry.Load(configuration, origin);
  builder_->Check(origin);
  // The kinds' names, once: every system of the factory has the same.
  const std::unique_ptr<ast::Simulation> probe = builder_->Make();
  if (!probe) throw sim::InputError(origin, "system", "\"" + name + "\"", "its builder made no simulation");
  event_kinds_ = probe->EventKinds();
  if (event_kinds_.empty()) throw sim::InputError(origin, "system", "\"" + name + "\"", "its simulation names no event kind (EventKinds())");
}

std::unique_ptr<System> PluginSystemFactory::Make() const {
  std::unique_ptr<ast::Simulation> sim = builder_->Make();
  if (!sim) throw std::runtime_error("plugin system " + name_ + ": its builder made no simulation");
  auto system = std::make_unique<PluginSystem>(name_, event_kinds_, std::move(sim));
  system->Reset(0);
  return system;
}

nlohmann::json PluginSystemFactory::ConfigurationJson() const {
  sim::ConfigRegistry registry;
  RegisterPluginParams(*builder_, name_, registry);
  return registry.ToJson();
}

}  // namespace mldm::search
