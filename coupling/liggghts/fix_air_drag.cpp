#include "fix_air_drag.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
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

#include "drycoat/openfoam_case.hpp"
#include "fix_args.h"
#include "fix_frame_rotating.h"
#include "per_atom.h"
#include "restart_blob.h"
#include "restart_sync.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcAD");
constexpr std::uint32_t kRestartVersion = 1;
// particle-steps sampled, outside, implicit; sum of Re; max Re; step and LIGGGHTS' time
constexpr int kRestartValues = 7;

double number(Error *error, const std::string &key, const char *text) {
  return drycoat_fix::number(error, "air/drag", key, text);
}
}   // namespace

FixAirDrag::FixAirDrag(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  const char *usage =
      "fix ID group air/drag field CASE_DIR|uniform ux uy uz|rotation omega x0 y0 [interpolation "
      "nearest|cell|linear] [frame mrf|stationary|sector] [sectors N] [phase deg] [law piecewise|schiller-naumann] "
      "[cd_newton C] [rho_g kg/m3] [mu_g Pa.s] [integration auto|explicit|implicit] [time_offset s] "
      "[outside zero|error] [frame_fix FRAME_FIX_ID] [z_plane Z]";
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "fix air/drag needs per-particle radius and mass (atom_style granular/sphere)");
  if (narg < 5 || std::strcmp(arg[3], "field") != 0) error->all(FLERR, usage);
  int iarg = 4;
  std::string source = arg[iarg++];
  drycoat::Vec3 uni{0, 0, 0};
  double rot_omega = 0, rx = 0, ry = 0;
  if (source == "uniform") {
    if (iarg + 3 > narg) error->all(FLERR, "fix air/drag: field uniform needs ux uy uz");
    for (int d = 0; d < 3; ++d) uni[d] = number(error, "field uniform", arg[iarg++]);
  } else if (source == "rotation") {
    if (iarg + 3 > narg) error->all(FLERR, "fix air/drag: field rotation needs omega x0 y0");
    rot_omega = number(error, "field rotation omega", arg[iarg++]);
    rx = number(error, "field rotation x0", arg[iarg++]);
    ry = number(error, "field rotation y0", arg[iarg++]);
  }
  drycoat::Interpolation interp = drycoat::Interpolation::Linear;
  drycoat::FrameOptions frame;
  bool rho_given = false, mu_given = false;
  std::string gas_note;
  try {
    while (iarg < narg) {
      const std::string k = arg[iarg];
      if (iarg + 1 >= narg) error->all(FLERR, ("fix air/drag: keyword " + k + " needs a value").c_str());
      const char *v = arg[iarg + 1];
      if (k == "interpolation") interp = drycoat::parse_interpolation(v);
      else if (k == "frame") frame.mode = drycoat::parse_frame(v);
      else if (k == "sectors") frame.n_sectors = static_cast<int>(number(error, "sectors", v));
      else if (k == "phase") frame.phase = number(error, "phase", v) * M_PI / 180.0;
      else if (k == "law") law_.kind = drycoat::parse_drag_law(v);
      else if (k == "cd_newton") law_.cd_newton = number(error, "cd_newton", v);
      else if (k == "rho_g") gas_.rho = number(error, "rho_g", v), rho_given = true;
      else if (k == "mu_g") gas_.mu = number(error, "mu_g", v), mu_given = true;
      else if (k == "integration") integration_ = drycoat::parse_integration(v);
      else if (k == "time_offset") time_offset_ = number(error, "time_offset", v);
      else if (k == "frame_fix") frame_fix_id_ = v;
      else if (k == "z_plane") z_plane_ = number(error, "z_plane", v), has_z_plane_ = true;
      else if (k == "outside") {
        if (std::strcmp(v, "zero") && std::strcmp(v, "error"))
          error->all(FLERR, "fix air/drag: outside accepts zero or error");
        outside_is_error_ = std::strcmp(v, "error") == 0;
      } else error->all(FLERR, ("fix air/drag: unknown keyword '" + k + "'. Usage: " + usage).c_str());
      iarg += 2;
    }
    drycoat::validate(law_);
    gas_note = rho_given || mu_given ? "given" : "air at 20 C, defaults";
    if (frame.n_sectors < 1 || frame.n_sectors > 360) throw std::invalid_argument("sectors must lie in [1, 360]");
    if (source == "uniform") {
      sampler_ = std::make_unique<drycoat::UniformFlow>(uni);
    } else if (source == "rotation") {
      sampler_ = std::make_unique<drycoat::SolidBodyRotation>(rot_omega, drycoat::Vec3{rx, ry, 0});
    } else {
      auto f = drycoat::read_openfoam_case(source);
      // the air stage owns rho and mu: taken from the case unless given here (a given
      // value overrides and says so; a case without them is refused unless both are given)
      if (!f.has_gas && !(rho_given && mu_given))
        throw std::runtime_error("field " + source +
                                 ": constant/transportProperties has no rho (and nu); "
                                 "give rho_g and mu_g, or use an air field written by drycoat's air stage");
      if (f.has_gas) {
        gas_note = "from the case";
        if (rho_given || mu_given)
          gas_note =
              "given, overriding the case's rho " + std::to_string(f.gas.rho) + ", mu " + std::to_string(f.gas.mu);
        if (!rho_given) gas_.rho = f.gas.rho;
        if (!mu_given) gas_.mu = f.gas.mu;
      }
      sampler_ = std::make_unique<drycoat::MeshFieldSampler>(f.mesh, f.field, f.zone, interp, frame);
    }
    drycoat::validate(gas_);
  } catch (const std::exception &e) {
    error->all(FLERR, (std::string("fix air/drag: ") + e.what()).c_str());
  }
  if (comm->me == 0) {
    const std::string msg = "fix air/drag: " + sampler_->describe() + ", law " +
                            (law_.kind == drycoat::DragLawKind::Piecewise ? "piecewise" : "schiller-naumann") +
                            ", rho_g " + std::to_string(gas_.rho) + ", mu_g " + std::to_string(gas_.mu) + " (" +
                            gas_note + ")\n";
    if (screen) fputs(msg.c_str(), screen);
    if (logfile) fputs(msg.c_str(), logfile);
  }
  vector_flag = 1;
  size_vector = 7;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
}

