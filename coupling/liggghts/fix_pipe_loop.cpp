#include "fix_pipe_loop.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/domain.h>
#include <liggghts/error.h>
#include <liggghts/neighbor.h>
#include <liggghts/update.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "fix_args.h"
#include "per_atom.h"
#include "restart_blob.h"
#include "restart_sync.h"

using namespace LAMMPS_NS;
using namespace FixConst;
using drycoat_fix::fmt;

namespace {
const char *kUsage =
    "fix ID group pipe/loop exit PX PY PZ NX NY NZ inlet QX QY QZ MX MY MZ radius R rotation R11 R12 R13 R21 R22 R23 "
    "R31 R32 R33 [gap G] [attempts N]";

double number(Error *error, const std::string &key, const char *text) {
  return drycoat_fix::number(error, "pipe/loop", key, text);
}

double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcPL");
constexpr std::uint32_t kRestartVersion = 1;
// passes this step and cumulative, transits, their sum, min, max, shifted places, backward passes, step, time
constexpr int kRestartValues = 10;
}   // namespace

FixPipeLoop::FixPipeLoop(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto fail = [&](const std::string &m) { error->all(FLERR, ("fix pipe/loop: " + m).c_str()); };
  if (comm->nprocs > 1)
    fail("runs on one MPI rank only (this run has " + std::to_string(comm->nprocs) +
         "): a particle is moved from the exit to the inlet, checked against the particles of one rank");
  if (!atom->radius_flag || !atom->omega_flag) fail("needs per-particle radius and spin (atom_style granular/sphere)");
  if (domain->dimension != 3) fail("is for 3D scenes");
  bool have_exit = false, have_inlet = false, have_radius = false, have_rot = false;
  int iarg = 3;
  while (iarg < narg) {
    const std::string k = arg[iarg];
    auto need = [&](int n, const char *what) {
      if (iarg + n >= narg) fail("keyword " + k + " needs " + what + ". Usage: " + kUsage);
    };
    auto vec = [&](std::array<double, 3> &v, int at, const std::string &what) {
      for (int c = 0; c < 3; ++c) v[c] = number(error, k + " " + what, arg[at + c]);
    };
    if (k == "exit" || k == "inlet") {
      need(6, "a point and a normal (6 numbers)");
      vec(k == "exit" ? p_out_ : p_in_, iarg + 1, "point");
      vec(k == "exit" ? n_out_ : n_in_, iarg + 4, "normal");
      (k == "exit" ? have_exit : have_inlet) = true;
      iarg += 7;
    } else if (k == "radius") {
      need(1, "R (the exit disc's radius)");
      radius_ = number(error, "radius", arg[iarg + 1]);
      have_radius = true;
      iarg += 2;
    } else if (k == "rotation") {
      need(9, "9 numbers (row by row)");
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rot_[r][c] = number(error, "rotation", arg[iarg + 1 + 3 * r + c]);
      have_rot = true;
      iarg += 10;
    } else if (k == "gap") {
      need(1, "G (distance, >= 0)");
      gap_ = number(error, "gap", arg[iarg + 1]);
      if (gap_ < 0) fail("gap must be >= 0, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else if (k == "attempts") {
      need(1, "a positive integer");
      const double a = number(error, "attempts", arg[iarg + 1]);
      if (a < 1 || a > 1e6 || a != std::floor(a))
        fail("attempts must be an integer in [1, 1e6], got " + std::string(arg[iarg + 1]));
      attempts_ = static_cast<int>(a);
      iarg += 2;
    } else {
      fail("unknown keyword '" + k + "'. Usage: " + kUsage);
    }
  }
  if (!have_exit) fail(std::string("missing 'exit PX PY PZ NX NY NZ'. Usage: ") + kUsage);
  if (!have_inlet) fail(std::string("missing 'inlet QX QY QZ MX MY MZ'. Usage: ") + kUsage);
  if (!have_radius) fail(std::string("missing 'radius R'. Usage: ") + kUsage);
  if (!have_rot) fail(std::string("missing 'rotation R11 .. R33'. Usage: ") + kUsage);
  if (!(radius_ > 0)) fail("radius must be > 0, got " + fmt(radius_));
  for (auto *n : {&n_out_, &n_in_}) {
    const double l = std::sqrt(dot(n->data(), n->data()));
    if (!(l > 0)) fail("a normal of zero length");
    for (double &c : *n) c /= l;
  }
  // a proper rotation (orthonormal rows, determinant +1, to 1e-9) taking the exit normal to the inlet's
  double worst = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) worst = std::max(worst, std::fabs(dot(rot_[a].data(), rot_[b].data()) - (a == b)));
  const auto &R = rot_;
  const double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
                     R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                     R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
  if (worst > 1e-9 || std::fabs(det - 1) > 1e-9)
    fail("rotation is not a proper rotation (rows orthonormal to " + fmt(worst) + ", determinant " + fmt(det) + ")");
  double rn = 0;
  for (int a = 0; a < 3; ++a) rn = std::max(rn, std::fabs(dot(rot_[a].data(), n_out_.data()) - n_in_[a]));
  if (rn > 1e-9) fail("rotation does not take the exit normal to the inlet normal (off by " + fmt(rn) + ")");

  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 2;
  peratom_freq = 1;
  force_reneighbor = 1;
  next_reneighbor = -1;
  time_depend = 1;   // entry times are on the simulation clock: reset_timestep would break transits
  restart_global = 1;
}

