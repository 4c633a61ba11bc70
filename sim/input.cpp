#include "sim/input.h"

#include <cctype>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace mldm::sim {

std::string InputError::Format(const std::string& file, const std::string& field, const std::string& value,
                               const std::string& problem) {
  std::string msg = file.empty() ? std::string("input") : file;
  if (!field.empty()) msg += ": field '" + field + "'";
  if (!value.empty()) msg += " = " + value;
  msg += ": " + problem;
  for (char& c : msg)
    if (c == '\n' || c == '\r') c = ' ';
  return msg;
}

InputError::InputError(const std::string& file, const std::string& field, const std::string& value,
                       const std::string& problem)
    : std::runtime_error(Format(file, field, value, problem)) {}

std::string JsonNode::ValueText() const {
  std::string s = j_->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 48) s = s.substr(0, 45) + "...";
  return s;
}

bool IsUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    // The length of the sequence, and the range of its second byte (which rules out overlong
    // forms, surrogates and code points past U+10FFFF).
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c < 0x80) n = 1;
    else if (c >= 0xC2 && c <= 0xDF) n = 2;
    else if (c == 0xE0) n = 3, lo = 0xA0;
    else if (c >= 0xE1 && c <= 0xEC) n = 3;
    else if (c == 0xED) n = 3, hi = 0x9F;
    else if (c >= 0xEE && c <= 0xEF) n = 3;
    else if (c == 0xF0) n = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) n = 4;
    else if (c == 0xF4) n = 4, hi = 0x8F;
    else return false;
    if (i + n > text.size()) return false;
    for (std::size_t k = 1; k < n; ++k) {
      const auto b = static_cast<unsigned char>(text[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return false;
    }
    i += n;
  }
  return true;
}

void RequireUtf8(const std::string& text, const std::string& file, const std::string& field) {
  if (!IsUtf8(text)) throw InputError(file, field, nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                                      "not valid UTF-8 text");
}

std::string FileSafe(std::string text) {
  for (char& c : text)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return text;
}

void JsonNode::Fail(const std::string& problem) const { throw InputError(file_, path_, ValueText(), problem); }

void JsonNode::RequireObject() const {
  if (!j_->is_object()) Fail("expected an object");
}

bool JsonNode::Has(std::string_view key) const {
  RequireObject();
  return j_->contains(key);
}

JsonNode JsonNode::At(std::string_view key) const {
  RequireObject();
  const std::string child = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  auto it = j_->find(key);
  if (it == j_->end()) throw InputError(file_, child, "", "missing required field");
  return JsonNode(*it, file_, child);
}

JsonNode JsonNode::Index(std::size_t i) const {
  return JsonNode((*j_)[i], file_, path_ + "[" + std::to_string(i) + "]");
}

std::size_t JsonNode::Size() const {
  if (!j_->is_array()) Fail("expected an array");
  return j_->size();
}

void JsonNode::AllowOnly(std::initializer_list<std::string_view> allowed) const {
  RequireObject();
  for (auto it = j_->begin(); it != j_->end(); ++it) {
    bool ok = false;
    for (auto a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      const std::string child = path_.empty() ? it.key() : path_ + "." + it.key();
      throw InputError(file_, child, JsonNode(it.value(), file_).ValueText(), "unknown field");
    }
  }
}

double JsonNode::Number() const {
  if (!j_->is_number()) Fail("expected a number");
  const double v = j_->get<double>();
  if (!std::isfinite(v)) Fail("expected a finite number");
  return v;
}

double JsonNode::Positive() const {
  const double v = Number();
  if (!(v > 0.0)) Fail("must be greater than zero");
  return v;
}

double JsonNode::NonNegative() const {
  const double v = Number();
  if (v < 0.0) Fail("must not be negative");
  return v;
}

double JsonNode::InRange(double lo, double hi) const {
  const double v = Number();
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "must be in [" << lo << ", " << hi << "]";
    Fail(os.str());
  }
  return v;
}

