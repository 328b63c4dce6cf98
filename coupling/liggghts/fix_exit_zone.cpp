#include "fix_exit_zone.h"

#include "fix_wall_analytic.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/domain.h>
#include <liggghts/error.h>
#include <liggghts/modify.h>
#include <liggghts/neighbor.h>
#include <liggghts/update.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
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
    "fix ID group exit/zone outer R_OUT arc PHI1_DEG PHI2_DEG inner R_IN zrange Z0 Z1 [frame_omega W] [seed N] "
    "[skin S] [gap G] [attempts N] [avoid WALL_ID]";

double number(Error *error, const std::string &key, const char *text) {
  return drycoat_fix::number(error, "exit/zone", key, text);
}

long long integer(Error *error, const std::string &key, const char *text) {
  return drycoat_fix::integer(error, "exit/zone", key, text);
}

constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcEZ");
constexpr std::uint32_t kRestartVersion = 1;
// re-entries this step and cumulative, most attempts, step and LIGGGHTS' time; text: seed, state
constexpr int kRestartValues = 5;

}   // namespace

FixExitZone::FixExitZone(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto fail = [&](const std::string &m) { error->all(FLERR, ("fix exit/zone: " + m).c_str()); };
  if (comm->nprocs > 1)
    fail("runs on one MPI rank only (this run has " + std::to_string(comm->nprocs) +
         "): a re-entry point is checked against the particles of one rank");
  if (!atom->radius_flag || !atom->omega_flag) fail("needs per-particle radius and spin (atom_style granular/sphere)");
  two_d_ = domain->dimension == 2;
  bool have_outer = false, have_arc = false, have_inner = false, have_z = false;
  int iarg = 3;
  while (iarg < narg) {
    const std::string k = arg[iarg];
    auto need = [&](int n, const char *what) {
      if (iarg + n >= narg) fail("keyword " + k + " needs " + what);
    };
    if (k == "outer") {
      need(1, "R_OUT (the casing radius)");
      r_out_ = number(error, "outer R_OUT", arg[iarg + 1]);
      have_outer = true;
      iarg += 2;
    } else if (k == "arc") {
      need(2, "PHI1_DEG PHI2_DEG (lab-frame angles, degrees)");
      phi1_deg_ = number(error, "arc PHI1_DEG", arg[iarg + 1]);
      phi2_deg_ = number(error, "arc PHI2_DEG", arg[iarg + 2]);
      have_arc = true;
      iarg += 3;
    } else if (k == "inner") {
      need(1, "R_IN (the inner cylinder's radius)");
      r_in_ = number(error, "inner R_IN", arg[iarg + 1]);
      have_inner = true;
      iarg += 2;
    } else if (k == "zrange") {
      need(2, "Z0 Z1");
      z0_ = number(error, "zrange Z0", arg[iarg + 1]);
      z1_ = number(error, "zrange Z1", arg[iarg + 2]);
      have_z = true;
      iarg += 3;
    } else if (k == "frame_omega") {
      need(1, "W (rad/s)");
      omega_ = number(error, "frame_omega W", arg[iarg + 1]);
      iarg += 2;
    } else if (k == "seed") {
      need(1, "a positive integer");
      seed_ = integer(error, "seed", arg[iarg + 1]);
      if (seed_ <= 0) fail("seed must be a positive integer, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else if (k == "skin") {
      need(1, "S (distance, >= 0)");
      skin_ = number(error, "skin", arg[iarg + 1]);
      if (skin_ < 0) fail("skin must be >= 0, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else if (k == "gap") {
      need(1, "G (distance, >= 0)");
      gap_ = number(error, "gap", arg[iarg + 1]);
      if (gap_ < 0) fail("gap must be >= 0, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else if (k == "attempts") {
      need(1, "a positive integer");
      const long long a = integer(error, "attempts", arg[iarg + 1]);
      if (a < 1 || a > 100000000) fail("attempts must lie in [1, 1e8], got " + std::string(arg[iarg + 1]));
      attempts_ = static_cast<int>(a);
      iarg += 2;
    } else if (k == "avoid") {
      need(1, "the ID of a fix wall/analytic");
      avoid_id_ = arg[iarg + 1];
      iarg += 2;
    } else {
      fail("unknown keyword '" + k + "'. Usage: " + kUsage);
    }
  }
  if (!have_outer) fail(std::string("missing 'outer R_OUT'. Usage: ") + kUsage);
  if (!have_arc) fail(std::string("missing 'arc PHI1_DEG PHI2_DEG'. Usage: ") + kUsage);
  if (!have_inner) fail(std::string("missing 'inner R_IN'. Usage: ") + kUsage);
  if (!two_d_ && !have_z) fail(std::string("missing 'zrange Z0 Z1' (3D). Usage: ") + kUsage);
  if (two_d_ && have_z) fail("zrange is for 3D scenes; in 2D (dimension 2) the re-entry z is the particle's own");
  if (!(r_in_ > 0)) fail("inner R_IN must be > 0, got " + fmt(r_in_));
  if (!(r_out_ > r_in_)) fail("outer R_OUT (" + fmt(r_out_) + ") must be larger than inner R_IN (" + fmt(r_in_) + ")");
  if (!(phi2_deg_ > phi1_deg_) || phi2_deg_ - phi1_deg_ > 360)
    fail("arc " + fmt(phi1_deg_) + " " + fmt(phi2_deg_) +
         ": needs PHI1 < PHI2 <= PHI1 + 360 (degrees, counter-"
         "clockwise from PHI1 to PHI2)");
  if (!two_d_ && !(z1_ > z0_)) fail("zrange " + fmt(z0_) + " " + fmt(z1_) + ": needs Z0 < Z1");
  rng_.seed(static_cast<std::uint64_t>(seed_));

  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 0;
  peratom_freq = 1;
  force_reneighbor = 1;   // a move is followed by a reneighbouring at the same step
  next_reneighbor = -1;
  time_depend = omega_ != 0;   // the arc follows the simulation clock: reset_timestep would move it
  restart_pbc = 1;
  restart_global = 1;
}

FixExitZone::~FixExitZone() {
  if (count_) atom->delete_callback(id, 0);
}

// the per-atom re-entries: a new atom has none; after read_restart, those of the file
void FixExitZone::post_create() {
  count_ = drycoat_fix::add_per_atom(lmp, this, "reentries", {"0"});
  vector_atom = count_->vector_atom;
  drycoat_fix::add_grow_callback(lmp, this);
}

void FixExitZone::pre_delete(bool unfixflag) {
  if (unfixflag) drycoat_fix::delete_per_atom(lmp, count_);
}

void FixExitZone::grow_arrays(int) { vector_atom = count_->vector_atom; }

int FixExitZone::setmask() { return POST_INTEGRATE; }

void FixExitZone::init() {
  if (comm->nprocs > 1) error->all(FLERR, "fix exit/zone: runs on one MPI rank only");
  if (!avoid_id_.empty()) {
    const int iw = modify->find_fix(avoid_id_.c_str());
    if (iw < 0 || std::strcmp(modify->fix[iw]->style, "wall/analytic") != 0)
      error->all(FLERR, ("fix exit/zone: avoid " + avoid_id_ + ": no fix wall/analytic with this ID" +
                         (iw >= 0 ? std::string(" (it is a ") + modify->fix[iw]->style + ")" : std::string()))
                            .c_str());
    avoid_ = static_cast<FixWallAnalytic *>(modify->fix[iw]);
  }
  if (neighbor->neigh_once())
    error->all(FLERR, "fix exit/zone: moves particles and needs neighbour lists rebuilt (not neigh_modify once)");
  if (comm->me != 0) return;
  // the arc turns with frame_omega; a frame/rotating fix turning otherwise is most likely a mistake
  for (int i = 0; i < modify->nfix; ++i) {
    Fix *f = modify->fix[i];
    if (std::strcmp(f->style, "frame/rotating") != 0) continue;
    const double w = f->compute_vector(1);
    if (std::fabs(w - omega_) > 1e-9 * std::max(1.0, std::fabs(w)))
      error->warning(FLERR, ("fix exit/zone: frame_omega " + fmt(omega_) + " rad/s but fix " + f->id +
                             " (frame/rotating) turns at " + fmt(w) +
                             " rad/s now: the exit arc is placed in the lab with frame_omega")
                                .c_str());
    return;
  }
  if (omega_ != 0)
    error->warning(FLERR, ("fix exit/zone: frame_omega " + fmt(omega_) +
                           " rad/s but no fix frame/rotating is defined (is the scene in a turning frame?)")
                              .c_str());
}

void FixExitZone::setup(int) {
  run_n0_ = n_cum_;
  refused_by_walls_ = 0;
  run_first_step_ = update->ntimestep;
  fix_time_ = 0;
  run_start_ = MPI_Wtime();
  n_step_ = 0;
  if (comm->me != 0) return;
  char buf[1024];
  const std::string gap = gap_ < 0 ? "0.01 r" : fmt(gap_);
  std::snprintf(buf, sizeof buf,
                "fix exit/zone: exit where a particle touches r = %g (centre beyond %g - r - %g) at lab angles "
                "%g..%g deg (%g deg), lab angle = frame angle + %g rad/s * t (t = %.9g s now); re-entry on "
                "r = %g + r + %s, %s, no overlap (gap %s)%s, seed %lld, up to %d attempts; %.0f re-entries so "
                "far\n",
                r_out_, r_out_, skin_, phi1_deg_, phi2_deg_, phi2_deg_ - phi1_deg_, omega_, update->get_cur_time(),
                r_in_, gap.c_str(),
                two_d_ ? "the particle's own z (2D)"
                       : ("z in [" + fmt(z0_) + " + r + " + gap + ", " + fmt(z1_) + " - r - " + gap + "]").c_str(),
                gap.c_str(), avoid_ ? (" nor touching the walls of fix " + avoid_id_).c_str() : "", seed_, attempts_,
                n_cum_);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

double FixExitZone::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

bool FixExitZone::in_arc(double x, double y, double t) const {
  const double span = phi2_deg_ - phi1_deg_;
  if (span >= 360) return true;
  const double phi = std::atan2(y, x) * (180.0 / M_PI) + omega_ * t * (180.0 / M_PI);
  double d = std::fmod(phi - phi1_deg_, 360.0);
  if (d < 0) d += 360.0;
  return d <= span;
}

// Before the forces of the step: positions are x(n), velocities the half step. A particle moved
// here gets its forces at the new place this very step, with lists rebuilt for it (the
// reneighbouring Neighbor::decide() makes when next_reneighbor is this step).
void FixExitZone::post_integrate() {
  const double t0 = MPI_Wtime();
  n_step_ = 0;
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask, *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double t = update->get_cur_time();
  std::vector<std::pair<int, int>> movers;   // (tag, local index): moved in tag order
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double thr = r_out_ - radius[i] - skin_;
    const double rho2 = x[i][0] * x[i][0] + x[i][1] * x[i][1];
    if ((thr <= 0 || rho2 > thr * thr) && in_arc(x[i][0], x[i][1], t)) movers.emplace_back(tag[i], i);
  }
  if (!movers.empty()) {
    std::sort(movers.begin(), movers.end());
    for (size_t m = 0; m < movers.size(); ++m) place(movers[m].second);
    n_step_ = static_cast<double>(movers.size());
    n_cum_ += n_step_;
    next_reneighbor = update->ntimestep;
  }
  fix_time_ += MPI_Wtime() - t0;
}

void FixExitZone::place(int i) {
  double **x = atom->x, **v = atom->v, **omega = atom->omega;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  const double r = radius[i];
  const double g = gap_ < 0 ? 0.01 * r : gap_;
  const double rho = r_in_ + r + g;
  // the particles that could touch a sphere of radius r + g centred at rho (the positions of
  // earlier re-entries of this step are already updated)
  std::vector<int> near;
  for (int j = 0; j < nlocal; ++j) {
    if (j == i) continue;
    const double rj = std::sqrt(x[j][0] * x[j][0] + x[j][1] * x[j][1]);
    if (rj - radius[j] < rho + r + g && rj + radius[j] > rho - r - g) near.push_back(j);
  }
  const double zlo = z0_ + r + g, zhi = z1_ - r - g;
  if (!two_d_ && !(zhi >= zlo))
    error->one(FLERR, ("fix exit/zone: particle " + std::to_string(atom->tag[i]) + " (radius " + fmt(r) +
                       ") does not fit in zrange " + fmt(z0_) + " " + fmt(z1_) + " with gap " + fmt(g))
                          .c_str());
  const bool periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
  for (int a = 1; a <= attempts_; ++a) {
    const double th = 2 * M_PI * uniform();
    const double u = uniform();
    const double p[3] = {rho * std::cos(th), rho * std::sin(th), two_d_ ? x[i][2] : zlo + (zhi - zlo) * u};
    bool free = true;
    for (const int j : near) {
      double d[3] = {p[0] - x[j][0], p[1] - x[j][1], p[2] - x[j][2]};
      if (periodic) domain->minimum_image(d);
      const double s = r + radius[j] + g;
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= s * s) {
        free = false;
        break;
      }
    }
    if (!free) continue;
    // inside or against a wall: a sphere of r + g/2 (one of r + g would touch the inner
    // cylinder itself, on which the point lies at r + g: rounding decides, and refused 9 % of
    // the light particles' points and 42 % of the heavy ones' for no wall)
    if (avoid_ && avoid_->touches(p, r + 0.5 * g, update->get_cur_time())) {
      refused_by_walls_ += 1;
      continue;
    }
    for (int k = 0; k < 3; ++k) x[i][k] = p[k];
    // at rest in the lab: v_frame = v_lab - W e_z x x = (W y, -W x, 0), w_frame = w_lab - W e_z.
    // v here is the half-step velocity v(n-1/2) that nve/sphere's final half kick turns into
    // v(n); the frame forces of a particle at rest in the lab (centrifugal + Coriolis) add up to
    // -W^2 x_perp, so v(n-1/2) = -W e_z x x + (dt/2) W^2 x_perp gives v(n) = -W e_z x x exactly
    // (with frame/rotating's implicit Coriolis term, too); W = 0: v = 0.
    const double h = 0.5 * update->dt * omega_ * omega_;
    v[i][0] = omega_ * p[1] + h * p[0];
    v[i][1] = -omega_ * p[0] + h * p[1];
    v[i][2] = 0;
    omega[i][0] = omega[i][1] = 0;
    omega[i][2] = -omega_;
    count_->vector_atom[i] += 1;
    max_attempts_used_ = std::max(max_attempts_used_, static_cast<double>(a));
    return;
  }
  error->one(FLERR, ("fix exit/zone: cannot place particle " + std::to_string(atom->tag[i]) + " (radius " + fmt(r) +
                     ") on the inner cylinder at step " + std::to_string(update->ntimestep) + " after " +
                     std::to_string(attempts_) + " attempts: " + std::to_string(near.size()) +
                     " particles lie within reach of r = " + fmt(rho) + " (" + fmt(n_cum_) +
                     " re-entries so far); raise attempts, widen zrange or lower the load")
                        .c_str());
}

double FixExitZone::compute_vector(int n) {
  if (n == 0) return n_step_;
  if (n == 1) return n_cum_;
  return 0.0;
}

void FixExitZone::post_run() {
  if (comm->me != 0) return;
  double distinct = 0, most = 0;
  const double *count = count_->vector_atom;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (count[i] > 0) distinct += 1;
    most = std::max(most, count[i]);
  }
  const double elapsed = MPI_Wtime() - run_start_;
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "fix exit/zone summary: %.0f re-entries in %.0f steps (%.0f since the fix was defined), by %.0f "
                "particles, at most %.0f by one; up to %.0f placement attempts for one; time in the fix %.4g s of "
                "%.4g s (%.3g %%)%s\n",
                n_cum_ - run_n0_, static_cast<double>(update->ntimestep - run_first_step_), n_cum_, distinct, most,
                max_attempts_used_, fix_time_, elapsed, elapsed > 0 ? 100.0 * fix_time_ / elapsed : 0.0,
                avoid_ ? ("; " + fmt(refused_by_walls_) + " re-entry points refused for touching a wall of fix " +
                          avoid_id_)
                             .c_str()
                       : "");
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

// ---------------------------------------------------------------------------------------------
// Restart files. Global: the counts, the clock (restart_sync.h), the seed and the generator's
// whole state as the text std::mt19937_64's operator<< writes (its 312 words and position,
// decimal: the standard specifies that text, so it reads back on any platform), so that the
// re-entry points after read_restart are those of the uninterrupted run. (Re-seeding from (seed, step) at every
// step with re-entries would need no restart data, but would change every re-entry point of
// the runs made so far, and a sequence per step rather than one stream.) Per atom: its count,
// written and restored by its fix property/atom (post_create).

void FixExitZone::write_restart(FILE *fp) {
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  w.add(n_step_);
  w.add(n_cum_);
  w.add(max_attempts_used_);
  w.add(static_cast<double>(update->ntimestep));
  w.add(update->get_cur_time());
  std::ostringstream state;
  state << seed_ << ' ' << rng_;
  w.text(state.str());
  w.write(fp, comm->me == 0);
}

void FixExitZone::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  const std::vector<double> &v = r.values();
  n_step_ = v[0];
  n_cum_ = v[1];
  max_attempts_used_ = v[2];
  drycoat_restart::restore_clock(lmp, v[3], v[4], id, style);   // the arc turns with it (frame_omega)
  std::istringstream state(r.text());
  long long seed = 0;
  std::mt19937_64 g;
  state >> seed >> g;
  if (state.fail())
    error->all(FLERR, ("fix exit/zone: the random generator's state of fix " + std::string(id) +
                       " in the restart file does not read")
                          .c_str());
  if (seed != seed_) {   // another seed asked for: its stream from the start, as a fresh fix would
    if (comm->me == 0)
      error->warning(FLERR, ("fix exit/zone: fix " + std::string(id) + " is redefined with seed " +
                             std::to_string(seed_) + ", the restart file's with seed " + std::to_string(seed) +
                             ": the re-entry points follow seed " + std::to_string(seed_) + " from its start")
                                .c_str());
    return;
  }
  rng_ = g;
}