FixPipeLoop::~FixPipeLoop() {
  if (peratom_) atom->delete_callback(id, 0);
}

// the per-atom passes and entry times: a new atom has no pass and no entry; after
// read_restart, those of the file
void FixPipeLoop::post_create() {
  peratom_ = drycoat_fix::add_per_atom(lmp, this, "passes", {"0", "-1"});
  array_atom = peratom_->array_atom;
  drycoat_fix::add_grow_callback(lmp, this);
}

void FixPipeLoop::pre_delete(bool unfixflag) {
  if (unfixflag) drycoat_fix::delete_per_atom(lmp, peratom_);
}

void FixPipeLoop::grow_arrays(int) { array_atom = peratom_->array_atom; }

int FixPipeLoop::setmask() { return POST_INTEGRATE; }

void FixPipeLoop::init() {
  if (neighbor->neigh_once())
    error->all(FLERR, "fix pipe/loop: moves particles and needs neighbour lists rebuilt (not neigh_modify once)");
}

void FixPipeLoop::setup(int) {
  run_n0_ = n_cum_;
  run_first_step_ = update->ntimestep;
  fix_time_ = 0;
  run_start_ = MPI_Wtime();
  n_step_ = 0;
  if (comm->me != 0) return;
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "fix pipe/loop: exit past (%g %g %g) along (%g %g %g) within %g of its axis, to (%g %g %g) along "
                "(%g %g %g); %.0f passes so far\n",
                p_out_[0], p_out_[1], p_out_[2], n_out_[0], n_out_[1], n_out_[2], radius_, p_in_[0], p_in_[1],
                p_in_[2], n_in_[0], n_in_[1], n_in_[2], n_cum_);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

// Before the forces of the step (positions x(n), half-step velocities), as fix exit/zone: a
// moved particle gets its forces at the new place this step, with lists rebuilt for it.
void FixPipeLoop::post_integrate() {
  const double t0 = MPI_Wtime();
  n_step_ = 0;
  double **x = atom->x;
  const int *mask = atom->mask, *tag = atom->tag;
  const int nlocal = atom->nlocal;
  // (tag, local index, forward): moved in tag order. Forward: past the exit disc, within a
  // radius beyond it; backward: back past the inlet disc, within a radius before it.
  std::vector<std::array<int, 3>> movers;
  auto past = [&](const double *xi, const std::array<double, 3> &p, const std::array<double, 3> &n, double sign) {
    const double d[3] = {xi[0] - p[0], xi[1] - p[1], xi[2] - p[2]};
    const double along = sign * dot(d, n.data());
    if (along <= 0 || along > radius_) return false;
    return dot(d, d) - along * along < radius_ * radius_;
  };
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    if (past(x[i], p_out_, n_out_, 1.0)) movers.push_back({tag[i], i, 1});
    else if (past(x[i], p_in_, n_in_, -1.0)) movers.push_back({tag[i], i, 0});
  }
  if (!movers.empty()) {
    std::sort(movers.begin(), movers.end());
    const double t = update->get_cur_time();
    for (const auto &m : movers) move(m[1], t, m[2] == 1);
    n_step_ = static_cast<double>(movers.size());
    next_reneighbor = update->ntimestep;
  }
  fix_time_ += MPI_Wtime() - t0;
}

