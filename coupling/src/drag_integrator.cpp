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
  DragStep s;
  const Vec3 w = u - v;
  const double ws = norm(w);
  s.re = reynolds(ws, d, g);
  // tau = m / (3 pi mu d C_D Re / 24), as relaxation_time(), with Re computed once
  s.tau = mass / (3.0 * M_PI * g.mu * d * cd_times_re(s.re, law) / 24.0);
  s.implicit = mode == DragIntegration::Implicit || (mode == DragIntegration::Auto && dt > 0.5 * s.tau);
  if (ws == 0.0) return s;
  if (s.implicit) {
    s.force = (mass * (-std::expm1(-dt / s.tau)) / dt) * w;
  } else {
    s.force = (mass / s.tau) * w;
  }
  return s;
}

}  // namespace drycoat
