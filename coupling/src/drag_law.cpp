#include "drycoat/drag_law.hpp"

#include <cmath>
#include <stdexcept>

namespace drycoat {

double drag_coefficient(double re, const DragLawParams& p) {
  if (!(re > 0)) throw std::invalid_argument("drag_coefficient: Re must be > 0");
  return cd_times_re(re, p) / re;
}

double cd_times_re(double re, const DragLawParams& p) {
  if (re < 0) throw std::invalid_argument("cd_times_re: Re must be >= 0");
  if (p.kind == DragLawKind::SchillerNaumann) {
    if (re < 1000.0) return 24.0 * (1.0 + 0.15 * std::pow(re, 0.687));
    return 0.44 * re;
  }
  if (re < p.re_stokes) return 24.0;
  if (re < p.re_newton) return p.c_intermediate * std::pow(re, 1.0 - p.exp_intermediate);
  return newton_cd(p) * re;
}

double newton_cd(const DragLawParams& p) {
  return std::isnan(p.cd_newton) ? p.c_intermediate * std::pow(p.re_newton, -p.exp_intermediate) : p.cd_newton;
}

double reynolds(double slip_speed, double d, const Gas& g) { return g.rho * slip_speed * d / g.mu; }

Vec3 drag_force(const Vec3& u, const Vec3& v, double d, const Gas& g, const DragLawParams& p) {
  const Vec3 w = u - v;
  const double ws = norm(w);
  if (ws == 0.0) return {0, 0, 0};
  const double re = reynolds(ws, d, g);
  const double area = M_PI * d * d / 4.0;
  return (0.5 * drag_coefficient(re, p) * g.rho * area * ws) * w;
}

double drag_per_slip(double re, double d, const Gas& g, const DragLawParams& p) {
  return 3.0 * M_PI / 24.0 * g.mu * d * cd_times_re(re, p);
}

double relaxation_time(double mass, double d, double slip_speed, const Gas& g, const DragLawParams& p) {
  // 1/2 C_D rho A w = 3 pi mu d (C_D Re / 24)
  return mass / drag_per_slip(reynolds(slip_speed, d, g), d, g, p);
}

DragLawKind parse_drag_law(const std::string& name) {
  if (name == "piecewise") return DragLawKind::Piecewise;
  if (name == "schiller-naumann") return DragLawKind::SchillerNaumann;
  throw std::invalid_argument("law '" + name + "': accepted values are piecewise, schiller-naumann");
}

void validate(const DragLawParams& p) {
  if (!(p.re_stokes > 0 && p.re_stokes < p.re_newton))
    throw std::invalid_argument("re_stokes must be > 0 and below re_newton");
  if (!std::isnan(p.cd_newton) && !(p.cd_newton > 0 && p.cd_newton < 10))
    throw std::invalid_argument("cd_newton must lie in (0, 10)");
  if (!(p.c_intermediate > 0)) throw std::invalid_argument("c_intermediate must be > 0");
  if (!(p.exp_intermediate > 0 && p.exp_intermediate < 1))
    throw std::invalid_argument("exp_intermediate must lie in (0, 1)");
}

void validate(const Gas& g) {
  if (!(g.rho > 0 && g.rho < 1e4)) throw std::invalid_argument("rho_g must lie in (0, 1e4) kg/m3");
  if (!(g.mu > 0 && g.mu < 1.0)) throw std::invalid_argument("mu_g must lie in (0, 1) Pa s");
}

}   // namespace drycoat
