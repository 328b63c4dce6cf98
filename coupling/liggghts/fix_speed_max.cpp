#include "fix_speed_max.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/error.h>
#include <liggghts/update.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fix_args.h"
#include "restart_blob.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *kUsage = "fix ID group speed/max [limit V] [omega W [rmax R]]";
constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcSM");
constexpr std::uint32_t kRestartVersion = 1;
constexpr int kRestartValues =
    8;   // vmax, its id, its step, particle-steps above, the first step above, limit, omega, rmax
}   // namespace

FixSpeedMax::FixSpeedMax(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto fail = [&](const std::string &m) { error->all(FLERR, ("fix speed/max: " + m + ". Usage: " + kUsage).c_str()); };
  int iarg = 3;
  while (iarg < narg) {
    const std::string k = arg[iarg];
    if (k == "limit") {
      if (iarg + 1 >= narg) fail("keyword limit needs V (a speed, m/s, > 0)");
      limit_ = drycoat_fix::number(error, "speed/max", "limit", arg[iarg + 1]);
      if (!(limit_ > 0)) fail("limit must be > 0, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else if (k == "omega") {
      if (iarg + 1 >= narg) fail("keyword omega needs W (rad/s about +z)");
      omega_ = drycoat_fix::number(error, "speed/max", "omega", arg[iarg + 1]);
      iarg += 2;
    } else if (k == "rmax") {
      if (iarg + 1 >= narg) fail("keyword rmax needs R (the turning walls' largest distance from the z axis, > 0)");
      rmax_ = drycoat_fix::number(error, "speed/max", "rmax", arg[iarg + 1]);
      if (!(rmax_ > 0)) fail("rmax must be > 0, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else {
      fail("unknown keyword '" + k + "'");
    }
  }
  if (rmax_ > 0 && omega_ == 0) fail("rmax is for the walls turning at omega: give omega W too");
  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
}

int FixSpeedMax::setmask() { return END_OF_STEP; }

void FixSpeedMax::setup(int) { look(); }

void FixSpeedMax::end_of_step() { look(); }

// |v| of every particle of the group at this step (this rank's; reduced when asked)
void FixSpeedMax::look() {
  if (update->ntimestep == looked_) return;
  looked_ = update->ntimestep;
  double **v = atom->v, **x = atom->x;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double worst2 = 0;
  int worst = -1, n_above = 0;
  const double lim2 = limit_ > 0 ? limit_ * limit_ : -1;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    double s2 = v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2];
    if (omega_ != 0 && (rmax_ < 0 || x[i][0] * x[i][0] + x[i][1] * x[i][1] <= rmax_ * rmax_)) {
      // relative to a wall turning at omega about z, where there is one: v - omega z x r
      const double ux = v[i][0] + omega_ * x[i][1], uy = v[i][1] - omega_ * x[i][0];
      s2 = std::max(s2, ux * ux + uy * uy + v[i][2] * v[i][2]);
    }
    if (!(s2 <= HUGE_VAL)) s2 = HUGE_VAL;   // a NaN velocity: reported as infinitely fast, not skipped
    if (s2 > worst2 || worst < 0) worst2 = s2, worst = i;
    if (lim2 > 0 && s2 > lim2) ++n_above;
  }
  const double step = static_cast<double>(update->ntimestep);
  v_last_ = std::sqrt(worst2);
  if (worst >= 0 && v_last_ > vmax_)
    vmax_ = v_last_, vmax_id_ = static_cast<double>(atom->tag[worst]), vmax_step_ = step;
  if (n_above) {
    above_ += n_above;
    if (first_above_ < 0) first_above_ = step;
  }
}

// the global values: the fastest particle (MAXLOC over the ranks), the sums, the first step
void FixSpeedMax::reduce(double out[6]) {
  struct {
    double v;
    int rank;
  } mine{vmax_, comm->me}, best{};
  MPI_Allreduce(&mine, &best, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  double idstep[2] = {vmax_id_, vmax_step_};
  MPI_Bcast(idstep, 2, MPI_DOUBLE, best.rank, world);
  double last = 0, tot = 0;
  MPI_Allreduce(&v_last_, &last, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&above_, &tot, 1, MPI_DOUBLE, MPI_SUM, world);
  double first = first_above_ < 0 ? 1e300 : first_above_, gfirst = 0;
  MPI_Allreduce(&first, &gfirst, 1, MPI_DOUBLE, MPI_MIN, world);
  out[0] = best.v, out[1] = idstep[0], out[2] = idstep[1], out[3] = last;
  out[4] = tot, out[5] = gfirst >= 1e300 ? -1 : gfirst;
}

double FixSpeedMax::compute_vector(int n) {
  double out[6];
  reduce(out);
  return out[n];
}

void FixSpeedMax::post_run() {
  double out[6];
  reduce(out);
  if (comm->me != 0) return;
  char buf[512];
  int k = std::snprintf(buf, sizeof buf, "fix speed/max %s: fastest particle %.0f at %.6g m/s, step %.0f", id, out[1],
                        out[0], out[2]);
  if (omega_ != 0 && k < static_cast<int>(sizeof buf))
    k += std::snprintf(buf + k, sizeof buf - k, " (relative to walls at rest or turning at %g rad/s%s)", omega_,
                       rmax_ > 0 ? (" within " + drycoat_fix::fmt(rmax_) + " m of the axis").c_str() : "");
  if (limit_ > 0)
    std::snprintf(buf + k, sizeof buf - k, "; %.0f particle-steps faster than %g m/s (the first at step %.0f)", out[4],
                  limit_, out[5]);
  std::string line = std::string(buf) + "\n";
  if (screen) std::fputs(line.c_str(), screen);
  if (logfile) std::fputs(line.c_str(), logfile);
}

// Restart files: the fastest particle so far and the counts (held by rank 0 when read back)
void FixSpeedMax::write_restart(FILE *fp) {
  double out[6];
  reduce(out);
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  for (double x : {out[0], out[1], out[2], out[4], out[5], limit_, omega_, rmax_}) w.add(x);
  w.write(fp, comm->me == 0);
}

void FixSpeedMax::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  const std::vector<double> &v = r.values();
  if (v[5] != limit_ || v[6] != omega_ || v[7] != rmax_)
    error->all(FLERR, ("fix speed/max: fix " + std::string(id) + " was defined with limit " + drycoat_fix::fmt(v[5]) +
                       ", omega " + drycoat_fix::fmt(v[6]) + " and rmax " + drycoat_fix::fmt(v[7]) +
                       " when the restart file was written, now with " + drycoat_fix::fmt(limit_) + ", " +
                       drycoat_fix::fmt(omega_) + " and " + drycoat_fix::fmt(rmax_) +
                       ": its counts would mix two limits; define it as before, or with another ID")
                          .c_str());
  looked_ = update->ntimestep;   // the restart step was counted before the file was written
  if (comm->me != 0) return;
  vmax_ = v[0], vmax_id_ = v[1], vmax_step_ = v[2], above_ = v[3], first_above_ = v[4];
}
