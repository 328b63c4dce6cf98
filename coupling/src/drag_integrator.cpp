#include "drycoat/drag_integrator.hpp"

#include <cmath>
#include <stdexcept>

namespace drycoat {

DragIntegration parse_integration(const std::string& name) {
  if (name == "auto") return DragIntegration::Auto;
  if (name == "explicit") return DragIntegration::Explicit;
  if (name == "implicit") return DragIntegration::Implicit;
  throw std::invalid_argument("integration '" + name + "': accepted values are auto, explicit, implicit");
}

DragStep drag_step(const Vec3& u, const Vec3& v, double mass, double d, double dt, const Gas& g,
                   const DragLawParams& law, DragIntegration mode) {
  // F = k w with k = 3 pi mu d (C_D Re / 24) (= 1/2 C_D rho A |w|), tau = m / k.
  // Written without divisions on the explicit path: dt > tau/2  <=>  2 dt k > m.
  DragStep s;
  const Vec3 w = u - v;
  const double ws = norm(w);
  s.re = reynolds(ws, d, g);
  const double k = drag_per_slip(s.re, d, g, law);
  s.tau = mass / k;
  s.implicit = mode == DragIntegration::Implicit || (mode == DragIntegration::Auto && 2.0 * dt * k > mass);
  if (ws == 0.0) return s;
  if (s.implicit) {
    s.force = (mass * (-std::expm1(-dt * k / mass)) / dt) * w;
  } else {
    s.force = k * w;
  }
  return s;
}

}   // namespace drycoat
