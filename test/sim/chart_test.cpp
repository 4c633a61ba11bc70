#include "sim/chart.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sim/input.h"

namespace mldm::sim {
namespace {

std::string Head(const std::string& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  return s;
}

TEST(Chart, WritesLineAndBarChartsAsPngAndSvg) {
  const auto dir = std::filesystem::temp_directory_path() / "mldm_chart_test";
  std::filesystem::create_directories(dir);
  LineChart line{"coverage", "time (min)", "m2", {{"a", {0, 1, 2}, {0, 5, 9}, {0, 4, 8}, {0, 6, 10}}, {"b", {0, 1, 2}, {0, 2, 3}, {}, {}}}};
  WriteChart(line, (dir / "line.png").string());
  EXPECT_EQ(Head((dir / "line.png").string(), 8), "\x89PNG\r\n\x1a\n");
  line.log_x = true;
  line.series[0].x = {1, 10, 100};
  WriteChart(line, (dir / "line.svg").string());
  EXPECT_NE(Head((dir / "line.svg").string(), 200).find("<svg"), std::string::npos);
  const BarChart bars{"p", "probability", {{"x", 0.1, 0.05, 0.2}, {"y", 0.01, 0.01, 0.01}}, true};
  WriteChart(bars, (dir / "bars.png").string());
  EXPECT_GT(std::filesystem::file_size(dir / "bars.png"), 1000u);
  std::filesystem::remove_all(dir);
}

TEST(Chart, RefusesAnUnknownExtensionAndWritesNothing) {
  const auto path = std::filesystem::temp_directory_path() / "mldm_chart_test.jpg";
  EXPECT_THROW(WriteChart(LineChart{}, path.string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace mldm::sim
