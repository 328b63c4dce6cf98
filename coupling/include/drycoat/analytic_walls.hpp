// drycoat: exact walls of the DEM scenes -- coaxial cylinders parallel to z (contact from
// inside or outside) and planes, each optionally turning about the z axis through the origin
// (a surface velocity: the geometry stays put) -- and the particle-wall contact laws LIGGGHTS
// 3.8.0's wall/gran applies to them, without facets. Header-only: the fix wall/analytic
// (coupling/liggghts/fix_wall_analytic.cpp) calls it for every particle and step.
// Documentation and sources: coupling/liggghts/fix_wall_analytic.md.
//
// Geometry. A particle of radius r at x touches a wall when its overlap delta > 0:
//   cylinder, inside  (particles within |p| < R, p = (x - cx, y - cy)): delta = |p| + r - R,
//                      normal en = -p/|p| (from the wall towards the particle centre)
//   cylinder, outside (particles beyond |p| > R): delta = R + r - |p|, en = p/|p|
//   plane through P, unit normal n towards the particles:  delta = r - n.(x - P), en = n
// The distance from the centre to the wall surface is r - delta; the contact point
// c = x - (r - delta) en moves at Omega z x c when the wall turns at Omega.
//
// Contact laws (LIGGGHTS 3.8.0 src/normal_model_edinburgh_stiffness.h, fixKc branch with no
// adhesion, overlapExponent 1, restitution 1: no viscous term; src/normal_model_hooke_stiffness.h
// with absolute damping; src/tangential_model_history.h without tangential damping;
// src/surface_model_default.h for the relative velocity; PHYSICS.md section 4):
//   Walton-Braun: delta_max = max(delta_max, delta); F = k2 (delta - delta_max) + k1 delta_max,
//     limited to k1 delta (loading); F <= 0: F = 0 and delta_max = k2/(k2 - k1) delta (the
//     unloading line through the present overlap).
//   spring-dashpot: F = kn delta - gamma_n v_n (v_n = (v - v_wall).en < 0 approaching).
//   tangential: the relative velocity at the contact v_t,rel = v_t - c_r (w x en), c_r = r - delta/2;
//     shear += v_t,rel dt (not at a run's setup), its normal part removed; F_t = -k_t shear,
//     |F_t| <= mu |F_n| (beyond: scaled to it, and the shear with it); torque (-c_r en) x F_t.
#pragma once
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace drycoat {

enum class WallShape { CylinderInside, CylinderOutside, Plane };

struct AnalyticWall {
  WallShape shape = WallShape::Plane;
  double cx = 0, cy = 0, R = 0;   // cylinder: axis through (cx, cy), parallel to z; radius
  double p[3] = {0, 0, 0};        // plane: a point
  double n[3] = {0, 0, 1};        // plane: unit normal towards the particles
  double omega = 0;               // the surface turns at omega (rad/s) about the z axis through the origin
  bool rotates = false;           // and the geometry with it (rigid rotation: angle omega t)
  int type = 0;                   // the wall's atom type (its contact properties)
  double friction = -1;           // < 0: the type pair's coefficientFriction
  bool z_invariant() const { return shape != WallShape::Plane || n[2] == 0.0; }
  // this wall turned by the angle theta about the z axis through the origin
  AnalyticWall turned(double theta) const {
    AnalyticWall w = *this;
    const double c = std::cos(theta), s = std::sin(theta);
    w.cx = c * cx - s * cy;
    w.cy = s * cx + c * cy;
    w.p[0] = c * p[0] - s * p[1];
    w.p[1] = s * p[0] + c * p[1];
    w.n[0] = c * n[0] - s * n[1];
    w.n[1] = s * n[0] + c * n[1];
    return w;
  }
};

struct WallTouch {
  double delta = 0;           // overlap (> 0: contact)
  double en[3] = {0, 0, 0};   // unit normal from the wall towards the particle centre
};

// The overlap of a sphere (centre x, radius r) with wall w; en set when it touches.
inline bool touch(const AnalyticWall &w, const double *x, double r, WallTouch &t) {
  if (w.shape == WallShape::Plane) {
    const double dist = w.n[0] * (x[0] - w.p[0]) + w.n[1] * (x[1] - w.p[1]) + w.n[2] * (x[2] - w.p[2]);
    t.delta = r - dist;
    if (!(t.delta > 0)) return false;
    t.en[0] = w.n[0];
    t.en[1] = w.n[1];
    t.en[2] = w.n[2];
    return true;
  }
  const double px = x[0] - w.cx, py = x[1] - w.cy;
  const double s2 = px * px + py * py;
  if (w.shape == WallShape::CylinderOutside) {
    const double reach = w.R + r;
    if (s2 >= reach * reach) return false;
    const double s = std::sqrt(s2);
    if (!(s > 0)) throw std::runtime_error("a particle centre lies on the axis of an outside-contact cylinder");
    t.delta = reach - s;
    t.en[0] = px / s;
    t.en[1] = py / s;
  } else {
    const double inner = w.R - r;   // touching beyond this distance from the axis
    if (inner > 0 && s2 <= inner * inner) return false;
    const double s = std::sqrt(s2);
    t.delta = s + r - w.R;
    if (!(t.delta > 0)) return false;
    if (!(s > 0)) throw std::runtime_error("a particle centre lies on the axis of an inside-contact cylinder");
    t.en[0] = -px / s;
    t.en[1] = -py / s;
  }
  t.en[2] = 0;
  return true;
}

// The signed distance from the point (x, y) to a z-invariant wall's surface: > 0 on the
// particles' side, < 0 in the solid
inline double signed_distance_xy(const AnalyticWall &w, double x, double y) {
  if (w.shape == WallShape::Plane) return w.n[0] * (x - w.p[0]) + w.n[1] * (y - w.p[1]);
  const double s = std::hypot(x - w.cx, y - w.cy);
  return w.shape == WallShape::CylinderOutside ? s - w.R : w.R - s;
}

// The walls a particle of radius <= rmax anywhere in a square cell of the xy plane can touch:
// a uniform grid over [x0, x1] x [y0, y1]; a point outside it gets every wall. Walls that are
// not z-invariant are in every cell. Only the walls with rotates == turning are listed: a grid
// of the still walls, or one of the rigidly turning walls at their t = 0 places (looked up at
// the particle's position turned back by the walls' angle).
class WallGrid {
 public:
  void build(const std::vector<AnalyticWall> &walls, double x0, double y0, double x1, double y1, double rmax,
             double cell, bool turning = false) {
    walls_ = static_cast<int>(walls.size());
    x0_ = x0;
    y0_ = y0;
    h_ = cell;
    inv_h_ = 1.0 / cell;
    nx_ = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)));
    ny_ = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)));
    rmax_ = rmax;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    list_.clear();
    all_.clear();
    for (int k = 0; k < walls_; ++k)
      if (walls[k].rotates == turning) all_.push_back(k);
    const double half_diag = 0.5 * std::sqrt(2.0) * cell;
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        const double xc = x0 + (i + 0.5) * cell, yc = y0 + (j + 0.5) * cell;
        for (int k = 0; k < walls_; ++k) {
          const AnalyticWall &w = walls[k];
          // a particle centre in the cell is within half_diag of the cell's centre, and the
          // signed distance changes no faster than the distance: the particle can touch the
          // wall only if the cell centre is within rmax + half_diag of the surface on the
          // particles' side, or in the solid (a particle pushed into it still feels the wall)
          if (w.rotates != turning) continue;
          if (!w.z_invariant() || signed_distance_xy(w, xc, yc) <= rmax + half_diag) list_.push_back(k);
        }
        start_[static_cast<size_t>(j) * nx_ + i + 1] = static_cast<int>(list_.size());
      }
  }
  double rmax() const { return rmax_; }
  // the candidate walls of the point (x, y): count, and the first index into indices()
  inline int candidates(double x, double y, const int *&first) const {
    const double fx = (x - x0_) * inv_h_, fy = (y - y0_) * inv_h_;
    if (!(fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_)) {
      first = all_.data();
      return static_cast<int>(all_.size());
    }
    const size_t c = static_cast<size_t>(static_cast<int>(fy)) * nx_ + static_cast<int>(fx);
    first = list_.data() + start_[c];
    return start_[c + 1] - start_[c];
  }
  double mean_candidates() const { return list_.empty() ? 0.0 : double(list_.size()) / (double(nx_) * ny_); }
  int cells() const { return nx_ * ny_; }

 private:
  int walls_ = 0, nx_ = 0, ny_ = 0;
  double x0_ = 0, y0_ = 0, h_ = 1, inv_h_ = 1, rmax_ = 0;
  std::vector<int> start_, list_, all_;
};

