// drycoat: time integration of the drag over one DEM step.
//
// With tau the momentum relaxation time at the start of the step, the drag alone gives
// dv/dt = (u - v)/tau. Explicit: F = m (u - v)/tau, unstable once dt > 2 tau (and
// inaccurate well before). Exponential (implicit) update: tau frozen over the step, the
// exact solution of the linear relaxation v(dt) = u + (v - u) exp(-dt/tau); the force
// that gives the same velocity change in one step is
//   F = m (u - v) (1 - exp(-dt/tau)) / dt,
// bounded by m |u - v| / dt for any dt/tau, monotone (no overshoot of u), and equal to
// the explicit force as dt/tau -> 0. It is exact in the Stokes regime and first-order
// in dt where tau depends on the slip speed. Auto selects it when dt > tau / 2.
#pragma once
#include <string>

#include "drycoat/drag_law.hpp"

namespace drycoat {

enum class DragIntegration { Auto, Explicit, Implicit };

DragIntegration parse_integration(const std::string& name);   // auto | explicit | implicit

struct DragStep {
  Vec3 force{0, 0, 0};
  double re = 0;    // particle Reynolds number at the start of the step
  double tau = 0;   // relaxation time (s)
  bool implicit = false;
};

// Force to apply over a step dt to a particle (mass m, diameter d, velocity v) in gas
// velocity u.
DragStep drag_step(const Vec3& u, const Vec3& v, double mass, double d, double dt, const Gas& g,
                   const DragLawParams& law, DragIntegration mode);

}   // namespace drycoat
