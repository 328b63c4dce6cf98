// Locator: every point of a box is found in a tet that contains it; outside points are
// reported as outside; the cached walk agrees with the global search.
#include <gtest/gtest.h>

#include <random>

#include "drycoat/locator.hpp"

using namespace drycoat;

TEST(Locator, FindsContainingTet) {
  const TetMesh m = make_box_mesh({0, 0, 0}, {1, 2, 0.5}, 8, 10, 4);
  ASSERT_EQ(m.tets.size(), 8u * 10 * 4 * 6);
  TetLocator loc(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(0, 1), uy(0, 2), uz(0, 0.5);
  int hint = -1;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 x{ux(rng), uy(rng), uz(rng)};
    std::array<double, 4> b;
    const int t = loc.locate(x, hint, &b);
    ASSERT_GE(t, 0);
    Vec3 y{0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      EXPECT_GE(b[k], -1e-9);
      y = y + b[k] * m.points[m.tets[t][k]];
    }
    EXPECT_NEAR(norm(y - x), 0.0, 1e-12);
    EXPECT_EQ(t, loc.locate_global(x)) << "walk and global search disagree";
    hint = t;
  }
}

TEST(Locator, OutsidePointsAreCounted) {
  const TetMesh m = make_box_mesh({0, 0, 0}, {1, 1, 1}, 4, 4, 4);
  TetLocator loc(m);
  EXPECT_EQ(loc.locate({1.5, 0.5, 0.5}, 3), -1);
  EXPECT_EQ(loc.locate({-0.1, 0.5, 0.5}, -1), -1);
  EXPECT_EQ(loc.stats().outside, 2u);
}

TEST(Locator, WalkTakesFewStepsForSmallMoves) {
  const TetMesh m = make_box_mesh({0, 0, 0}, {1, 1, 1}, 20, 20, 20);
  TetLocator loc(m);
  int hint = -1;
  Vec3 x{0.1, 0.1, 0.1};
  for (int i = 0; i < 1000; ++i) {
    x = x + Vec3{7e-4, 5e-4, 3e-4};
    hint = loc.locate(x, hint);
    ASSERT_GE(hint, 0);
  }
  EXPECT_EQ(loc.stats().global_searches, 1u);   // only the first call
  EXPECT_LT(static_cast<double>(loc.stats().walk_steps) / loc.stats().walk_hits, 1.0);
}
