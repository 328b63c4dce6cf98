// drycoat: a reference frame turning about a fixed axis with a prescribed angle theta(t),
// and the fictitious forces on a particle described in it (used by the LIGGGHTS fix
// frame/rotating; doc page coupling/liggghts/fix_frame_rotating.md).
//
// Motions:  constant     theta = W t                     (a rotor turning at W rad/s)
//           oscillating  theta = theta0 sin(2 pi f t)    (theta(0) = 0, theta'(0) = 2 pi f theta0:
//                                                          LIGGGHTS move/mesh riggle)
// With k the unit axis, Omega = theta' k, Omega_dot = theta'' k, r = x - origin in frame
// coordinates and v the velocity relative to the frame, the acceleration of a particle is
//
//   a = R(-theta) g  -  Omega_dot x r  -  2 Omega x v  -  Omega x (Omega x r)
//       (lab gravity turned by -theta; Euler; Coriolis; centrifugal)
//
// and, with w its spin relative to the frame, its angular acceleration (the torque divided
// by the moment of inertia, so independent of it) is
//
//   alpha = -(Omega_dot + Omega x w)       (Euler term of the spin; gyroscopic term)
//
// Lab quantities: x_lab = origin + R(theta) r, v_lab = R(theta)(v + Omega x r),
// w_lab = R(theta)(w + Omega)  (R(theta) leaves vectors along k unchanged, so in 2D with k = z
// this is w_lab = w + Omega).
//
// Velocity Verlet (LIGGGHTS fix nve/sphere) evaluates forces with the half-step velocity
// v(n+1/2); a velocity-dependent force evaluated there makes the scheme first order in dt.
// VerletStep offers the second-order alternative: the Coriolis (and gyroscopic)
// term evaluated at the end-of-step velocity u = v(n+1) that the last half kick will produce,
// u = v(n+1/2) + dt/2 (a_other + a(r, u)), solved exactly (a 3x3 linear system, closed form).
#pragma once
#include <string>

#include "drycoat/vec3.hpp"

namespace drycoat {

enum class FrameMotion { Constant, Oscillating };

FrameMotion parse_frame_motion(const std::string& name);   // "constant" | "oscillating"

struct FrameParams {
  FrameMotion motion = FrameMotion::Constant;
  double omega = 0.0;      // rad/s (constant)
  double theta0 = 0.0;     // rad (oscillating amplitude)
  double freq = 0.0;       // Hz (oscillating), > 0
  Vec3 origin{0, 0, 0};    // a point on the axis (m)
  Vec3 axis{0, 0, 1};      // direction of the axis; normalised by RotatingFrame, must not be zero
  Vec3 gravity{0, 0, 0};   // lab-frame gravitational acceleration (m/s^2); zero: none
};

// Everything about the frame at one time that the per-particle formulas need.
struct FrameState {
  double theta = 0, omega = 0, omega_dot = 0;   // rad, rad/s, rad/s^2 (about the axis)
  double cos_theta = 1, sin_theta = 0;
  Vec3 Omega{0, 0, 0}, Omega_dot{0, 0, 0};   // omega k, omega_dot k
  Vec3 gravity{0, 0, 0};                     // R(-theta) g: lab gravity in frame coordinates
};

// How the velocity-dependent terms (Coriolis, gyroscopic) see the velocity inside a
// velocity-Verlet step: the half-step value the integrator holds at force time (first
// order), or the end-of-step value solved implicitly (second order).
enum class VelocityTerms { HalfStep, Implicit };

class RotatingFrame {
 public:
  explicit RotatingFrame(const FrameParams& p);   // throws std::invalid_argument
  const FrameParams& params() const { return p_; }
  const Vec3& axis() const { return p_.axis; }
  const Vec3& origin() const { return p_.origin; }

  double theta(double t) const;       // rad
  double omega(double t) const;       // theta'(t), rad/s
  double omega_dot(double t) const;   // theta''(t), rad/s^2
  FrameState state(double t) const;

  // Acceleration of a particle at r = x - origin (frame coordinates) moving with v relative
  // to the frame (gravity, Euler, Coriolis, centrifugal).
  Vec3 acceleration(const Vec3& r, const Vec3& v, double t) const { return acceleration(state(t), r, v); }
  static Vec3 acceleration(const FrameState& s, const Vec3& r, const Vec3& v) {
    return position_acceleration(s, r) + coriolis(s, v);
  }
  // the terms that depend on position and time only: R(-theta) g - Omega_dot x r - Omega x (Omega x r)
  static Vec3 position_acceleration(const FrameState& s, const Vec3& r) {
    return s.gravity - cross(s.Omega_dot, r) - cross(s.Omega, cross(s.Omega, r));
  }
  static Vec3 coriolis(const FrameState& s, const Vec3& v) { return -2.0 * cross(s.Omega, v); }

