/// @file
/// A registry of named parameters bound to the fields of parameter structs: one description
/// gives JSON reading (with validation), writing, `--set key=value` overrides, and the table
/// of every parameter with its default in docs/CONFIG.md (`mldm-ast config --markdown`).
#pragma once

#include <functional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace mldm::sim {

/// The registry: parameters added by key, each bound to a field that must outlive it.
class ConfigRegistry {
 public:
  ///@{
  /// Binds `key` to `*field`: a number in [lo, hi], an integer in [lo, hi], a boolean, or a
  /// string that must be one of `choices`; `doc` is its meaning in the table. The field's
  /// current value is the default shown.
  void Add(const std::string& key, double* field, double lo, double hi, const std::string& doc);
  void Add(const std::string& key, int* field, int lo, int hi, const std::string& doc);
  void Add(const std::string& key, bool* field, const std::string& doc);
  void Add(const std::string& key, std::string* field, std::vector<std::string> choices, const std::string& doc);
  ///@}

  /// Nested JSON ({"a": {"b": 1}} for key "a.b").
  nlohmann::json ToJson() const;
  /// Reads every key present in `doc` (nested objects); unknown keys, wrong types and values
  /// out of range are InputErrors naming `file` and the key.
  void Load(const nlohmann::json& doc, const std::string& file);
  /// "key=value" from the command line; the value is parsed as the field's type.
  void Set(const std::string& assignment);
  /// A Markdown table: key, default (the current values), range, meaning.
  std::string MarkdownTable() const;
  /// Every key, in the order they were added.
  std::vector<std::string> Keys() const;

 private:
  struct Entry {
    std::string key;
    std::variant<double*, int*, bool*, std::string*> field;
    double lo = 0, hi = 0;
    std::vector<std::string> choices;
    std::string doc;
  };
  const Entry* Find(const std::string& key) const;
  void Assign(const Entry& e, const nlohmann::json& value, const std::string& file) const;
  std::vector<Entry> entries_;
};

}  // namespace mldm::sim
