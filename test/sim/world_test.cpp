#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/rng.h"
#include "test_worlds.h"

namespace mldm::sim {
namespace {

constexpr const char* kRoomWithThings = R"({
  "format": "mldm-ast/scenario@1", "name": "things",
  "bounds": {"min": [0, 0], "max": [20, 10]},
  "start": {"x": 2, "y": 5, "theta": 0},
  "walls": [{"chain": [[10, 0], [10, 4]]}],
  "obstacles": [{"circle": {"center": [6, 5], "radius": 1}},
                {"polygon": [[14, 6], [16, 6], [16, 8], [15, 9], [14, 8]]},
                {"polygon": [[12, 1], [18, 1], [18, 2], [13, 2], [13, 3], [12, 3]]}],
  "fences": [{"chain": [[2, 8], [8, 8]]}]
})";

TEST(RayCast, KnownGeometry) {
  const auto w = test::MakeWorld(kRoomWithThings);
  EXPECT_NEAR(w->CastRay({2, 5}, 0.0, 20.0), 3.0, 1e-9);                 // circle front at x = 5
  EXPECT_NEAR(w->CastRay({2, 5}, std::numbers::pi, 20.0), 2.0, 1e-9);    // bounds wall at x = 0
  EXPECT_NEAR(w->CastRay({2, 5}, -std::numbers::pi / 2, 20.0), 5.0, 1e-9);
  EXPECT_NEAR(w->CastRay({8, 2}, 0.0, 20.0), 2.0, 1e-9);                 // the open chain wall at x = 10
  EXPECT_NEAR(w->CastRay({8, 5}, 0.0, 20.0), 12.0, 1e-9);                // above the chain: the far wall
  EXPECT_NEAR(w->CastRay({8, 5}, 0.0, 4.0), 4.0, 1e-12);                 // nothing within range
  // Fences are seen through by the LiDAR but block motion.
  EXPECT_NEAR(w->CastRay({5, 7}, std::numbers::pi / 2, 20.0), 3.0, 1e-9);
  EXPECT_TRUE(w->MotionBlocked({5, 7}, {5, 9}));
  EXPECT_FALSE(w->MotionBlocked({5, 7}, {7, 7}));
}

TEST(RayCast, AgreesWithBox2dOnRandomRays) {
  const auto w = test::MakeWorld(kRoomWithThings);
  Rng r(17);
  int compared = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec2 o{r.Uniform(0.2, 19.8), r.Uniform(0.2, 9.8)};
    if (w->PointClearance(o, 0.1) < 0.05) continue;  // skip origins on or inside geometry
    const double a = r.Uniform(-std::numbers::pi, std::numbers::pi);
    const double ours = w->CastRay(o, a, 20.0);
    const double ref = w->CastRayBox2d(o, a, 20.0, false);
    // Inside a solid obstacle both see its inner face; Box2D polygons are one-sided from
    // inside, so compare only rays that start in the free space.
    bool inside = false;
    for (const auto& s : w->scenario().obstacles) inside = inside || PointInShape(s, o);
    if (inside) continue;
    ASSERT_NEAR(ours, ref, 2e-3) << "origin " << o.x << "," << o.y << " angle " << a;
    ++compared;
  }
  EXPECT_GT(compared, 2000);
}

TEST(Clearance, AgreesWithBox2dDistance) {
  const auto w = test::MakeWorld(kRoomWithThings);
  Rng r(23);
  int touching = 0, apart = 0;
  for (int i = 0; i < 3000; ++i) {
    const OrientedBox box = w->Footprint({r.Uniform(0.5, 19.5), r.Uniform(0.5, 9.5), r.Uniform(-3.1, 3.1)});
    const double ours = w->FootprintClearance(box, 2.0);
    const double ref = w->FootprintClearanceBox2d(box, 2.0);
    bool center_inside = false;
    for (const auto& s : w->scenario().obstacles) center_inside = center_inside || PointInShape(s, box.pose.position());
    if (center_inside) {
      EXPECT_EQ(ours, 0.0);  // deep inside a solid: we report contact; GJK may not
      continue;
    }
    ASSERT_NEAR(ours, ref, 2e-3) << box.pose.x << "," << box.pose.y << "," << box.pose.theta;
    (ours == 0.0 ? touching : apart)++;
  }
  EXPECT_GT(touching, 100);
  EXPECT_GT(apart, 1000);
}

