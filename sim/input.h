/// @file
/// Reading user input safely: every problem becomes an InputError naming the file, the field
/// and the value, which the command line turns into one line and exit status 2.
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace mldm::sim {

/// A problem with user input: what() is one line naming the file, the field, the value and the
/// problem.
class InputError : public std::runtime_error {
 public:
  /// The error of Format's message; empty `field` or `value` are left out of it.
  InputError(const std::string& file, const std::string& field, const std::string& value,
             const std::string& problem);
  /// "FILE: field 'FIELD' = VALUE: PROBLEM" ("input" when `file` is empty).
  static std::string Format(const std::string& file, const std::string& field, const std::string& value,
                            const std::string& problem);
};

/// A JSON value together with where it came from, for error messages.
class JsonNode {
 public:
  /// `j` (which must outlive the node) read from `file`, at `path` within it ("a.b[2]").
  JsonNode(const nlohmann::json& j, std::string file, std::string path = "")
      : j_(&j), file_(std::move(file)), path_(std::move(path)) {}

  const nlohmann::json& json() const { return *j_; }   ///< the value
  const std::string& file() const { return file_; }   ///< the file it came from
  const std::string& path() const { return path_; }   ///< where in the file: "a.b[2]"

  ///@{
  /// The value's JSON type.
  bool IsObject() const { return j_->is_object(); }
  bool IsArray() const { return j_->is_array(); }
  bool IsNumber() const { return j_->is_number(); }
  bool IsString() const { return j_->is_string(); }
  ///@}
  bool Has(std::string_view key) const;     ///< the object has the field `key` (it must be an object)
  JsonNode At(std::string_view key) const;  ///< the field must exist
  JsonNode Index(std::size_t i) const;      ///< the element `i` of an array, i < Size()
  std::size_t Size() const;                 ///< the value must be an array
  void RequireObject() const;               ///< an InputError unless the value is an object
  /// Every key of this object must be one of `allowed` (catches misspelt fields).
  void AllowOnly(std::initializer_list<std::string_view> allowed) const;

  /// @name The value, of the type asked for
  /// Each is an InputError naming the file, the path and the value unless the value is of that
  /// type and within the bounds.
  ///@{
  double Number() const;                                         ///< finite
  double Positive() const;                                       ///< a finite number above 0
  double NonNegative() const;                                    ///< a finite number, 0 or above
  double InRange(double lo, double hi) const;                    ///< a finite number in [lo, hi]
  std::int64_t Integer(std::int64_t lo, std::int64_t hi) const;  ///< an integer in [lo, hi]
  std::uint64_t Seed() const;                                    ///< a non-negative integer up to 2^64 - 1
  std::string String() const;                                    ///< a string
  bool Bool() const;                                             ///< true or false
  ///@}

  /// Field value with a default when absent.
  double NumberOr(std::string_view key, double fallback) const { return Has(key) ? At(key).Number() : fallback; }

  /// Throws the InputError of `problem` with this node's file, path and value.
  [[noreturn]] void Fail(const std::string& problem) const;
  /// The value as compact JSON, cut to 48 characters, for messages.
  std::string ValueText() const;

 private:
  const nlohmann::json* j_;
  std::string file_;
  std::string path_;
};

/// Whether `text` is well-formed UTF-8. Every string a reader keeps ends up in a JSON document
/// (a case, a log, a report), and JSON holds UTF-8 only.
bool IsUtf8(std::string_view text);
/// An InputError naming `file`, `field` and the text unless it is well-formed UTF-8.
void RequireUtf8(const std::string& text, const std::string& file, const std::string& field);

/// `text` with every character but letters, digits, '-' and '_' replaced by '_': a name that
/// is safe in a file name on every system (case files, campaign clusters).
std::string FileSafe(std::string text);

/// The limits every JSON reader shares (docs/RELIABILITY.md, "Limits"): a document of at most
/// kMaxJsonFileBytes (its parsed form takes several times that in memory), and values nested at
/// most kMaxJsonDepth deep (a deeper document would exhaust the parser's stack). Past either: an
/// InputError naming the file. An episode log (JSON Lines) may be kMaxLogFileBytes in all, each
/// line a document within these limits.
///@{
inline constexpr std::int64_t kMaxJsonFileBytes = 64LL << 20;  ///< 64 MiB
inline constexpr std::int64_t kMaxLogFileBytes = 1LL << 30;    ///< 1 GiB
inline constexpr int kMaxJsonDepth = 128;
///@}

/// Parses the file at `path` as JSON; a missing file, a file over the size limit or a syntax
/// error is an InputError.
nlohmann::json ReadJsonFile(const std::string& path);
/// Parses `text` as JSON within the same limits; errors name `origin` as the file.
nlohmann::json ParseJsonText(const std::string& text, const std::string& origin);
/// An InputError unless the regular file at `path` exists and holds at most `max_bytes`; `what`
/// names the file in the message ("image not found", "image larger than ..."), if given.
void RequireFileAtMost(const std::string& path, std::int64_t max_bytes, const std::string& what = "");

/// The most cells a grid over the world may have (the coverage grid, the terrain field and its
/// belief, the robot map): 25 million, 5000 x 5000, as for occupancy maps (sim/occupancy.h).
inline constexpr double kMaxGridCells = 25e6;
/// An InputError naming `file`, `field` and `resolution_m` unless a grid of that resolution over
/// a world of `width_m` x `height_m` has at most kMaxGridCells cells; `what` names the grid.
void RequireGridCells(double width_m, double height_m, double resolution_m, const std::string& file,
                      const std::string& field, const std::string& what);

/// Makes the directory `dir` (and its parents) and checks, by writing and removing a small file
/// in it, that files can be written there: an InputError naming `dir` and `field` otherwise. The
/// commands that write into a directory call it before any work, so that a read-only or missing
/// place fails at once, not after hours of search.
void PrepareOutputDirectory(const std::string& dir, const std::string& field);

/// Writes through a temporary file in the same directory and renames it into place, so a
/// crash or an error never leaves half a file. `write` fills the stream.
void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);
/// For writers that need a file name of their own (cairo): calls `write(tmp_path)` then renames.
void WriteFileAtomicVia(const std::string& path, const std::function<void(const std::string&)>& write);
/// Removes the temporary files that WriteFileAtomic(Via) leaves when killed mid-write
/// (".NAME.tmp.PID" in `folder`), of every NAME starting with `prefix`; nothing if the folder
/// is not there.
void RemoveStaleTemporaries(const std::string& folder, const std::string& prefix = "");

}  // namespace mldm::sim
