// drycoat: minimal 3-vector and rotation about an axis.
#pragma once
#include <array>
#include <cmath>

namespace drycoat {

using Vec3 = std::array<double, 3>;

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// Rotation of v by angle (rad) about the unit axis k (Rodrigues' formula).
// Rodrigues' rotation of v about the unit axis k, by the angle whose cosine and sine are c, s.
inline Vec3 rotate_cs(const Vec3& v, const Vec3& k, double c, double s) {
  return c * v + s * cross(k, v) + (dot(k, v) * (1.0 - c)) * k;
}

inline Vec3 rotate(const Vec3& v, const Vec3& k, double angle) {
  return rotate_cs(v, k, std::cos(angle), std::sin(angle));
}

}   // namespace drycoat
