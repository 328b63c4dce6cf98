#include "fix_frame_rotating.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/domain.h>
#include <liggghts/error.h>
#include <liggghts/modify.h>
#include <liggghts/update.h>

#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fix_args.h"
#include "restart_blob.h"
#include "restart_sync.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *kUsage =
    "fix ID group frame/rotating omega constant W | omega oscillating THETA0_DEG F_HZ "
    "[origin x y z] [axis 0 0 1|0 0 -1] [gravity g gx gy gz] [time_offset s] [velocities frame|lab] "
    "[coriolis implicit|explicit]";

double number(Error *error, const std::string &key, const char *text) {
  return drycoat_fix::number(error, "frame/rotating", key, text);
}

constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcFR");
constexpr std::uint32_t kRestartVersion = 1;
constexpr int kRestartValues = 3;   // velocities are frame ones; step and LIGGGHTS' time

std::string vec_text(const drycoat::Vec3 &a) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", a[0], a[1], a[2]);
  return buf;
}
}   // namespace

FixFrameRotating::FixFrameRotating(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto fail = [&](const std::string &m) { error->all(FLERR, ("fix frame/rotating: " + m).c_str()); };
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    fail("needs per-particle radius, mass, spin and torque (atom_style granular/sphere)");
  if (narg < 5 || std::strcmp(arg[3], "omega") != 0)
    fail(std::string("expects 'omega constant W' or 'omega "
                     "oscillating THETA0_DEG F_HZ'. Usage: ") +
         kUsage);
  drycoat::FrameParams p;
  int iarg = 4;
  try {
    p.motion = drycoat::parse_frame_motion(arg[iarg++]);
  } catch (const std::exception &e) {
    fail(e.what());
  }
  if (p.motion == drycoat::FrameMotion::Constant) {
    if (iarg + 1 > narg) fail("omega constant needs W (rad/s)");
    p.omega = number(error, "omega constant W", arg[iarg++]);
  } else {
    if (iarg + 2 > narg) fail("omega oscillating needs THETA0_DEG F_HZ");
    p.theta0 = number(error, "omega oscillating THETA0_DEG", arg[iarg++]) * M_PI / 180.0;
    p.freq = number(error, "omega oscillating F_HZ", arg[iarg++]);
    if (!(p.freq > 0)) fail(std::string("omega oscillating F_HZ must be > 0 (Hz), got ") + arg[iarg - 1]);
  }
  const bool two_d = domain->dimension == 2;
  while (iarg < narg) {
    const std::string k = arg[iarg];
    auto need = [&](int n, const char *what) {
      if (iarg + n >= narg) fail("keyword " + k + " needs " + what);
    };
    if (k == "origin") {
      need(3, "x y z");
      for (int d = 0; d < 3; ++d) p.origin[d] = number(error, "origin", arg[iarg + 1 + d]);
      iarg += 4;
    } else if (k == "axis") {
      need(3, "0 0 1 or 0 0 -1");
      drycoat::Vec3 a;
      for (int d = 0; d < 3; ++d) a[d] = number(error, "axis", arg[iarg + 1 + d]);
      if (!(a[0] == 0 && a[1] == 0 && (a[2] == 1 || a[2] == -1)))
        fail("axis " + vec_text(a) +
             ": accepted values are 0 0 1 or 0 0 -1 (only rotation about +z or -z is "
             "supported)");
      p.axis = a;
      iarg += 4;
    } else if (k == "gravity") {
      need(4, "g gx gy gz (m/s2 and a direction)");
      const double g = number(error, "gravity g", arg[iarg + 1]);
      drycoat::Vec3 dir;
      for (int d = 0; d < 3; ++d) dir[d] = number(error, "gravity direction", arg[iarg + 2 + d]);
      if (g < 0)
        fail("gravity g must be >= 0 (m/s2; the direction gives the sign), got " + std::string(arg[iarg + 1]));
      const double n = drycoat::norm(dir);
      if (!(n > 0)) fail("gravity direction " + vec_text(dir) + " must be a non-zero vector");
      if (two_d && dir[2] != 0)
        fail("gravity direction " + vec_text(dir) + ": in 2D (dimension 2) it must lie in the xy plane (gz = 0)");
      for (int d = 0; d < 3; ++d) p.gravity[d] = g / n * dir[d];
      iarg += 5;
    } else if (k == "time_offset") {
      need(1, "a value (s)");
      time_offset_ = number(error, "time_offset", arg[iarg + 1]);
      iarg += 2;
    } else if (k == "velocities") {
      need(1, "frame or lab");
      const std::string v = arg[iarg + 1];
      if (v != "frame" && v != "lab") fail("velocities '" + v + "': accepted values are frame, lab");
      convert_from_lab_ = v == "lab";
      iarg += 2;
    } else if (k == "coriolis") {
      need(1, "implicit or explicit");
      const std::string v = arg[iarg + 1];
      if (v != "implicit" && v != "explicit") fail("coriolis '" + v + "': accepted values are implicit, explicit");
      velocity_terms_ = v == "implicit" ? drycoat::VelocityTerms::Implicit : drycoat::VelocityTerms::HalfStep;
      iarg += 2;
    } else {
      fail("unknown keyword '" + k + "'. Usage: " + kUsage);
    }
  }
  try {
    frame_ = std::make_unique<drycoat::RotatingFrame>(p);
  } catch (const std::exception &e) {
    fail(e.what());
  }
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  time_depend = 1;   // the angle follows the simulation clock: reset_timestep would make it jump
  restart_global = 1;
}

