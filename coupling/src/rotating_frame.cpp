#include "drycoat/rotating_frame.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace drycoat {

FrameMotion parse_frame_motion(const std::string& name) {
  if (name == "constant") return FrameMotion::Constant;
  if (name == "oscillating") return FrameMotion::Oscillating;
  throw std::invalid_argument("omega '" + name + "': accepted values are constant, oscillating");
}

RotatingFrame::RotatingFrame(const FrameParams& p) : p_(p) {
  const double n = norm(p_.axis);
  if (!(n > 0) || !std::isfinite(n)) throw std::invalid_argument("axis must be a non-zero finite vector");
  p_.axis = (1.0 / n) * p_.axis;
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(p_.origin[d]) || !std::isfinite(p_.gravity[d]))
      throw std::invalid_argument("origin and gravity must be finite");
  if (p_.motion == FrameMotion::Constant) {
    if (!std::isfinite(p_.omega)) throw std::invalid_argument("omega constant W: W must be finite (rad/s)");
  } else {
    if (!std::isfinite(p_.theta0)) throw std::invalid_argument("omega oscillating: THETA0 must be finite");
    if (!(p_.freq > 0) || !std::isfinite(p_.freq))
      throw std::invalid_argument("omega oscillating: F_HZ must be > 0 (Hz)");
  }
}

double RotatingFrame::theta(double t) const {
  if (p_.motion == FrameMotion::Constant) return p_.omega * t;
  return p_.theta0 * std::sin(2 * M_PI * p_.freq * t);
}

double RotatingFrame::omega(double t) const {
  if (p_.motion == FrameMotion::Constant) return p_.omega;
  const double w = 2 * M_PI * p_.freq;
  return p_.theta0 * w * std::cos(w * t);
}

double RotatingFrame::omega_dot(double t) const {
  if (p_.motion == FrameMotion::Constant) return 0.0;
  const double w = 2 * M_PI * p_.freq;
  return -p_.theta0 * w * w * std::sin(w * t);
}

FrameState RotatingFrame::state(double t) const {
  FrameState s;
  s.theta = theta(t);
  s.omega = omega(t);
  s.omega_dot = omega_dot(t);
  s.cos_theta = std::cos(s.theta);
  s.sin_theta = std::sin(s.theta);
  s.Omega = s.omega * p_.axis;
  s.Omega_dot = s.omega_dot * p_.axis;
  s.gravity = rotate_cs(p_.gravity, p_.axis, s.cos_theta, -s.sin_theta);
  return s;
}

RotatingFrame::Motion RotatingFrame::to_lab(const FrameState& s, const Vec3& x, const Vec3& v, const Vec3& w) const {
  const Vec3 r = x - p_.origin;
  const auto R = [&](const Vec3& a) { return rotate_cs(a, p_.axis, s.cos_theta, s.sin_theta); };
  return {p_.origin + R(r), R(v + cross(s.Omega, r)), R(w + s.Omega)};
}

RotatingFrame::Motion RotatingFrame::from_lab(const Vec3& x_lab, const Vec3& v_lab, const Vec3& w_lab,
                                              double t) const {
  const FrameState s = state(t);
  const auto Rinv = [&](const Vec3& a) { return rotate_cs(a, p_.axis, s.cos_theta, -s.sin_theta); };
  const Vec3 r = Rinv(x_lab - p_.origin);
  return {p_.origin + r, Rinv(v_lab) - cross(s.Omega, r), Rinv(w_lab) - s.Omega};
}

std::string RotatingFrame::describe() const {
  char buf[512];
  const Vec3& k = p_.axis;
  const Vec3& o = p_.origin;
  std::string motion;
  if (p_.motion == FrameMotion::Constant) {
    std::snprintf(buf, sizeof buf, "constant rotation, theta = %.6g rad/s * t", p_.omega);
  } else {
    std::snprintf(buf, sizeof buf, "oscillation, theta = %.6g deg * sin(2 pi %.6g Hz t) (period %.6g s)",
                  p_.theta0 * 180.0 / M_PI, p_.freq, 1.0 / p_.freq);
  }
  motion = buf;
  std::snprintf(buf, sizeof buf, " about axis (%g, %g, %g) through (%g, %g, %g)", k[0], k[1], k[2], o[0], o[1], o[2]);
  motion += buf;
  const double g = norm(p_.gravity);
  if (g > 0) {
    std::snprintf(buf, sizeof buf, "; lab gravity %.6g m/s2 along (%.6g, %.6g, %.6g)", g, p_.gravity[0] / g,
                  p_.gravity[1] / g, p_.gravity[2] / g);
    motion += buf;
  } else {
    motion += "; no gravity";
  }
  return motion;
}

}   // namespace drycoat