FixAirDrag::~FixAirDrag() = default;

// the per-particle sampling cache: empty for a new atom; after read_restart, the file's
void FixAirDrag::post_create() { cache_ = drycoat_fix::add_per_atom(lmp, this, "cells", {"-1", "-1", "0"}); }

void FixAirDrag::pre_delete(bool unfixflag) {
  if (unfixflag) drycoat_fix::delete_per_atom(lmp, cache_);
}

int FixAirDrag::setmask() { return POST_FORCE; }

void FixAirDrag::init() {
  frame_fix_ = nullptr;
  if (frame_fix_id_.empty()) return;
  const int i = modify->find_fix(frame_fix_id_.c_str());
  if (i < 0)
    error->all(FLERR, ("fix air/drag: frame_fix " + frame_fix_id_ +
                       " not found (define fix frame/rotating with "
                       "that ID)")
                          .c_str());
  frame_fix_ = dynamic_cast<FixFrameRotating *>(modify->fix[i]);
  if (!frame_fix_ || std::strcmp(modify->fix[i]->style, "frame/rotating") != 0)
    error->all(FLERR, ("fix air/drag: frame_fix " + frame_fix_id_ + " is a " + modify->fix[i]->style +
                       ", not a frame/rotating fix")
                          .c_str());
  // one clock: the field's rotor angle (MRF) and the frame's angle follow the same time
  const double frame_offset = frame_fix_->frame_time() - update->get_cur_time();
  if (std::fabs(frame_offset - time_offset_) > 1e-12 * (1.0 + std::fabs(time_offset_)))
    error->all(FLERR, ("fix air/drag: time_offset " + std::to_string(time_offset_) + " differs from frame_fix " +
                       frame_fix_id_ + "'s time_offset " + std::to_string(frame_offset) +
                       ": give both the same (the field's rotor and the frame must turn on one clock)")
                          .c_str());
}

void FixAirDrag::setup(int vflag) {
  count_setup_ = !setup_counted_;
  setup_counted_ = true;
  post_force(vflag);
  run_start_ = MPI_Wtime();   // the fix's own time is counted from here to post_run()
  fix_time_ = 0;
}