int FixFrameRotating::setmask() { return POST_FORCE | PRE_EXCHANGE; }

double FixFrameRotating::frame_time() const { return update->get_cur_time() + time_offset_; }

void FixFrameRotating::init() {
  if (!update->integrate_style || std::strncmp(update->integrate_style, "verlet", 6) != 0)
    error->all(FLERR, "fix frame/rotating: needs run_style verlet (rRESPA is not supported)");
  // fix nve/sphere integrates the spin with I = 0.4 m r^2 in 3D and 0.5 m r^2 (discs) in 2D
  inertia_factor_ = domain->dimension == 2 ? 0.5 : 0.4;
  for (int i = 0; i < modify->nfix; ++i) {
    Fix *f = modify->fix[i];
    if (f == this) continue;
    if (std::strcmp(f->style, "frame/rotating") == 0)
      error->all(FLERR, (std::string("fix frame/rotating: only one frame may be defined (fixes ") + id + " and " +
                         f->id + ")")
                            .c_str());
    if (std::strcmp(f->style, "gravity") == 0 && comm->me == 0)
      error->warning(FLERR, (std::string("fix frame/rotating: fix ") + f->id +
                             " (gravity) is fixed in the turning frame; a lab-frame gravity belongs in the "
                             "'gravity' keyword of frame/rotating (the two agree only if gravity is along the axis)")
                                .c_str());
    if (f->time_integrate && std::strcmp(f->style, "nve/sphere") != 0 && comm->me == 0)
      error->warning(FLERR, (std::string("fix frame/rotating: fix ") + f->id + " (" + f->style +
                             ") integrates particles; frame/rotating assumes fix nve/sphere (velocity Verlet, "
                             "its moment of inertia)")
                                .c_str());
  }
}

// velocities lab: before the first run's ghosts and forces, turn the lab velocities and
// spins into frame ones (positions are frame coordinates already).
void FixFrameRotating::setup_pre_exchange() {
  if (!convert_from_lab_ || converted_) return;
  const double t = frame_time();
  double **x = atom->x, **v = atom->v, **omega = atom->omega;
  const int *mask = atom->mask;
  double n = 0;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const drycoat::Vec3 xi{x[i][0], x[i][1], x[i][2]};
    const auto m = frame_->from_lab(frame_->to_lab_position(xi, t), {v[i][0], v[i][1], v[i][2]},
                                    {omega[i][0], omega[i][1], omega[i][2]}, t);
    for (int d = 0; d < 3; ++d) {
      v[i][d] = m.v[d];
      omega[i][d] = m.w[d];
    }
    n += 1;
  }
  MPI_Allreduce(&n, &n_converted_, 1, MPI_DOUBLE, MPI_SUM, world);
  converted_ = true;
}