  // Angular acceleration of a particle spinning with w relative to the frame.
  Vec3 spin_acceleration(const Vec3& w, double t) const { return spin_acceleration(state(t), w); }
  static Vec3 spin_acceleration(const FrameState& s, const Vec3& w) {
    return -1.0 * (s.Omega_dot + cross(s.Omega, w));
  }

  // One velocity-Verlet step of size dt at the frame state s: what the per-particle
  // formulas below need, computed once per step (the implicit solves' coefficients).
  struct VerletStep {
    FrameState s;
    Vec3 axis;
    bool along_z = false;   // axis (0, 0, 1) or (0, 0, -1): acceleration_z
    double dt = 0;
    VelocityTerms mode = VelocityTerms::Implicit;
    double c_v = 0, inv_v = 1;   // Coriolis solve: c = dt theta', 1 / (1 + c^2)
    double c_w = 0, inv_w = 1;   // gyroscopic solve: c = dt theta' / 2

    // The fictitious acceleration to add at force time: v is the velocity the integrator
    // holds then (v(n+1/2)), a_other the acceleration from all other forces known then.
    // HalfStep: acceleration(s, r, v). Implicit: acceleration(s, r, u) with
    // u = v + dt/2 (a_other + acceleration(s, r, u)), the velocity the step ends with.
    Vec3 acceleration(const Vec3& r, const Vec3& v, const Vec3& a_other) const {
      return along_z ? acceleration_z(r, v, a_other) : acceleration_general(r, v, a_other);
    }
    Vec3 acceleration_general(const Vec3& r, const Vec3& v, const Vec3& a_other) const {
      const Vec3 a_pos = position_acceleration(s, r);
      if (mode == VelocityTerms::HalfStep) return a_pos + coriolis(s, v);
      // u + dt (Omega x u) = v + dt/2 (a_other + a_pos)
      const Vec3 u = solve(v + (0.5 * dt) * (a_other + a_pos), c_v, inv_v);
      return a_pos + coriolis(s, u);
    }
    // The same written out for an axis along +z or -z (Omega = (0, 0, w)), a third of the
    // work of the general form (the LIGGGHTS fix's only case; equal to it to rounding, tested).
    Vec3 acceleration_z(const Vec3& r, const Vec3& v, const Vec3& a_other) const {
      const double w = s.Omega[2], wd = s.Omega_dot[2], w2 = w * w;
      // gravity - Omega_dot x r - Omega x (Omega x r)
      const double ax = s.gravity[0] + wd * r[1] + w2 * r[0];
      const double ay = s.gravity[1] - wd * r[0] + w2 * r[1];
      const double az = s.gravity[2];
      double ux = v[0], uy = v[1];
      if (mode == VelocityTerms::Implicit) {
        const double h = 0.5 * dt, px = v[0] + h * (a_other[0] + ax), py = v[1] + h * (a_other[1] + ay);
        const double c = dt * w;   // u + c (e_z x u) = p
        ux = inv_v * (px + c * py);
        uy = inv_v * (py - c * px);
      }
      // - 2 Omega x u
      return {ax + 2 * w * uy, ay - 2 * w * ux, az};
    }
    // The same for the spin: alpha_other = other torques / moment of inertia;
    // implicit: u = w + dt/2 (alpha_other + spin_acceleration(s, u)).
    Vec3 spin_acceleration(const Vec3& w, const Vec3& alpha_other) const {
      if (mode == VelocityTerms::HalfStep) return RotatingFrame::spin_acceleration(s, w);
      // u + dt/2 (Omega x u) = w + dt/2 (alpha_other - Omega_dot)
      const Vec3 u = solve(w + (0.5 * dt) * (alpha_other - s.Omega_dot), c_w, inv_w);
      return RotatingFrame::spin_acceleration(s, u);
    }
    // The same as force and torque, m acceleration(r, v, f_other / m) and
    // I spin_acceleration(w, t_other / I), written in momentum form so that no division per
    // particle is needed (the solves are linear: solve(m p) = m solve(p)). This is what the
    // LIGGGHTS fix calls for each particle.
    Vec3 force(double m, const Vec3& r, const Vec3& v, const Vec3& f_other) const {
      if (!along_z) return m * acceleration_general(r, v, (1.0 / m) * f_other);
      const double w = s.Omega[2], wd = s.Omega_dot[2], w2 = w * w;
      const double ax = s.gravity[0] + wd * r[1] + w2 * r[0];
      const double ay = s.gravity[1] - wd * r[0] + w2 * r[1];
      const double az = s.gravity[2];
      double Ux = m * v[0], Uy = m * v[1];   // momentum with which the Coriolis term is evaluated
      if (mode == VelocityTerms::Implicit) {
        const double h = 0.5 * dt;
        const double Px = Ux + h * (f_other[0] + m * ax), Py = Uy + h * (f_other[1] + m * ay);
        const double c = dt * w;
        Ux = inv_v * (Px + c * Py);
        Uy = inv_v * (Py - c * Px);
      }
      return {m * ax + 2 * w * Uy, m * ay - 2 * w * Ux, m * az};
    }
    Vec3 torque(double I, const Vec3& w, const Vec3& t_other) const {
      // I alpha = -I Omega_dot - Omega x (I u)
      if (along_z) {   // written out, Omega = (0, 0, W): Omega x L = (-W L_y, W L_x, 0)
        const double W = s.Omega[2], Wd = s.Omega_dot[2];
        double Lx = I * w[0], Ly = I * w[1];
        if (mode == VelocityTerms::Implicit) {   // solve (c k x: c_w axis_z (-p_y, p_x))
          const double px = Lx + 0.5 * dt * t_other[0], py = Ly + 0.5 * dt * t_other[1];
          const double c = c_w * axis[2];
          Lx = inv_w * (px + c * py);
          Ly = inv_w * (py - c * px);
        }
        return {W * Ly, -W * Lx, -I * Wd};
      }
      if (mode == VelocityTerms::HalfStep) return -1.0 * (I * s.Omega_dot + cross(s.Omega, I * w));
      const Vec3 L = solve(I * w + (0.5 * dt) * (t_other - I * s.Omega_dot), c_w, inv_w);
      return -1.0 * (I * s.Omega_dot + cross(s.Omega, L));
    }
    // solves u + c (k x u) = p for u (k the unit axis): u = (p - c k x p + c^2 (k.p) k) / (1 + c^2)
    Vec3 solve(const Vec3& p, double c, double inv) const {
      return inv * (p - c * cross(axis, p) + (c * c * dot(axis, p)) * axis);
    }
  };
  VerletStep verlet_step(double t, double dt, VelocityTerms mode) const {
    VerletStep v;
    v.s = state(t);
    v.axis = p_.axis;
    v.along_z = p_.axis[0] == 0 && p_.axis[1] == 0;
    v.dt = dt;
    v.mode = mode;
    v.c_v = dt * v.s.omega;
    v.inv_v = 1.0 / (1.0 + v.c_v * v.c_v);
    v.c_w = 0.5 * dt * v.s.omega;
    v.inv_w = 1.0 / (1.0 + v.c_w * v.c_w);
    return v;
  }
  // Per-call forms of the same (the step recomputed each time; for tests and single particles).
  Vec3 verlet_acceleration(double t, const Vec3& r, const Vec3& v, const Vec3& a_other, double dt,
                           VelocityTerms mode) const {
    return verlet_step(t, dt, mode).acceleration(r, v, a_other);
  }
  Vec3 verlet_spin_acceleration(double t, const Vec3& w, const Vec3& alpha_other, double dt,
                                VelocityTerms mode) const {
    return verlet_step(t, dt, mode).spin_acceleration(w, alpha_other);
  }

  // Frame <-> lab. x are absolute frame coordinates (origin + r), x_lab lab coordinates.
  struct Motion {
    Vec3 x, v, w;
  };
  Motion to_lab(const Vec3& x, const Vec3& v, const Vec3& w, double t) const { return to_lab(state(t), x, v, w); }
  Motion from_lab(const Vec3& x_lab, const Vec3& v_lab, const Vec3& w_lab, double t) const;
  Vec3 to_lab_position(const Vec3& x, double t) const { return to_lab_position(state(t), x); }
  // The same at a frame state computed once (a loop over particles at one time)
  Motion to_lab(const FrameState& s, const Vec3& x, const Vec3& v, const Vec3& w) const;
  Vec3 to_lab_position(const FrameState& s, const Vec3& x) const {
    return p_.origin + rotate_cs(x - p_.origin, p_.axis, s.cos_theta, s.sin_theta);
  }
  Vec3 lab_to_frame_vector(const FrameState& s, const Vec3& a) const {   // R(-theta) a
    return rotate_cs(a, p_.axis, s.cos_theta, -s.sin_theta);
  }

  // One line: the motion, axis, origin and gravity.
  std::string describe() const;

 private:
  FrameParams p_;
};

}   // namespace drycoat