std::int64_t JsonNode::Integer(std::int64_t lo, std::int64_t hi) const {
  if (!j_->is_number_integer()) Fail("expected an integer");
  if (j_->is_number_unsigned() && j_->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
    Fail("integer too large");
  const auto v = j_->get<std::int64_t>();
  if (v < lo || v > hi) Fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::uint64_t JsonNode::Seed() const {
  if (j_->is_number_unsigned()) return j_->get<std::uint64_t>();
  if (j_->is_number_integer()) Fail("a seed must not be negative");
  Fail("expected a non-negative integer seed");
}

std::string JsonNode::String() const {
  if (!j_->is_string()) Fail("expected a string");
  return j_->get<std::string>();
}

bool JsonNode::Bool() const {
  if (!j_->is_boolean()) Fail("expected true or false");
  return j_->get<bool>();
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& origin) {
  if (static_cast<std::int64_t>(text.size()) > kMaxJsonFileBytes)
    throw InputError(origin, "", std::to_string(text.size()) + " bytes",
                     "larger than the limit of " + std::to_string(kMaxJsonFileBytes) + " bytes");
  // The depth is checked before parsing, by a scan of the brackets outside strings (a quarter of
  // the cost of a parser callback on every value, bench BM_ParseLogLine*). Up to the point where
  // the parser would find the text malformed, the scan sees the strings the parser sees, so its
  // depth is never below the parser's.
  {
    int depth = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (in_string) {
        if (c == '\\') ++i;
        else if (c == '"') in_string = false;
      } else if (c == '"') {
        in_string = true;
      } else if (c == '[' || c == '{') {
        if (++depth > kMaxJsonDepth)
          throw InputError(origin, "", "", "nested deeper than the limit of " + std::to_string(kMaxJsonDepth) + " levels");
      } else if (c == ']' || c == '}') {
        --depth;
      }
    }
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    const auto pos = what.find("parse error");
    throw InputError(origin, "", "", "malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  } catch (const nlohmann::json::exception& e) {
    // The parser's other complaints, such as a number too large for a double
    // ("[json.exception.out_of_range.406] number overflow parsing '4e400'").
    std::string what = e.what();
    const auto end = what.find("] ");
    throw InputError(origin, "", "", "malformed JSON: " + (end == std::string::npos ? what : what.substr(end + 2)));
  }
}

void RequireFileAtMost(const std::string& path, std::int64_t max_bytes, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "", "", what.empty() ? "no such file" : what + " not found (or not a regular file)");
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, "", "", (what.empty() ? "cannot read its size: " : "cannot read the " + what + ": ") + ec.message());
  if (static_cast<std::int64_t>(bytes) > max_bytes)
    throw InputError(path, "", std::to_string(bytes) + " bytes",
                     (what.empty() ? "" : what + " ") + "larger than the limit of " + std::to_string(max_bytes) + " bytes");
}

void RequireGridCells(double width_m, double height_m, double resolution_m, const std::string& file,
                      const std::string& field, const std::string& what) {
  const double cells = std::ceil(width_m / resolution_m) * std::ceil(height_m / resolution_m);
  if (!(cells <= kMaxGridCells)) {
    char text[200];
    std::snprintf(text, sizeof text, "a %.0f x %.0f m world needs %.3g %s cells at this resolution, more than the limit of %.0f",
                  width_m, height_m, cells, what.c_str(), kMaxGridCells);
    char value[32];
    std::snprintf(value, sizeof value, "%g", resolution_m);
    throw InputError(file, field, value, text);
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  RequireFileAtMost(path, kMaxJsonFileBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseJsonText(ss.str(), path);
}

namespace {
std::string TempNameFor(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() + "/" : std::string();
  return dir + "." + p.filename().string() + ".tmp." + std::to_string(::getpid());
}
}  // namespace

void RemoveStaleTemporaries(const std::string& folder, const std::string& prefix) {
  const std::string start = "." + prefix;
  std::error_code e;
  for (const auto& entry : std::filesystem::directory_iterator(folder, e)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(start, 0) == 0 && name.find(".tmp.") != std::string::npos) std::filesystem::remove(entry.path(), e);
  }
}

void PrepareOutputDirectory(const std::string& dir, const std::string& field) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, field, dir, "cannot create the directory: " + ec.message());
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(dir, field, dir, "not a directory");
  const std::string probe = (std::filesystem::path(dir) / (".write-probe.tmp." + std::to_string(::getpid()))).string();
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  const int open_error = errno;
  bool ok = f != nullptr && std::fputc('x', f) != EOF;
  if (f != nullptr) ok = std::fclose(f) == 0 && ok;
  const int write_error = errno;
  std::filesystem::remove(probe, ec);
  if (!ok)
    throw InputError(dir, field, dir, std::string("cannot write files there: ") + std::strerror(f == nullptr ? open_error : write_error));
}

void WriteFileAtomicVia(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = TempNameFor(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, "", "", "cannot write the file: " + ec.message());
  }
}

void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  WriteFileAtomicVia(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "", "", "cannot create the file (does its directory exist?)");
    errno = 0;
    write(out);
    out.flush();
    // A full disk (ENOSPC) or a quota: the temporary file is removed and the old file kept.
    if (!out) throw InputError(path, "", "", std::string("write failed: ") + (errno != 0 ? std::strerror(errno) : "unknown error"));
  });
}

}  // namespace mldm::sim
