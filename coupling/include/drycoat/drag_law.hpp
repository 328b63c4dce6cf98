// drycoat: drag on a sphere in a gas stream (one-way coupling); thesis section 5.2,
// PHYSICS.md section 3.
//
//   F = 1/2 C_D rho_g (pi d^2 / 4) |u - v| (u - v),   Re = rho_g |u - v| d / mu_g
//
// The projected area pi d^2/4 is used (the thesis says "surface area", which would
// overstate the drag 4x). Two laws:
//   piecewise (thesis 5.2):  C_D = 24/Re (Re < re_stokes = 2),
//                            C_D = 18.5/Re^0.6 (2 <= Re < re_newton = 500),
//                            C_D = cd_newton (Re >= 500). The thesis writes 0.4 there; the
//                            default (cd_newton not set, NaN) is the continuous value
//                            18.5 / 500^0.6 = 0.44442, so C_D has no jump at Re = 500. The
//                            law itself jumps by 1.7 % at Re = 2 (24/2 = 12.0 below,
//                            18.5/2^0.6 = 12.2 above): that step is the thesis', kept.
//   Schiller & Naumann (1933): C_D = 24/Re (1 + 0.15 Re^0.687) (Re < 1000), 0.44 above.
#pragma once
#include <limits>
#include <string>

#include "drycoat/vec3.hpp"

namespace drycoat {

enum class DragLawKind { Piecewise, SchillerNaumann };

struct DragLawParams {
  DragLawKind kind = DragLawKind::Piecewise;
  double re_stokes = 2.0;     // upper end of the Stokes regime
  double re_newton = 500.0;   // start of the Newton regime
  double c_intermediate = 18.5;
  double exp_intermediate = 0.6;
  // NaN: continuous with the intermediate law, c_intermediate re_newton^-exp_intermediate
  double cd_newton = std::numeric_limits<double>::quiet_NaN();
};

// The Newton-regime constant in use: cd_newton if set, else the continuous value.
double newton_cd(const DragLawParams& p);

// Drag coefficient C_D(Re); Re > 0.
double drag_coefficient(double re, const DragLawParams& p);

// C_D * Re, finite as Re -> 0 (24 in the Stokes limit); used for relaxation times.
double cd_times_re(double re, const DragLawParams& p);

struct Gas {
  double rho = 1.2;     // kg/m^3, air at 20 C
  double mu = 1.8e-5;   // Pa s (nu = 1.5e-5 m^2/s times rho)
};

double reynolds(double slip_speed, double d, const Gas& g);

// Drag force on a sphere of diameter d moving with v in gas velocity u.
Vec3 drag_force(const Vec3& u, const Vec3& v, double d, const Gas& g, const DragLawParams& p);

// Drag per unit slip velocity at Reynolds number re: k = 3 pi mu d (C_D Re / 24)
// (= 1/2 C_D rho_g A |u - v|), so that F = k (u - v) and tau = m / k.
double drag_per_slip(double re, double d, const Gas& g, const DragLawParams& p);

// Momentum relaxation time tau = m / (3 pi mu d (C_D Re / 24)) of a sphere of mass m at
// the slip speed w: the drag is m (u - v) / tau. Stokes limit: rho_p d^2 / (18 mu).
double relaxation_time(double mass, double d, double slip_speed, const Gas& g, const DragLawParams& p);

DragLawKind parse_drag_law(const std::string& name);   // "piecewise" | "schiller-naumann"
void validate(const DragLawParams& p);                 // throws std::invalid_argument
void validate(const Gas& g);

}   // namespace drycoat
