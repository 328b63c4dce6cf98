// Drag law: tabulated C_D (thesis section 5.2, PHYSICS.md section 3) including the regime boundaries.
#include <gtest/gtest.h>

#include <cmath>

#include "drycoat/drag_law.hpp"

using namespace drycoat;

TEST(DragLaw, PiecewiseTable) {
  DragLawParams p;
  struct Row {
    double re, cd;
  };
  const Row rows[] = {{0.01, 2400.0},
                      {1.0, 24.0},
                      {1.999, 24.0 / 1.999},
                      {2.0, 18.5 / std::pow(2.0, 0.6)},
                      {10.0, 18.5 / std::pow(10.0, 0.6)},
                      {100.0, 18.5 / std::pow(100.0, 0.6)},
                      {499.0, 18.5 / std::pow(499.0, 0.6)},
                      {500.0, 18.5 / std::pow(500.0, 0.6)},
                      {1e5, 0.444416}};
  for (const auto& r : rows) EXPECT_NEAR(drag_coefficient(r.re, p), r.cd, 2e-6 * r.cd) << "Re=" << r.re;
}

TEST(DragLaw, DefaultNewtonConstantIsContinuousAt500) {
  DragLawParams p;
  const double below = drag_coefficient(500.0 * (1 - 1e-14), p), above = drag_coefficient(500.0, p);
  EXPECT_NEAR(below, 0.444416, 1e-6);   // 18.5 / 500^0.6
  EXPECT_LT(std::abs(below - above) / above, 1e-12);
  p.cd_newton = 0.44;   // a rounded constant leaves a 1 % step
  EXPECT_NEAR(std::abs(below - drag_coefficient(500.0, p)) / below, 0.0100, 2e-4);
  p.cd_newton = 0.4;   // the thesis's printed value: a 10 % jump
  EXPECT_GT(std::abs(below - drag_coefficient(500.0, p)) / 0.4, 0.1);
}

TEST(DragLaw, StokesBoundaryJumpIsTheThesis) {
  // 24/Re at Re=2 is 12, 18.5/2^0.6 = 12.2: the thesis' law steps up by 1.7 % there
  DragLawParams p;
  EXPECT_NEAR(drag_coefficient(2.0 - 1e-12, p), 12.0, 1e-9);
  EXPECT_NEAR(drag_coefficient(2.0, p), 12.2054, 1e-4);
  EXPECT_NEAR(drag_coefficient(2.0, p) / drag_coefficient(2.0 - 1e-12, p) - 1, 0.0171, 1e-4);
}

TEST(DragLaw, SchillerNaumann) {
  DragLawParams p;
  p.kind = DragLawKind::SchillerNaumann;
  EXPECT_NEAR(drag_coefficient(1.0, p), 24.0 * 1.15, 1e-12);
  EXPECT_NEAR(drag_coefficient(100.0, p), 24.0 / 100 * (1 + 0.15 * std::pow(100.0, 0.687)), 1e-12);
  EXPECT_NEAR(drag_coefficient(2000.0, p), 0.44, 1e-12);
}

TEST(DragLaw, ForceUsesProjectedArea) {
  Gas g;
  DragLawParams p;
  const double d = 400e-6;
  const Vec3 u{10, 0, 0}, v{0, 0, 0};
  const double re = reynolds(10.0, d, g);   // 266.7: intermediate regime
  const double expected = 0.5 * drag_coefficient(re, p) * g.rho * M_PI * d * d / 4 * 100.0;
  const Vec3 f = drag_force(u, v, d, g, p);
  EXPECT_NEAR(f[0], expected, 1e-15);
  EXPECT_EQ(f[1], 0.0);
  EXPECT_EQ(drag_force(v, v, d, g, p)[0], 0.0);
}

TEST(DragLaw, StokesRelaxationTime) {
  Gas g;
  DragLawParams p;
  const double d = 75e-6, rho_p = 2500, m = rho_p * M_PI * d * d * d / 6;
  EXPECT_NEAR(relaxation_time(m, d, 1e-6, g, p), rho_p * d * d / (18 * g.mu), 1e-12);
}

TEST(DragLaw, BadInputRefused) {
  DragLawParams p;
  EXPECT_THROW(drag_coefficient(0.0, p), std::invalid_argument);
  EXPECT_THROW(parse_drag_law("stokes"), std::invalid_argument);
  p.cd_newton = -1;
  EXPECT_THROW(validate(p), std::invalid_argument);
  Gas g;
  g.mu = 0;
  EXPECT_THROW(validate(g), std::invalid_argument);
}
