// Single particle in a uniform stream: the drag update against the analytic solutions
// of the same C_D law in each regime, and the stiff limit dt >> tau.
//
// With w = u - v (1D, u constant) and m dw/dt = -1/2 C_D rho A w^2:
//   Stokes (C_D = 24/Re):        w = w0 exp(-t/tau_s),   tau_s = rho_p d^2 / (18 mu)
//   intermediate (18.5/Re^0.6):  dw/dt = -c w^1.4  ->  w = (w0^-0.4 + 0.4 c t)^-2.5
//   Newton (C_D = newton_cd, 0.4444): dw/dt = -k w^2  ->  w = w0 / (1 + k w0 t)
#include <gtest/gtest.h>

#include <cmath>

#include "drycoat/drag_integrator.hpp"

using namespace drycoat;

namespace {
struct Particle {
  double d, rho_p;
  double mass() const { return rho_p * M_PI * d * d * d / 6; }
};

// integrate v' = F/m with the drag step alone (what the fix does inside LIGGGHTS' Verlet)
double run(double w0, double t_end, double dt, const Particle& p, DragIntegration mode, const Gas& g,
           const DragLawParams& law) {
  const Vec3 u{w0, 0, 0};
  Vec3 v{0, 0, 0};
  const int n = static_cast<int>(std::llround(t_end / dt));
  for (int i = 0; i < n; ++i) {
    const auto s = drag_step(u, v, p.mass(), p.d, dt, g, law, mode);
    v = v + (dt / p.mass()) * s.force;
  }
  return u[0] - v[0];
}
}   // namespace

TEST(DragIntegrator, StokesRegimeMatchesExponential) {
  Gas g;
  DragLawParams law;
  Particle p{20e-6, 2500};
  const double w0 = 0.5;   // Re = 0.67
  ASSERT_LT(reynolds(w0, p.d, g), 2.0);
  const double tau = p.rho_p * p.d * p.d / (18 * g.mu);
  const double t = 2 * tau;
  const double exact = w0 * std::exp(-t / tau);
  // the exponential update is exact for linear drag, at any step
  EXPECT_NEAR(run(w0, t, tau / 3, p, DragIntegration::Implicit, g, law), exact, 1e-12);
  EXPECT_NEAR(run(w0, t, 2 * tau, p, DragIntegration::Implicit, g, law), exact, 1e-12);
  // explicit converges at first order
  const double e1 = std::abs(run(w0, t, tau / 50, p, DragIntegration::Explicit, g, law) - exact);
  const double e2 = std::abs(run(w0, t, tau / 100, p, DragIntegration::Explicit, g, law) - exact);
  EXPECT_NEAR(e1 / e2, 2.0, 0.1);
}

TEST(DragIntegrator, IntermediateRegimeMatchesPowerLaw) {
  Gas g;
  DragLawParams law;
  Particle p{400e-6, 5000};
  const double w0 = 10.0;   // Re from 267 down to ~60 over the run
  const double c =
      0.5 * law.c_intermediate * g.rho * M_PI * p.d * p.d / 4 * std::pow(g.mu / (g.rho * p.d), 0.6) / p.mass();
  const double t = 0.5;
  const double exact = std::pow(std::pow(w0, -0.4) + 0.4 * c * t, -2.5);
  ASSERT_GT(reynolds(exact, p.d, g), 2.0);
  const double num = run(w0, t, 1e-5, p, DragIntegration::Auto, g, law);
  EXPECT_NEAR(num, exact, 2e-3 * exact);
}

TEST(DragIntegrator, NewtonRegimeMatchesHyperbola) {
  Gas g;
  DragLawParams law;
  Particle p{1e-3, 5000};
  const double w0 = 50.0;   // Re 3333 -> stays above 500 for the run
  const double k = 0.5 * newton_cd(DragLawParams{}) * g.rho * M_PI * p.d * p.d / 4 / p.mass();
  const double t = 0.05;
  const double exact = w0 / (1 + k * w0 * t);
  ASSERT_GT(reynolds(exact, p.d, g), 500.0);
  EXPECT_NEAR(run(w0, t, 1e-6, p, DragIntegration::Auto, g, law), exact, 1e-3 * exact);
}

class StiffDrag : public ::testing::TestWithParam<double> {};

// dt/tau = 0.01, 1, 100, 1e4: the automatic update stays bounded and monotone, and
// relaxes to the gas velocity; explicit blows up where dt > 2 tau.
TEST_P(StiffDrag, AutoStaysBoundedAndMonotone) {
  const double ratio = GetParam();
  Gas g;
  DragLawParams law;
  Particle p{10e-6, 2500};   // tau = 0.77 ms
  const double w0 = 0.1;
  const double tau = relaxation_time(p.mass(), p.d, w0, g, law);
  const double dt = ratio * tau;
  const Vec3 u{w0, 0, 0};
  Vec3 v{0, 0, 0};
  double prev = w0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = drag_step(u, v, p.mass(), p.d, dt, g, law, DragIntegration::Auto);
    EXPECT_EQ(s.implicit, ratio > 0.5);
    v = v + (dt / p.mass()) * s.force;
    const double w = u[0] - v[0];
    ASSERT_TRUE(std::isfinite(w));
    ASSERT_GE(w, -1e-12 * w0) << "overshoot at step " << i;
    ASSERT_LE(w, prev + 1e-15);
    prev = w;
  }
  if (ratio >= 1) {
    EXPECT_LT(prev, 1e-6 * w0);
  }
  // explicit: unstable beyond dt = 2 tau
  Vec3 ve{0, 0, 0};
  for (int i = 0; i < 20; ++i)
    ve = ve + (dt / p.mass()) * drag_step(u, ve, p.mass(), p.d, dt, g, law, DragIntegration::Explicit).force;
  if (ratio > 2) {
    EXPECT_FALSE(std::abs(u[0] - ve[0]) <= w0) << "explicit drag should be unstable at dt/tau=" << ratio;
  }
}

INSTANTIATE_TEST_SUITE_P(DtOverTau, StiffDrag, ::testing::Values(0.01, 1.0, 100.0, 1e4));