void FixAirDrag::post_force(int) {
  const double wall0 = MPI_Wtime();
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  const double t = update->get_cur_time() + time_offset_;
  n_sampled_ = n_outside_ = n_implicit_ = sum_re_ = max_re_ = 0;
  // in a turning frame (frame_fix): the field is sampled at the lab position x_lab = o + R(theta)(x - o)
  // and the drag computed in the lab, then turned back, F = R(-theta) F_lab (fix_air_drag.md). The
  // velocity here is Verlet's half-step one, v(n+1/2), while x and the clock are at n+1: it is mapped
  // with the frame at n+1/2 (theta(t - dt/2), x - v dt/2), v_lab = R(theta_h)(v + Omega x (x_h - o)),
  // the velocity a lab-frame run would hold (mapping it at n+1 makes the drag first order in dt)
  // The frame's states are computed once per step; at setup the velocities are the full-step
  // v(n), at the clock's time
  const drycoat::RotatingFrame *fr = frame_fix_ ? &frame_fix_->frame() : nullptr;
  const double tf = frame_fix_ ? frame_fix_->frame_time() : 0.0;
  const bool setup = update->setupflag;
  const drycoat::FrameState s_now = fr ? fr->state(tf) : drycoat::FrameState{};
  const drycoat::FrameState s_v = fr && !setup ? fr->state(tf - 0.5 * dt) : s_now;
  const double h = setup ? 0.0 : 0.5 * dt;
  double **cache = cache_->array_atom;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    drycoat::Vec3 xi{x[i][0], x[i][1], x[i][2]};
    drycoat::Vec3 vi{v[i][0], v[i][1], v[i][2]};
    if (fr) {
      vi = fr->to_lab(s_v, drycoat::operator-(xi, drycoat::operator*(h, vi)), vi, {0, 0, 0}).v;
      xi = fr->to_lab_position(s_now, xi);
    }
    if (has_z_plane_) xi[2] = z_plane_;
    drycoat::SampleState state{static_cast<int>(cache[i][0]), static_cast<int>(cache[i][1]), cache[i][2] != 0.0};
    const drycoat::Sample s = sampler_->sample(xi, t, state);
    cache[i][0] = state.lab_tet;
    cache[i][1] = state.rotor_tet;
    cache[i][2] = state.in_zone ? 1.0 : 0.0;
    n_sampled_ += 1;
    if (!s.inside) {
      n_outside_ += 1;   // no field here (inside a blade, outside the mesh): no drag, counted
      continue;
    }
    const auto st = drycoat::drag_step(s.U, vi, rmass[i], 2 * radius[i], dt, gas_, law_, integration_);
    const drycoat::Vec3 F = fr ? fr->lab_to_frame_vector(s_now, st.force) : st.force;
    f[i][0] += F[0];
    f[i][1] += F[1];
    f[i][2] += F[2];
    sum_re_ += st.re;
    if (st.re > max_re_) max_re_ = st.re;
    if (st.implicit) n_implicit_ += 1;
  }
  if (!update->setupflag || count_setup_) {   // each state once: a run continued from a restart
    cum_outside_ += n_outside_;               // file then sums as the uninterrupted one
    cum_sampled_ += n_sampled_;
    cum_implicit_ += n_implicit_;
    cum_re_ += sum_re_;
    if (max_re_ > run_max_re_) run_max_re_ = max_re_;
  }
  drycoat_restart::sync_pair_history(lmp);   // a restart file is written after this step
  fix_time_ += MPI_Wtime() - wall0;
  if (outside_is_error_ && n_outside_ > 0)
    error->one(FLERR, "fix air/drag: a particle lies outside the air field (outside error)");
}

