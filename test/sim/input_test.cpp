// sim/input.h's atomic writes: a write leaves the file whole or not at all, and the temporary
// files a killed write leaves behind are found and removed; file-safe names.
#include "sim/input.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace mldm::sim {
namespace {

std::filesystem::path Fresh(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("mldm-input-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(WriteFileAtomic, AFailedWriteLeavesNothing) {
  const auto dir = Fresh("failed");
  const std::string path = (dir / "out.json").string();
  EXPECT_THROW(WriteFileAtomic(path, [](std::ostream& os) {
                 os << "half";
                 throw std::runtime_error("stop");
               }),
               std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  WriteFileAtomic(path, [](std::ostream& os) { os << "{}"; });
  std::ifstream in(path);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "{}");
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomic, StaleTemporariesAreRemovedByPrefix) {
  const auto dir = Fresh("stale");
  for (const char* name : {".checkpoint.json.tmp.123", ".case-a.json.tmp.9", "checkpoint.json", ".hidden", "a.tmp.json"})
    std::ofstream(dir / name) << "x";
  RemoveStaleTemporaries(dir.string(), "checkpoint.json");
  EXPECT_FALSE(std::filesystem::exists(dir / ".checkpoint.json.tmp.123"));
  EXPECT_TRUE(std::filesystem::exists(dir / ".case-a.json.tmp.9"));  // another prefix
  RemoveStaleTemporaries(dir.string());
  EXPECT_FALSE(std::filesystem::exists(dir / ".case-a.json.tmp.9"));
  for (const char* kept : {"checkpoint.json", ".hidden", "a.tmp.json"}) EXPECT_TRUE(std::filesystem::exists(dir / kept)) << kept;
  RemoveStaleTemporaries((dir / "missing").string());  // no folder: nothing, no error
  std::filesystem::remove_all(dir);
}

TEST(FileSafe, KeepsLettersDigitsDashesAndUnderscores) {
  EXPECT_EQ(FileSafe("stuck-x12-ym3_global"), "stuck-x12-ym3_global");
  EXPECT_EQ(FileSafe("a/b c.d\\e:\xc3\xa9"), "a_b_c_d_e___");
  EXPECT_EQ(FileSafe(""), "");
}

}  // namespace
}  // namespace mldm::sim