// forward: x' = Q + Rot (x - P), v' = Rot v, w' = Rot w, a place overlapping a particle moved on
// along +M (into the pipe); backward: the inverse, x' = P + Rot^T (x - Q), moved on along -N.
void FixPipeLoop::move(int i, double t, bool forward) {
  double **x = atom->x, **v = atom->v, **omega = atom->omega;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  auto turn = [&](const double *a, double *out) {
    for (int r = 0; r < 3; ++r)
      out[r] = forward ? dot(rot_[r].data(), a) : rot_[0][r] * a[0] + rot_[1][r] * a[1] + rot_[2][r] * a[2];
  };
  const std::array<double, 3> &from = forward ? p_out_ : p_in_, &to = forward ? p_in_ : p_out_;
  double into[3];   // into the pipe at the new place
  for (int c = 0; c < 3; ++c) into[c] = forward ? n_in_[c] : -n_out_[c];
  const double d[3] = {x[i][0] - from[0], x[i][1] - from[1], x[i][2] - from[2]};
  double p[3], w[3];
  turn(d, p);
  for (int c = 0; c < 3; ++c) p[c] += to[c];
  const double r = radius[i], g = gap_ < 0 ? 0.01 * r : gap_;
  bool moved_on = false;
  for (int a = 0; a <= attempts_; ++a) {
    double on = 0;   // how far into the pipe the place must go to clear the particle it overlaps most
    for (int j = 0; j < nlocal; ++j) {
      if (j == i) continue;
      const double e[3] = {p[0] - x[j][0], p[1] - x[j][1], p[2] - x[j][2]};
      const double s = r + radius[j] + g, e2 = dot(e, e);
      if (e2 >= s * s) continue;
      // smallest b >= 0 with |e + b u| >= s: b = -e.u + sqrt((e.u)^2 - e^2 + s^2)
      const double eu = dot(e, into);
      on = std::max(on, -eu + std::sqrt(std::max(0.0, eu * eu - e2 + s * s)) + 1e-12);
    }
    if (on == 0) break;
    if (a == attempts_)
      error->one(FLERR, ("fix pipe/loop: cannot place particle " + std::to_string(atom->tag[i]) + " at the " +
                         (forward ? "inlet" : "exit") + " without overlap after " + std::to_string(attempts_) +
                         " moves into the pipe (step " + std::to_string(update->ntimestep) + "); lower the load")
                            .c_str());
    for (int c = 0; c < 3; ++c) p[c] += on * into[c];
    moved_on = true;
  }
  for (int c = 0; c < 3; ++c) x[i][c] = p[c];
  turn(v[i], w);
  for (int c = 0; c < 3; ++c) v[i][c] = w[c];
  turn(omega[i], w);
  for (int c = 0; c < 3; ++c) omega[i][c] = w[c];
  if (moved_on) shifted_ += 1;
  double *pa = peratom_->array_atom[i];
  if (!forward) {   // back into the exit: a pass undone, no transit running
    pa[0] -= 1;
    n_cum_ -= 1;
    backward_ += 1;
    pa[1] = -1;
    return;
  }
  pa[0] += 1;
  n_cum_ += 1;
  if (pa[1] >= 0) {   // a whole transit: from the inlet to the exit
    const double tr = t - pa[1];
    transit_min_ = transits_ == 0 ? tr : std::min(transit_min_, tr);
    transit_max_ = transits_ == 0 ? tr : std::max(transit_max_, tr);
    transits_ += 1;
    transit_sum_ += tr;
  }
  pa[1] = t;
}

double FixPipeLoop::compute_vector(int n) {
  switch (n) {
    case 0: return n_step_;
    case 1: return n_cum_;
    case 2: return transits_;
    case 3: return transits_ > 0 ? transit_sum_ / transits_ : 0.0;
    case 4: return shifted_;
    case 5: return backward_;
    default: return 0.0;
  }
}

void FixPipeLoop::post_run() {
  if (comm->me != 0) return;
  const double elapsed = MPI_Wtime() - run_start_;
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "fix pipe/loop summary: %.0f passes in %.0f steps (%.0f since the fix was defined); %.0f whole "
                "transits, mean %.6g s, min %.6g s, max %.6g s; %.0f places moved on off a particle; %.0f back "
                "through the inlet; time in the fix %.4g s of %.4g s\n",
                n_cum_ - run_n0_, static_cast<double>(update->ntimestep - run_first_step_), n_cum_, transits_,
                transits_ > 0 ? transit_sum_ / transits_ : 0.0, transit_min_, transit_max_, shifted_, backward_,
                fix_time_, elapsed);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

// Restart files: the counts and transit sums (global, with the clock: restart_sync.h); each
// particle's passes and entry time are its fix property/atom's (post_create).
void FixPipeLoop::write_restart(FILE *fp) {
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  for (double v : {n_step_, n_cum_, transits_, transit_sum_, transit_min_, transit_max_, shifted_, backward_})
    w.add(v);
  w.add(static_cast<double>(update->ntimestep));
  w.add(update->get_cur_time());
  w.write(fp, comm->me == 0);
}

void FixPipeLoop::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  const std::vector<double> &v = r.values();
  n_step_ = v[0], n_cum_ = v[1], transits_ = v[2], transit_sum_ = v[3], transit_min_ = v[4], transit_max_ = v[5];
  shifted_ = v[6], backward_ = v[7];
  drycoat_restart::restore_clock(lmp, v[8], v[9], id, style);   // entry times are on that clock
}
