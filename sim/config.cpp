#include "sim/config.h"

#include <cmath>
#include <sstream>

#include "sim/input.h"

namespace mldm::sim {

void ConfigRegistry::Add(const std::string& key, double* field, double lo, double hi, const std::string& doc) {
  entries_.push_back({key, field, lo, hi, {}, doc});
}
void ConfigRegistry::Add(const std::string& key, int* field, int lo, int hi, const std::string& doc) {
  entries_.push_back({key, field, static_cast<double>(lo), static_cast<double>(hi), {}, doc});
}
void ConfigRegistry::Add(const std::string& key, bool* field, const std::string& doc) {
  entries_.push_back({key, field, 0, 1, {}, doc});
}
void ConfigRegistry::Add(const std::string& key, std::string* field, std::vector<std::string> choices, const std::string& doc) {
  entries_.push_back({key, field, 0, 0, std::move(choices), doc});
}

const ConfigRegistry::Entry* ConfigRegistry::Find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

namespace {
std::vector<std::string> Split(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}
}  // namespace

nlohmann::json ConfigRegistry::ToJson() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& e : entries_) {
    nlohmann::json* node = &out;
    const auto parts = Split(e.key);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) node = &(*node)[parts[i]];
    std::visit([&](auto* f) { (*node)[parts.back()] = *f; }, e.field);
  }
  return out;
}

void ConfigRegistry::Assign(const Entry& e, const nlohmann::json& value, const std::string& file) const {
  const JsonNode n(value, file, e.key);
  if (auto* d = std::get_if<double*>(&e.field)) {
    **d = n.InRange(e.lo, e.hi);
  } else if (auto* i = std::get_if<int*>(&e.field)) {
    **i = static_cast<int>(n.Integer(static_cast<std::int64_t>(e.lo), static_cast<std::int64_t>(e.hi)));
  } else if (auto* b = std::get_if<bool*>(&e.field)) {
    **b = n.Bool();
  } else {
    const std::string s = n.String();
    bool ok = false;
    std::string list;
    for (const auto& c : e.choices) {
      ok = ok || c == s;
      list += (list.empty() ? "" : ", ") + c;
    }
    if (!ok) n.Fail("must be one of " + list);
    *std::get<std::string*>(e.field) = s;
  }
}

void ConfigRegistry::Load(const nlohmann::json& doc, const std::string& file) {
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& j, const std::string& prefix) {
    if (!j.is_object()) throw InputError(file, prefix, JsonNode(j, file).ValueText(), "expected an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
      if (const Entry* e = Find(key)) {
        Assign(*e, it.value(), file);
      } else if (it.value().is_object()) {
        bool is_prefix = false;
        for (const auto& en : entries_) is_prefix = is_prefix || en.key.rfind(key + ".", 0) == 0;
        if (!is_prefix) throw InputError(file, key, "", "unknown parameter (see docs/CONFIG.md)");
        walk(it.value(), key);
      } else {
        throw InputError(file, key, JsonNode(it.value(), file).ValueText(), "unknown parameter (see docs/CONFIG.md)");
      }
    }
  };
  walk(doc, "");
}

void ConfigRegistry::Set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", "", assignment, "expected key=value");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  const Entry* e = Find(key);
  if (!e) throw InputError("--set", key, text, "unknown parameter (see docs/CONFIG.md)");
  nlohmann::json value;
  if (std::holds_alternative<std::string*>(e->field)) {
    RequireUtf8(text, "--set", key);
    value = text;
  } else {
    try {
      value = ParseJsonText(text, "--set");
    } catch (const InputError&) {
      throw InputError("--set", key, text, "not a number or boolean");
    }
  }
  Assign(*e, value, "--set");
}

std::string ConfigRegistry::MarkdownTable() const {
  std::ostringstream os;
  os << "| key | default | range | meaning |\n|---|---|---|---|\n";
  for (const auto& e : entries_) {
    os << "| `" << e.key << "` | ";
    std::visit([&](auto* f) { os << nlohmann::json(*f).dump(); }, e.field);
    os << " | ";
    if (std::holds_alternative<double*>(e.field) || std::holds_alternative<int*>(e.field)) os << e.lo << " to " << e.hi;
    else if (std::holds_alternative<bool*>(e.field)) os << "true / false";
    else {
      for (std::size_t i = 0; i < e.choices.size(); ++i) os << (i ? ", " : "") << e.choices[i];
    }
    os << " | " << e.doc << " |\n";
  }
  return os.str();
}

std::vector<std::string> ConfigRegistry::Keys() const {
  std::vector<std::string> keys;
  keys.reserve(entries_.size());
  for (const auto& e : entries_) keys.push_back(e.key);
  return keys;
}

}  // namespace mldm::sim