TEST(Clearance, KnownValues) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  EXPECT_DOUBLE_EQ(w->FootprintClearance(w->Footprint({15, 15, 0}), 2.0), 2.0);  // capped
  EXPECT_NEAR(w->FootprintClearance(w->Footprint({1.0, 15, 0}), 2.0), 0.5, 1e-12);
  EXPECT_NEAR(w->FootprintClearance(w->Footprint({0.6, 15, std::numbers::pi / 2}), 2.0), 0.25, 1e-12);
  EXPECT_EQ(w->FootprintClearance(w->Footprint({0.4, 15, 0}), 2.0), 0.0);
  // Rotated 45 degrees in the corner: the nearest corner of the footprint decides.
  const double reach = (0.5 + 0.35) / std::numbers::sqrt2;  // corner offset along x and y
  EXPECT_NEAR(w->FootprintClearance(w->Footprint({2.0, 15, std::numbers::pi / 4}), 2.0), 2.0 - reach, 1e-12);
  EXPECT_NEAR(w->PointClearance({1.5, 28.0}, 5.0), 1.5, 1e-12);
}

TEST(FreeSpace, OpenRoomAndEnclosures) {
  EXPECT_NEAR(test::MakeWorld(test::kOpenRoom)->FreeAreaM2(), 900.0, 1e-9);
  // A solid box removes its area; a region fenced off all round is not reachable.
  const auto w = test::MakeWorld(R"({
    "format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 30]},
    "start": {"x": 15, "y": 15},
    "obstacles": [{"box": {"min": [2, 2], "max": [4, 4]}}],
    "fences": [{"chain": [[20, 20], [26, 20], [26, 26], [20, 26]], "closed": true}]
  })");
  EXPECT_NEAR(w->FreeAreaM2(), 900.0 - 4.0 - 36.0, 1e-9);
}

// Every generator: a connected free space of the stated size, traversable by the robot.
class GeneratedWorld : public ::testing::TestWithParam<const char*> {};

TEST_P(GeneratedWorld, ConnectedFreeSpaceOfStatedSize) {
  const World w(LoadScenario(GetParam()), SimParams{});
  const double stated = w.scenario().stated_free_area_m2;
  const double measured = w.FreeAreaM2();
  EXPECT_GE(measured, 5000.0);
  EXPECT_NEAR(measured, stated, 0.03 * stated) << "flood fill from the start versus the generator's own area";

  // The robot's centre must keep half its width (plus a little) from walls. Flood-fill those
  // centres from the start; every free cell should then lie within reach of a robot centre,
  // so no part of the free space is closed to the robot.
  const GridSpec& g = w.coverage_grid();
  const double half_width = w.params().robot.width_m / 2 + 0.02;
  std::vector<std::uint8_t> reach(g.size(), 0);
  std::vector<std::pair<int, int>> stack{{g.CellX(w.scenario().start.x), g.CellY(w.scenario().start.y)}};
  reach[g.Index(stack[0].first, stack[0].second)] = 1;
  while (!stack.empty()) {
    const auto [x, y] = stack.back();
    stack.pop_back();
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (!g.Contains(nx, ny) || reach[g.Index(nx, ny)] || !w.free_cells()[g.Index(nx, ny)]) continue;
      if (w.PointClearance(g.Center(nx, ny), 1.0) < half_width) continue;
      reach[g.Index(nx, ny)] = 1;
      stack.emplace_back(nx, ny);
    }
  }
  const auto dist = DistanceTransform(reach, g.nx, g.ny);
  double unreachable_m2 = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (w.free_cells()[i] && dist[i] * g.resolution_m > 1.0) unreachable_m2 += g.CellArea();
  EXPECT_LT(unreachable_m2, 0.01 * measured) << "free area the robot's footprint cannot get near";
}

INSTANTIATE_TEST_SUITE_P(Families, GeneratedWorld, ::testing::Values("subway", "maze", "cave", "maze:7", "cave:3"));

}  // namespace
}  // namespace mldm::sim