void FixFrameRotating::setup(int) {
  // at setup the velocities are the full-step v(n): the terms are evaluated with them as they are
  add_fictitious(false);
  if (comm->me != 0) return;
  const drycoat::FrameState s = frame_->state(frame_time());
  char buf[1024];
  std::string conversion;
  if (n_converted_ > 0) {   // said once, at the setup that converted
    char c[160];
    std::snprintf(c, sizeof c, "; velocities and spins of %.0f particles converted from the lab frame", n_converted_);
    conversion = c;
    n_converted_ = 0;
  }
  std::snprintf(buf, sizeof buf,
                "fix frame/rotating: %s; t = %.9g s (time_offset %g): theta %.6g rad, Omega %.6g rad/s, "
                "Omega_dot %.6g rad/s2; Coriolis/gyroscopic terms at the %s velocity; I = %.1f m r^2 (%dD)%s\n",
                frame_->describe().c_str(), frame_time(), time_offset_, s.theta, s.omega, s.omega_dot,
                velocity_terms_ == drycoat::VelocityTerms::Implicit ? "end-of-step (implicit)"
                                                                    : "half-step (explicit)",
                inertia_factor_, domain->dimension, conversion.c_str());
  const std::string msg = buf;
  if (screen) fputs(msg.c_str(), screen);
  if (logfile) fputs(msg.c_str(), logfile);
}

void FixFrameRotating::post_force(int) {
  add_fictitious(true);
  drycoat_restart::sync_pair_history(lmp);   // a restart file is written after this step
}

void FixFrameRotating::add_fictitious(bool half_step_velocities) {
  const drycoat::VelocityTerms mode = half_step_velocities ? velocity_terms_ : drycoat::VelocityTerms::HalfStep;
  const auto step = frame_->verlet_step(frame_time(), update->dt, mode);
  const bool two_d = domain->dimension == 2;
  // 2D: the spin is along z like Omega, so Omega x w = 0 and the spin term is -Omega_dot
  const drycoat::Vec3 alpha_2d = drycoat::RotatingFrame::spin_acceleration(step.s, {0, 0, 0});
  const drycoat::Vec3 &o = frame_->origin();
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double m = rmass[i];
    const double I = inertia_factor_ * m * radius[i] * radius[i];
    const drycoat::Vec3 r{x[i][0] - o[0], x[i][1] - o[1], x[i][2] - o[2]};
    drycoat::Vec3 F = step.force(m, r, {v[i][0], v[i][1], v[i][2]}, {f[i][0], f[i][1], f[i][2]});
    drycoat::Vec3 T;
    if (two_d) {   // and only what fix enforce2d keeps: the result is then independent of their order
      F[2] = 0;
      T = drycoat::operator*(I, alpha_2d);
    } else {
      T = step.torque(I, {omega[i][0], omega[i][1], omega[i][2]}, {torque[i][0], torque[i][1], torque[i][2]});
    }
    for (int d = 0; d < 3; ++d) {
      f[i][d] += F[d];
      torque[i][d] += T[d];
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Restart files: the fix's only state is whether the particles' velocities are frame ones
// (converted at the first setup with velocities lab, or given so): a scene continued with
// read_restart has the velocities of the file, which must not be converted again, whatever
// the redefined fix says. The frame's clock is LIGGGHTS' time, which LIGGGHTS does not save
// (after read_restart it starts again at 0): saved here, and set back (restart_sync.h).

void FixFrameRotating::write_restart(FILE *fp) {
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  w.add(converted_ || !convert_from_lab_ ? 1.0 : 0.0);
  w.add(static_cast<double>(update->ntimestep));
  w.add(update->get_cur_time());
  w.write(fp, comm->me == 0);
}

void FixFrameRotating::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  converted_ = r.values()[0] != 0;
  drycoat_restart::restore_clock(lmp, r.values()[1], r.values()[2], id, style);
}

double FixFrameRotating::compute_vector(int n) {
  const double t = frame_time();
  switch (n) {
    case 0: return frame_->theta(t);
    case 1: return frame_->omega(t);
    case 2: return frame_->omega_dot(t);
    default: return 0.0;
  }
}
