// drycoat::RotatingFrame against solutions that do not use it: a particle integrated in the
// turning frame (RK4, small fixed step), mapped to the lab, must move as Newton says in the
// lab (a straight line, a parabola under gravity, a constant spin); the oscillating frame's
// angle, rate and angular acceleration against the formula and finite differences; and the
// velocity-Verlet variant the LIGGGHTS fix uses: second order with the implicit velocity
// terms, first order with the half-step velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>

#include "drycoat/rotating_frame.hpp"

using namespace drycoat;

namespace {

struct State {
  Vec3 x, v, w;   // frame coordinates (absolute), velocity and spin relative to the frame
};

State axpy(const State& s, double h, const State& d) { return {s.x + h * d.x, s.v + h * d.v, s.w + h * d.w}; }

// d/dt of (x, v, w) in the frame (no contacts: only the fictitious terms and gravity)
State rhs(const RotatingFrame& f, const State& s, double t) {
  return {s.v, f.acceleration(s.x - f.origin(), s.v, t), f.spin_acceleration(s.w, t)};
}

State rk4(const RotatingFrame& f, State s, double t0, double t1, int n,
          const std::function<void(double, const State&)>& each = nullptr) {
  const double h = (t1 - t0) / n;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i * h;
    const State k1 = rhs(f, s, t);
    const State k2 = rhs(f, axpy(s, h / 2, k1), t + h / 2);
    const State k3 = rhs(f, axpy(s, h / 2, k2), t + h / 2);
    const State k4 = rhs(f, axpy(s, h, k3), t + h);
    s = {s.x + (h / 6) * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
         s.v + (h / 6) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
         s.w + (h / 6) * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w)};
    if (each) each(t + h, s);
  }
  return s;
}

FrameParams constant(double w, Vec3 axis = {0, 0, 1}, Vec3 origin = {0, 0, 0}) {
  FrameParams p;
  p.motion = FrameMotion::Constant;
  p.omega = w;
  p.axis = axis;
  p.origin = origin;
  return p;
}

FrameParams oscillating(double theta0_deg, double f, Vec3 axis = {0, 0, 1}, Vec3 origin = {0, 0, 0}) {
  FrameParams p;
  p.motion = FrameMotion::Oscillating;
  p.theta0 = theta0_deg * M_PI / 180;
  p.freq = f;
  p.axis = axis;
  p.origin = origin;
  return p;
}

// Integrates in the frame from the lab state (x0, v0, w0) at t = 0 and returns the largest
// relative deviation, over n_check times, of the lab trajectory from x0 + v0 t + g t^2/2,
// v0 + g t, w0 (relative to the trajectory's length scale, the largest speed, |w0|).
struct Deviation {
  double x = 0, v = 0, w = 0;
};

Deviation lab_deviation(const FrameParams& p, Vec3 x0, Vec3 v0, Vec3 w0, double T, int n) {
  const RotatingFrame f(p);
  const auto s0 = f.from_lab(x0, v0, w0, 0.0);
  const Vec3 g = p.gravity;
  const double L = norm(x0) + norm(v0) * T + 0.5 * norm(g) * T * T;
  const double V = norm(v0) + norm(g) * T;
  Deviation d;
  rk4(f, {s0.x, s0.v, s0.w}, 0.0, T, n, [&](double t, const State& s) {
    const auto lab = f.to_lab(s.x, s.v, s.w, t);
    d.x = std::max(d.x, norm(lab.x - (x0 + t * v0 + (0.5 * t * t) * g)) / L);
    d.v = std::max(d.v, norm(lab.v - (v0 + t * g)) / V);
    d.w = std::max(d.w, norm(lab.w - w0) / norm(w0));
  });
  return d;
}

}   // namespace

TEST(RotatingFrame, FreeParticleConstantFrameIsAStraightLineInTheLab) {
  // 500 rad/s (the hybridizer rotor at ~4800 rpm), 0.02 s = 1.6 turns; a spinning sphere
  const auto d = lab_deviation(constant(500), {0.005, 0.001, 0.002}, {0.1, 0.3, -0.05}, {50, -20, 30}, 0.02, 20000);
  EXPECT_LT(d.x, 1e-9);
  EXPECT_LT(d.v, 1e-9);
  EXPECT_LT(d.w, 1e-9);
}