// The contact law's coefficients for one particle type and one wall
struct WallLaw {
  bool walton_braun = true;
  double k1 = 0;        // walton-braun: loading stiffness; spring-dashpot: kn (N/m)
  double k2 = 0;        // walton-braun: unloading stiffness (N/m)
  double kt = 0;        // tangential stiffness (N/m)
  double gamma_n = 0;   // spring-dashpot: normal damping (kg/s)
  double mu = 0;        // Coulomb friction
};

// One contact's history: Walton-Braun's largest overlap, the tangential shear displacement
struct WallContactState {
  double delta_max = 0;
  double shear[3] = {0, 0, 0};
};

// The force and torque on a particle (velocity v, spin w, radius r) in contact t with a wall
// whose surface moves at vwall at the contact; history st updated (shear only if update_shear)
inline void wall_force(const WallLaw &law, const WallTouch &t, const double *v, const double *w, const double *vwall,
                       double r, double dt, bool update_shear, WallContactState &st, double *F, double *T,
                       double *Fn_out = nullptr) {
  const double *en = t.en;
  const double delta = t.delta;
  const double vr[3] = {v[0] - vwall[0], v[1] - vwall[1], v[2] - vwall[2]};
  const double vn = vr[0] * en[0] + vr[1] * en[1] + vr[2] * en[2];
  double Fn;
  if (law.walton_braun) {
    if (delta > st.delta_max) st.delta_max = delta;
    const double k1d = law.k1 * delta;
    const double f = law.k2 * (delta - st.delta_max) + law.k1 * st.delta_max;
    if (f >= k1d) {
      Fn = k1d;
    } else if (f > 0) {
      Fn = f;
    } else {
      Fn = 0;
      st.delta_max = law.k2 / (law.k2 - law.k1) * delta;
    }
  } else {
    Fn = law.k1 * delta - law.gamma_n * vn;
  }
  // the relative tangential velocity at the contact point
  const double cr = r - 0.5 * delta;
  const double wxn[3] = {w[1] * en[2] - w[2] * en[1], w[2] * en[0] - w[0] * en[2], w[0] * en[1] - w[1] * en[0]};
  const double vt[3] = {vr[0] - vn * en[0] - cr * wxn[0], vr[1] - vn * en[1] - cr * wxn[1],
                        vr[2] - vn * en[2] - cr * wxn[2]};
  double *s = st.shear;
  if (update_shear) {
    s[0] += vt[0] * dt;
    s[1] += vt[1] * dt;
    s[2] += vt[2] * dt;
    const double sn = s[0] * en[0] + s[1] * en[1] + s[2] * en[2];
    s[0] -= sn * en[0];
    s[1] -= sn * en[1];
    s[2] -= sn * en[2];
  }
  double Ft[3] = {-law.kt * s[0], -law.kt * s[1], -law.kt * s[2]};
  const double ft = law.kt * std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  const double fmax = law.mu * std::fabs(Fn);
  if (ft > fmax) {
    if (ft > 0) {
      const double ratio = fmax / ft;
      for (int d = 0; d < 3; ++d) Ft[d] *= ratio;
      if (update_shear)
        for (int d = 0; d < 3; ++d) s[d] = -Ft[d] / law.kt;
    } else {
      Ft[0] = Ft[1] = Ft[2] = 0;
    }
  }
  for (int d = 0; d < 3; ++d) F[d] = Fn * en[d] + Ft[d];
  if (Fn_out) *Fn_out = Fn;
  // torque (-cr en) x Ft
  T[0] = -cr * (en[1] * Ft[2] - en[2] * Ft[1]);
  T[1] = -cr * (en[2] * Ft[0] - en[0] * Ft[2]);
  T[2] = -cr * (en[0] * Ft[1] - en[1] * Ft[0]);
}

}   // namespace drycoat
