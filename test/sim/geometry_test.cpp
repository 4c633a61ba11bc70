#include "sim/geometry.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/fast_math.h"
#include "sim/rng.h"

namespace mldm::sim {
namespace {

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * std::numbers::pi / 2), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-15);
}

TEST(Geometry, RaySegmentAndCircle) {
  const Segment wall{{5, -1}, {5, 1}};
  EXPECT_NEAR(*RaySegment({0, 0}, {1, 0}, wall), 5.0, 1e-12);
  EXPECT_FALSE(RaySegment({0, 0}, {-1, 0}, wall));
  EXPECT_FALSE(RaySegment({0, 0}, {0, 1}, wall));
  const Circle c{{10, 0}, 2};
  EXPECT_NEAR(*RayCircle({0, 0}, {1, 0}, c), 8.0, 1e-12);
  EXPECT_FALSE(RayCircle({0, 0}, {0, 1}, c));
  EXPECT_EQ(*RayCircle({10, 0.5}, {1, 0}, c), 0.0);  // starts inside
}

TEST(Geometry, BoxSegmentDistance) {
  const OrientedBox box{{0, 0, 0}, 0.5, 0.35};
  EXPECT_NEAR(BoxSegmentDistance(box, {{2, -1}, {2, 1}}), 1.5, 1e-12);
  EXPECT_NEAR(BoxSegmentDistance(box, {{-1, 1}, {1, 1}}), 0.65, 1e-12);
  EXPECT_EQ(BoxSegmentDistance(box, {{-1, 0}, {1, 0}}), 0.0);  // crosses the box
  // Corner-to-corner diagonal: from (0.5, 0.35) to the point (1.5, 1.35).
  EXPECT_NEAR(BoxSegmentDistance(box, {{1.5, 1.35}, {3, 3}}), std::sqrt(2.0), 1e-12);
  const OrientedBox turned{{0, 0, std::numbers::pi / 2}, 0.5, 0.35};
  EXPECT_NEAR(BoxSegmentDistance(turned, {{2, -1}, {2, 1}}), 1.65, 1e-12);
  EXPECT_NEAR(BoxCircleDistance(box, {{3, 0}, 1}), 1.5, 1e-12);
}

TEST(Geometry, SegmentMeetsBox) {
  const Vec2 lo{0, 0}, hi{2, 1};
  EXPECT_TRUE(SegmentMeetsBox({-1, 0.5}, {3, 0.5}, lo, hi));   // straight through
  EXPECT_TRUE(SegmentMeetsBox({0.5, 0.5}, {1, 0.6}, lo, hi));  // wholly inside
  EXPECT_TRUE(SegmentMeetsBox({-1, 1}, {3, 1}, lo, hi));       // along the top side: touching counts
  EXPECT_TRUE(SegmentMeetsBox({2, 1}, {3, 2}, lo, hi));        // from a corner out
  EXPECT_FALSE(SegmentMeetsBox({-1, 1.01}, {3, 1.01}, lo, hi));
  EXPECT_FALSE(SegmentMeetsBox({-1, 0}, {0, 2}, lo, hi));      // passes the corner (0, 1) outside
  EXPECT_FALSE(SegmentMeetsBox({3, 0.5}, {4, 0.5}, lo, hi));   // beyond the right side
  EXPECT_FALSE(SegmentMeetsBox({0.5, 1.5}, {0.5, 1.5}, lo, hi));  // a point outside
  EXPECT_TRUE(SegmentMeetsBox({0.5, 0.5}, {0.5, 0.5}, lo, hi));   // a point inside
  const double nan = std::nan("");
  EXPECT_FALSE(SegmentMeetsBox({nan, 0.5}, {1, 0.5}, lo, hi));
  EXPECT_FALSE(SegmentMeetsBox({0.5, 0.5}, {0.5, nan}, lo, hi));
}

TEST(Geometry, PointInPolygonAndArea) {
  const std::vector<Vec2> l_shape{{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  EXPECT_TRUE(PointInPolygon(l_shape, {0.5, 3}));
  EXPECT_FALSE(PointInPolygon(l_shape, {2, 2}));
  EXPECT_NEAR(PolygonArea(l_shape), 7.0, 1e-12);
}

TEST(FastMath, Atan2WithinTolerance) {
  Rng r(3);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double y = r.Uniform(-10, 10), x = r.Uniform(-10, 10);
    worst = std::max(worst, std::fabs(FastAtan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_NEAR(FastAtan2(0, -1), std::numbers::pi, 1e-9);
  EXPECT_NEAR(FastAtan2(1, 0), std::numbers::pi / 2, 1e-9);
}

}  // namespace
}  // namespace mldm::sim