TEST(RotatingFrame, FreeParticleConstantFrameTiltedAxisAndOffsetOrigin) {
  // the library handles any axis (the LIGGGHTS fix accepts only +z and -z)
  const auto d = lab_deviation(constant(-300, {1, 2, 2}, {0.01, -0.02, 0.005}), {0.005, 0.001, 0.002},
                               {0.1, 0.3, -0.05}, {5, -20, 3}, 0.02, 20000);
  EXPECT_LT(d.x, 1e-9);
  EXPECT_LT(d.v, 1e-9);
  EXPECT_LT(d.w, 1e-9);
}

TEST(RotatingFrame, FreeParticleOscillatingFrameIsAStraightLineInTheLab) {
  // theta0 30 deg, 3 Hz, 1.5 cycles; axis -z and an origin off the particle's path
  const auto d = lab_deviation(oscillating(30, 3, {0, 0, -1}, {0.0, 0.03, 0}), {0.01, -0.02, 0.0}, {0.05, 0.02, 0.01},
                               {0, 0, 12}, 0.5, 20000);
  EXPECT_LT(d.x, 1e-9);
  EXPECT_LT(d.v, 1e-9);
  EXPECT_LT(d.w, 1e-9);
}

TEST(RotatingFrame, GravityGivesTheLabParabola) {
  for (FrameParams p : {oscillating(30, 3), constant(40, {0, 0, 1}, {0, 0.01, 0})}) {
    p.gravity = {0, -9.81, 0};
    const auto d = lab_deviation(p, {0.0, -0.02, 0.0}, {0.3, 1.2, 0.0}, {0, 0, -7}, 1.0 / 3.0, 20000);
    EXPECT_LT(d.x, 1e-9);
    EXPECT_LT(d.v, 1e-9);
    EXPECT_LT(d.w, 1e-9);
  }
}

TEST(RotatingFrame, GravityTurnsWithMinusTheta) {
  FrameParams p = constant(M_PI / 2);   // theta = 90 deg at t = 1
  p.gravity = {0, -9.81, 0};
  const FrameState s = RotatingFrame(p).state(1.0);
  // the frame's x axis points up in the lab: gravity is along -x in the frame
  EXPECT_NEAR(s.gravity[0], -9.81, 1e-12);
  EXPECT_NEAR(s.gravity[1], 0.0, 1e-12);
  EXPECT_NEAR(s.gravity[2], 0.0, 1e-12);
}

TEST(RotatingFrame, OscillatingKinematicsAgainstFormulaAndFiniteDifferences) {
  const double th0 = 30 * M_PI / 180, f = 2.6, w = 2 * M_PI * f;
  const RotatingFrame fr(oscillating(30, f));
  EXPECT_EQ(fr.theta(0), 0.0);
  EXPECT_NEAR(fr.omega(0), w * th0, 1e-12);
  EXPECT_NEAR(fr.omega_dot(0), 0.0, 1e-12);
  const double h = 1e-5;
  for (double t = 0; t < 1.0; t += 0.0173) {
    EXPECT_NEAR(fr.theta(t), th0 * std::sin(w * t), 1e-14);
    EXPECT_NEAR(fr.omega(t), th0 * w * std::cos(w * t), 1e-12);
    EXPECT_NEAR(fr.omega_dot(t), -th0 * w * w * std::sin(w * t), 1e-10);
    // central differences, error h^2/6 theta''' ~ 1e-10 * 144 rad/s
    EXPECT_NEAR((fr.theta(t + h) - fr.theta(t - h)) / (2 * h), fr.omega(t), 1e-7);
    EXPECT_NEAR((fr.omega(t + h) - fr.omega(t - h)) / (2 * h), fr.omega_dot(t), 1e-5);
    const FrameState s = fr.state(t);
    EXPECT_EQ(s.theta, fr.theta(t));
    EXPECT_EQ(s.Omega[2], fr.omega(t));
    EXPECT_EQ(s.Omega_dot[2], fr.omega_dot(t));
  }
  // one period later the frame is back
  EXPECT_NEAR(fr.theta(1 / f + 0.1), fr.theta(0.1), 1e-12);
  const RotatingFrame c(constant(500));
  EXPECT_DOUBLE_EQ(c.theta(0.01), 5.0);
  EXPECT_EQ(c.omega(3.0), 500.0);
  EXPECT_EQ(c.omega_dot(3.0), 0.0);
}