// End-of-run summary in the log: what the statistics vector says, over the steps since the fix
// was defined (continued across read_restart).
void FixAirDrag::post_run() {
  double loc[4] = {cum_sampled_, cum_outside_, cum_implicit_, cum_re_}, glob[4];
  MPI_Allreduce(loc, glob, 4, MPI_DOUBLE, MPI_SUM, world);
  double locmax[2] = {run_max_re_, fix_time_}, globmax[2];
  MPI_Allreduce(locmax, globmax, 2, MPI_DOUBLE, MPI_MAX, world);
  const double mx = globmax[0], elapsed = MPI_Wtime() - run_start_;
  if (comm->me != 0) return;
  const double inside = glob[0] - glob[1];
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "fix air/drag summary: %.0f particle-steps sampled, %.0f outside the field (%.3g %%), "
                "mean Re %.4g, max Re %.4g, implicit drag update for %.3g %% of particle-steps; "
                "time in the fix %.4g s of %.4g s (%.3g %% of the run)\n",
                glob[0], glob[1], glob[0] > 0 ? 100.0 * glob[1] / glob[0] : 0.0, inside > 0 ? glob[3] / inside : 0.0,
                mx, inside > 0 ? 100.0 * glob[2] / inside : 0.0, globmax[1], elapsed,
                elapsed > 0 ? 100.0 * globmax[1] / elapsed : 0.0);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

void FixAirDrag::reduce_stats() {
  if (stats_step_ == update->ntimestep) return;
  double loc[5] = {n_sampled_, n_outside_, n_implicit_, sum_re_, cum_outside_}, glob[5];
  MPI_Allreduce(loc, glob, 5, MPI_DOUBLE, MPI_SUM, world);
  double locmax[2] = {max_re_, fix_time_}, globmax[2];
  MPI_Allreduce(locmax, globmax, 2, MPI_DOUBLE, MPI_MAX, world);
  const double mx = globmax[0];
  const double inside = glob[0] - glob[1];
  stats_[0] = glob[1];                             // particles outside the field, this step
  stats_[1] = inside > 0 ? glob[3] / inside : 0;   // mean Re
  stats_[2] = mx;                                  // max Re
  stats_[3] = inside > 0 ? glob[2] / inside : 0;   // fraction integrated implicitly
  stats_[4] = glob[4];                             // particle-steps outside, cumulative
  stats_[5] = glob[0];                             // particles sampled this step
  stats_[6] = globmax[1];                          // seconds spent in the fix this run (slowest rank)
  stats_step_ = update->ntimestep;
}

double FixAirDrag::compute_vector(int n) {
  reduce_stats();
  return (n >= 0 && n < 7) ? stats_[n] : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Restart files. Global: the cumulative statistics (summed over the ranks, restored on rank
// 0: the totals continue on any number of ranks; the largest Re), the clock (restart_sync.h:
// LIGGGHTS does not save it; the field's rotor angle follows it). Per atom: the sampling
// cache, written and restored by its fix property/atom (post_create). It is only where the
// search for the particle's cell starts, but a point within the locator's tolerance of a face
// is found in the cell the walk reaches first, and in the MRF zone's boundary layer the frame
// tried first (in_zone) decides which field is taken: with the cache the air velocities after
// read_restart are those of the uninterrupted run. The cell numbers refer to the field the fix
// reads; a cache from another mesh is only slower (the locator checks the hint and searches
// globally when it misses).

void FixAirDrag::write_restart(FILE *fp) {
  double loc[4] = {cum_sampled_, cum_outside_, cum_implicit_, cum_re_}, glob[4];
  MPI_Allreduce(loc, glob, 4, MPI_DOUBLE, MPI_SUM, world);
  double mx = 0;
  MPI_Allreduce(&run_max_re_, &mx, 1, MPI_DOUBLE, MPI_MAX, world);
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  for (double g : glob) w.add(g);
  w.add(mx);
  w.add(static_cast<double>(update->ntimestep));
  w.add(update->get_cur_time());
  w.write(fp, comm->me == 0);
}

void FixAirDrag::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  const std::vector<double> &v = r.values();
  const bool me0 = comm->me == 0;
  cum_sampled_ = me0 ? v[0] : 0;
  cum_outside_ = me0 ? v[1] : 0;
  cum_implicit_ = me0 ? v[2] : 0;
  cum_re_ = me0 ? v[3] : 0;
  run_max_re_ = v[4];
  setup_counted_ = true;   // the state of the restart step was counted by the run that wrote it
  drycoat_restart::restore_clock(lmp, v[5], v[6], id, style);   // the rotor angle of an MRF field turns with it
}
