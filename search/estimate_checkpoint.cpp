#include "search/estimate_checkpoint.h"

#include <cstring>
#include <fstream>

#include "ast/trace.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string Base64(const std::string& in) {
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  auto byte = [&](std::size_t k) { return static_cast<std::uint32_t>(static_cast<unsigned char>(in[k])); };
  for (; i + 2 < in.size(); i += 3) {
    const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
    for (int s = 18; s >= 0; s -= 6) out += kBase64[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const std::uint32_t v = byte(i) << 16;
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8;
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += kBase64[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// False on anything that is not canonical padded base64.
bool FromBase64(const std::string& in, std::string& out) {
  if (in.size() % 4 != 0) return false;
  out.clear();
  out.reserve(in.size() / 4 * 3);
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  for (std::size_t i = 0; i < in.size(); i += 4) {
    const bool last = i + 4 == in.size();
    const int pad = last ? (in[i + 3] == '=') + (in[i + 2] == '=') : 0;
    if (pad == 1 && in[i + 2] == '=') return false;
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const int d = k >= 4 - pad ? 0 : value(in[i + static_cast<std::size_t>(k)]);
      if (d < 0) return false;
      v = v << 6 | static_cast<std::uint32_t>(d);
    }
    out += static_cast<char>(v >> 16 & 255);
    if (pad < 2) out += static_cast<char>(v >> 8 & 255);
    if (pad < 1) out += static_cast<char>(v & 255);
  }
  return true;
}

nlohmann::json SpecToJson(const SystemSpec& s) {
  nlohmann::json j = nlohmann::json::object();
  AddSystemSpecJson(s, j);
  return j;
}

SystemSpec SpecFromJson(const sim::JsonNode& n) {
  n.RequireObject();
  n.AllowOnly({"system", "configuration", "scenario", "planner"});
  SystemSpec s = SystemSpecFromJson(n);
  ValidateSystemSpec(s, n.file() + ": " + n.path());
  return s;
}

}  // namespace

nlohmann::json EstimateConfigToJson(const ast::EstimateConfig& c) {
  return {{"method", c.method},
          {"budget", {{"sim_steps", c.budget.sim_steps}}},
          {"seed", ast::SeedText(c.seed)},
          {"reset_seed", c.reset_seed ? nlohmann::json(ast::SeedText(*c.reset_seed)) : nlohmann::json(nullptr)},
          {"max_steps", c.max_steps},
          {"level", c.level},
          {"ce_population", c.ce_population},
          {"ce_elite", c.ce_elite},
          {"ce_iterations", c.ce_iterations},
          {"ce_budget_share", c.ce_budget_share},
          {"mixture", c.mixture},
          {"defensive", c.defensive},
          {"min_stddev", c.min_stddev},
          {"ams_particles", c.ams_particles},
          {"ams_runs", c.ams_runs},
          {"ams_bootstrap", c.ams_bootstrap},
          {"ams_snapshot_every", c.ams_snapshot_every},
          {"ams_max_iterations", c.ams_max_iterations}};
}

ast::EstimateConfig EstimateConfigFromJson(const nlohmann::json& doc, const std::string& file, const std::string& path) {
  const sim::JsonNode n(doc, file, path);
  n.RequireObject();
  n.AllowOnly({"method", "budget", "seed", "reset_seed", "max_steps", "level", "ce_population", "ce_elite", "ce_iterations",
               "ce_budget_share", "mixture", "defensive", "min_stddev", "ams_particles", "ams_runs", "ams_bootstrap",
               "ams_snapshot_every", "ams_max_iterations"});
  ast::EstimateConfig c;
  auto integer = [&](const char* key, std::int64_t lo, std::int64_t hi) { return n.At(key).Integer(lo, hi); };
  c.method = n.At("method").String();
  const sim::JsonNode budget = n.At("budget");
  budget.RequireObject();
  budget.AllowOnly({"sim_steps"});
  c.budget.sim_steps = budget.At("sim_steps").Integer(1, 100000000000LL);
  c.seed = ast::ParseSeedText(n.At("seed").String(), file, path + ".seed");
  if (!n.At("reset_seed").json().is_null()) c.reset_seed = ast::ParseSeedText(n.At("reset_seed").String(), file, path + ".reset_seed");
  c.max_steps = static_cast<int>(integer("max_steps", 1, 1000000000));
  c.level = n.At("level").Number();
  c.ce_population = static_cast<int>(integer("ce_population", 2, 10000000));
  c.ce_elite = n.At("ce_elite").Number();
  c.ce_iterations = static_cast<int>(integer("ce_iterations", 1, 1000000));
  c.ce_budget_share = n.At("ce_budget_share").Number();
  c.mixture = static_cast<int>(integer("mixture", 1, 1000));
  c.defensive = n.At("defensive").Number();
  c.min_stddev = n.At("min_stddev").Number();
  c.ams_particles = static_cast<int>(integer("ams_particles", 2, 1000000));
  c.ams_runs = static_cast<int>(integer("ams_runs", 0, 1000000));
  c.ams_bootstrap = static_cast<int>(integer("ams_bootstrap", 100, 10000000));
  c.ams_snapshot_every = static_cast<int>(integer("ams_snapshot_every", 1, 1000000000));
  c.ams_max_iterations = static_cast<int>(integer("ams_max_iterations", 1, 1000000000));
  try {
    c.Validate();
  } catch (const sim::InputError& e) {
    throw sim::InputError(file, path, "", e.what());
  }
  return c;
}

void WriteEstimateCheckpoint(const std::string& path, const EstimateCheckpoint& c) {
  nlohmann::json systems = nlohmann::json::array();
  for (const auto& s : c.systems) systems.push_back(SpecToJson(s));
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& st : c.journal.stages) stages.push_back({{"first", st.first}, {"records", st.records.size()}});
  const nlohmann::json header = {{"format", kEstimateCheckpointFormat},
                                 {"systems", systems},
                                 {"label", c.label},
                                 {"layouts", c.layouts},
                                 {"config", EstimateConfigToJson(c.config)},
                                 {"exact", c.exact},
                                 {"complete", c.complete},
                                 {"elapsed_s", c.elapsed_s},
                                 {"stages", stages}};
  sim::WriteFileAtomic(path, [&](std::ostream& os) {
    os << header.dump() << '\n';
    for (std::size_t k = 0; k < c.journal.stages.size(); ++k) {
      const auto& st = c.journal.stages[k];
      for (std::size_t j = 0; j < st.records.size(); j += kRecordsPerLine) {
        std::string bytes;
        for (std::size_t i = j; i < std::min(st.records.size(), j + kRecordsPerLine); ++i) {
          const std::uint64_t n = st.records[i].size();
          bytes.append(reinterpret_cast<const char*>(&n), sizeof n);
          bytes += st.records[i];
        }
        os << nlohmann::json{{"stage", k}, {"first", st.first + static_cast<std::int64_t>(j)}, {"records", Base64(bytes)}}.dump()
           << '\n';
      }
    }
  });
}