TEST(RotatingFrame, LabMappingRoundTripsAndMatchesTheDefinitions) {
  FrameParams p = oscillating(45, 1.7, {0, 0, 1}, {0.01, 0.02, 0});
  const RotatingFrame f(p);
  const double t = 0.123;
  const Vec3 x{0.03, -0.01, 0.002}, v{0.4, -0.2, 0.1}, w{3, 4, 5};
  const auto lab = f.to_lab(x, v, w, t);
  const auto back = f.from_lab(lab.x, lab.v, lab.w, t);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(back.x[d], x[d], 1e-15);
    EXPECT_NEAR(back.v[d], v[d], 1e-14);
    EXPECT_NEAR(back.w[d], w[d], 1e-13);
  }
  // the lab velocity is the derivative of the lab position of a point moving with v in the frame
  const double h = 1e-6;
  const Vec3 dx = (1.0 / (2 * h)) * (f.to_lab_position(x + h * v, t + h) - f.to_lab_position(x - h * v, t - h));
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(dx[d], lab.v[d], 1e-8);
}

TEST(RotatingFrame, RefusesBadParameters) {
  EXPECT_THROW(RotatingFrame(constant(1, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(RotatingFrame(oscillating(30, 0)), std::invalid_argument);
  EXPECT_THROW(RotatingFrame(oscillating(30, -2)), std::invalid_argument);
  EXPECT_THROW(RotatingFrame(constant(NAN)), std::invalid_argument);
  EXPECT_THROW(parse_frame_motion("spinning"), std::invalid_argument);
  try {
    parse_frame_motion("spinning");
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "omega 'spinning': accepted values are constant, oscillating");
  }
}

namespace {
// LIGGGHTS' fix nve/sphere (velocity Verlet: half kick, drift, force with the half-step
// velocity, half kick) with the fix's verlet_acceleration as the only force; the spin
// likewise. Returns the largest lab-frame position error relative to the straight line.
struct VerletError {
  double x = 0, v = 0, w = 0;
};

VerletError verlet_free_particle(const FrameParams& p, VelocityTerms mode, double T, int n) {
  const RotatingFrame f(p);
  const Vec3 x0{0.005, 0.001, 0.002}, v0{0.1, 0.3, -0.05}, w0{50, -20, 30};
  const auto s0 = f.from_lab(x0, v0, w0, 0.0);
  Vec3 x = s0.x, v = s0.v, w = s0.w;
  const double dt = T / n;
  const Vec3 zero{0, 0, 0};
  Vec3 a = f.verlet_acceleration(0.0, x - f.origin(), v, zero, dt, VelocityTerms::HalfStep);   // setup: full-step v
  Vec3 al = f.verlet_spin_acceleration(0.0, w, zero, dt, VelocityTerms::HalfStep);
  VerletError e;
  const double L = norm(x0) + norm(v0) * T;
  for (int i = 1; i <= n; ++i) {
    v = v + (0.5 * dt) * a;
    w = w + (0.5 * dt) * al;
    x = x + dt * v;
    const double t = i * dt;
    const auto step = f.verlet_step(t, dt, mode);   // as the fix: once per step, then per particle
    a = step.acceleration(x - f.origin(), v, zero);
    al = step.spin_acceleration(w, zero);
    v = v + (0.5 * dt) * a;
    w = w + (0.5 * dt) * al;
    const auto lab = f.to_lab(x, v, w, t);
    e.x = std::max(e.x, norm(lab.x - (x0 + t * v0)) / L);
    e.v = std::max(e.v, norm(lab.v - v0) / norm(v0));
    e.w = std::max(e.w, norm(lab.w - w0) / norm(w0));
  }
  return e;
}
}   // namespace

TEST(RotatingFrame, VerletWithImplicitVelocityTermsIsSecondOrder) {
  // the LIGGGHTS test's case: 500 rad/s, 20000 steps of 1e-6 s, and half / double the step
  for (const FrameParams& p : {constant(500), oscillating(30, 3)}) {
    const double T = p.motion == FrameMotion::Constant ? 0.02 : 0.5;
    const auto e1 = verlet_free_particle(p, VelocityTerms::Implicit, T, 10000);
    const auto e2 = verlet_free_particle(p, VelocityTerms::Implicit, T, 20000);
    const auto h1 = verlet_free_particle(p, VelocityTerms::HalfStep, T, 10000);
    const auto h2 = verlet_free_particle(p, VelocityTerms::HalfStep, T, 20000);
    const double order_implicit = std::log2(e1.x / e2.x), order_half = std::log2(h1.x / h2.x);
    std::printf(
        "  %s: position error implicit %.3g -> %.3g (order %.2f), half-step %.3g -> %.3g (order %.2f); "
        "spin error implicit %.3g, half-step %.3g\n",
        p.motion == FrameMotion::Constant ? "constant 500 rad/s" : "oscillating 30 deg 3 Hz", e1.x, e2.x,
        order_implicit, h1.x, h2.x, order_half, e2.w, h2.w);
    EXPECT_NEAR(order_implicit, 2.0, 0.15);
    EXPECT_NEAR(order_half, 1.0, 0.15);
    EXPECT_LT(e2.x, h2.x);
    EXPECT_LT(e2.w, h2.w);
    if (p.motion == FrameMotion::Constant) {
      EXPECT_LT(e2.x, 1e-5);   // what tests/python/test_frame_fix.py allows LIGGGHTS
      EXPECT_LT(e2.w, 1e-5);
    }
  }
}

TEST(RotatingFrame, AxisAlongZFormEqualsTheGeneralForm) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Vec3 axis : {Vec3{0, 0, 1}, Vec3{0, 0, -1}}) {
    for (FrameParams p : {oscillating(30, 2.6, axis, {0.01, -0.02, 0.003}), constant(-500, axis)}) {
      p.gravity = {3, -9, 1};
      const RotatingFrame f(p);
      for (const VelocityTerms mode : {VelocityTerms::Implicit, VelocityTerms::HalfStep}) {
        const auto step = f.verlet_step(0.0123, 2e-6, mode);
        ASSERT_TRUE(step.along_z);
        for (int i = 0; i < 200; ++i) {
          const Vec3 r{0.03 * u(rng), 0.03 * u(rng), 0.01 * u(rng)}, v{u(rng), u(rng), u(rng)};
          const Vec3 ao{100 * u(rng), 100 * u(rng), 100 * u(rng)};
          const Vec3 a = step.acceleration_z(r, v, ao), g = step.acceleration_general(r, v, ao);
          for (int d = 0; d < 3; ++d) EXPECT_NEAR(a[d], g[d], 1e-12 * (1 + norm(g)));
          // momentum form (what the fix calls): m a and I alpha without dividing by m or I
          const double m = 8.4e-8 * (1 + 0.5 * u(rng)), I = 0.4 * m * 4e-8;
          const Vec3 F = step.force(m, r, v, m * ao);
          for (int d = 0; d < 3; ++d) EXPECT_NEAR(F[d], m * g[d], 1e-12 * m * (1 + norm(g)));
          const Vec3 w{300 * u(rng), 300 * u(rng), 300 * u(rng)}, al{1e4 * u(rng), 1e4 * u(rng), 1e4 * u(rng)};
          const Vec3 T = step.torque(I, w, I * al), Ta = step.spin_acceleration(w, al);
          for (int d = 0; d < 3; ++d) EXPECT_NEAR(T[d], I * Ta[d], 1e-12 * I * (1 + norm(Ta)));
        }
      }
    }
  }
  // and the general axis through the momentum form
  FrameParams tilted = oscillating(20, 3, {1, 2, 2});
  tilted.gravity = {0, -9.81, 0};
  const auto step = RotatingFrame(tilted).verlet_step(0.05, 1e-6, VelocityTerms::Implicit);
  EXPECT_FALSE(step.along_z);
  const Vec3 r{0.01, 0.02, -0.01}, v{0.3, -0.2, 0.1}, ao{5, 6, -7}, w{10, 20, 30};
  const double m = 2.0, I = 0.1;
  const Vec3 F = step.force(m, r, v, m * ao), a = step.acceleration(r, v, ao);
  const Vec3 T = step.torque(I, w, I * ao), al = step.spin_acceleration(w, ao);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(F[d], m * a[d], 1e-12 * norm(a));
    EXPECT_NEAR(T[d], I * al[d], 1e-12 * norm(al));
  }
}