EstimateCheckpoint ReadEstimateCheckpoint(const std::string& path) {
  sim::RequireFileAtMost(path, sim::kMaxLogFileBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sim::InputError(path, "", "", "cannot be read");
  EstimateCheckpoint c;
  c.journal.origin = path;
  std::string line;
  int line_no = 0;
  bool header = false;
  std::vector<std::int64_t> want;  // records per stage, as the header says
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    const nlohmann::json j = sim::ParseJsonText(line, where);
    const sim::JsonNode n(j, where);
    n.RequireObject();
    if (!header) {
      if (!n.Has("format")) n.Fail(std::string("not an estimate checkpoint: no \"format\": \"") + kEstimateCheckpointFormat + "\"");
      const sim::JsonNode f = n.At("format");
      if (f.String() == "mldm-ast/estimate-checkpoint@1")
        f.Fail("written by an older mldm-ast (before issue 18's budget and splitting records): resume it with that version");
      if (f.String() != kEstimateCheckpointFormat) f.Fail(std::string("expected \"") + kEstimateCheckpointFormat + "\"");
      n.AllowOnly({"format", "systems", "label", "layouts", "config", "exact", "complete", "elapsed_s", "stages"});
      const sim::JsonNode systems = n.At("systems");
      if (systems.Size() < 1 || systems.Size() > 1000) systems.Fail("expected 1 to 1000 systems");
      for (std::size_t i = 0; i < systems.Size(); ++i) c.systems.push_back(SpecFromJson(systems.Index(i)));
      c.label = n.At("label").String();
      const sim::JsonNode layouts = n.At("layouts");
      if (layouts.Size() != 0 && layouts.Size() != c.systems.size()) layouts.Fail("expected none, or one name per system");
      for (std::size_t i = 0; i < layouts.Size(); ++i) c.layouts.push_back(layouts.Index(i).String());
      c.config = EstimateConfigFromJson(n.At("config").json(), where, "config");
      c.exact = n.At("exact").Bool();
      if (c.exact && c.systems.front().kind != "walk1d") n.At("exact").Fail("only for a walk1d system");
      c.complete = n.At("complete").Bool();
      c.elapsed_s = n.At("elapsed_s").InRange(0.0, 1e12);
      const sim::JsonNode stages = n.At("stages");
      if (stages.Size() > 1000000) stages.Fail("more than 1e6 stages");
      for (std::size_t k = 0; k < stages.Size(); ++k) {
        const sim::JsonNode s = stages.Index(k);
        s.AllowOnly({"first", "records"});
        c.journal.stages.push_back({s.At("first").Integer(0, INT64_MAX / 2), {}});
        want.push_back(s.At("records").Integer(0, 1000000000));
      }
      header = true;
      continue;
    }
    n.AllowOnly({"stage", "first", "records"});
    const std::int64_t k = n.At("stage").Integer(0, static_cast<std::int64_t>(c.journal.stages.size()) - 1);
    ast::EstimateJournal::Stage& st = c.journal.stages[static_cast<std::size_t>(k)];
    const std::int64_t at = st.first + static_cast<std::int64_t>(st.records.size());
    if (n.At("first").Integer(0, INT64_MAX) != at)
      n.At("first").Fail("expected " + std::to_string(at) + ": the stage's records continue where its last line ended");
    std::string bytes;
    if (!FromBase64(n.At("records").String(), bytes)) n.At("records").Fail("not base64");
    std::size_t pos = 0;
    while (pos < bytes.size()) {
      std::uint64_t len = 0;
      if (bytes.size() - pos < sizeof len) n.At("records").Fail("a record's length is cut off");
      std::memcpy(&len, bytes.data() + pos, sizeof len);
      pos += sizeof len;
      if (len > bytes.size() - pos) n.At("records").Fail("a record is cut off");
      st.records.push_back(bytes.substr(pos, static_cast<std::size_t>(len)));
      pos += static_cast<std::size_t>(len);
      if (static_cast<std::int64_t>(st.records.size()) > want[static_cast<std::size_t>(k)])
        n.At("records").Fail("more records than the header's stages." + std::to_string(k) + ".records");
    }
  }
  if (!header) throw sim::InputError(path, "format", "", "empty: not an estimate checkpoint");
  for (std::size_t k = 0; k < want.size(); ++k)
    if (static_cast<std::int64_t>(c.journal.stages[k].records.size()) != want[k])
      throw sim::InputError(path, "stages[" + std::to_string(k) + "].records", std::to_string(want[k]),
                            "but the file holds " + std::to_string(c.journal.stages[k].records.size()));
  return c;
}

}  // namespace mldm::search
