#include "fix_wall_analytic.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/domain.h>
#include <liggghts/error.h>
#include <liggghts/fix_property_atom.h>
#include <liggghts/fix_property_global.h>
#include <liggghts/force.h>
#include <liggghts/modify.h>
#include <liggghts/update.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fix_args.h"
#include "per_atom.h"
#include "restart_blob.h"
#include "restart_sync.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *kUsage =
    "fix ID group wall/analytic model walton-braun|hooke [type T] [omega W|rotate W] [friction MU] [slots N] "
    "[cell H] WALL ...; WALL: zcylinder R CX CY inside|outside [type T] [omega W|rotate W] [friction MU] | plane "
    "PX PY PZ NX NY NZ [type T] [omega W|rotate W] [friction MU]";
constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcWA");
constexpr std::uint32_t kRestartVersion = 1;
constexpr int kRestartValues = 2;   // step and LIGGGHTS' time (the turning walls' angle)
// per atom: the number of walls in contact, then per slot the wall's number + 1 (0: free),
// then per slot delta_max and the shear displacement (x y z)
constexpr int kSlotValues = 5;
constexpr int kSampleValues = 7;   // per atom, this step: normal force xyz, tangential force xyz, overlap
}   // namespace

FixWallAnalytic::FixWallAnalytic(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto fail = [&](const std::string &m) {
    error->all(FLERR, ("fix wall/analytic: " + m + ". Usage: " + kUsage).c_str());
  };
  auto num = [&](const std::string &key, int i) {
    if (i >= narg) fail("keyword " + key + " needs a value");
    return drycoat_fix::number(error, "wall/analytic", key, arg[i]);
  };
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    fail("needs per-particle radius, mass, spin and torque (atom_style granular/sphere)");
  if (narg < 5 || std::strcmp(arg[3], "model") != 0) fail("expects 'model walton-braun' or 'model hooke' first");
  const std::string model = arg[4];
  if (model != "walton-braun" && model != "hooke")
    fail("model '" + model + "': accepted values are walton-braun, hooke");
  walton_braun_ = model == "walton-braun";
  // what the walls that follow start from: type, omega / rotate and friction given before them
  drycoat::AnalyticWall defaults;
  defaults.type = -1;
  int iarg = 5;
  while (iarg < narg) {
    const std::string k = arg[iarg];
    drycoat::AnalyticWall *w = walls_.empty() ? nullptr : &walls_.back();
    if (k == "zcylinder") {
      if (iarg + 4 >= narg) fail("zcylinder needs R CX CY inside|outside");
      drycoat::AnalyticWall c = defaults;
      c.R = num("zcylinder R", iarg + 1);
      c.cx = num("zcylinder CX", iarg + 2);
      c.cy = num("zcylinder CY", iarg + 3);
      const std::string side = arg[iarg + 4];
      if (side != "inside" && side != "outside")
        fail("zcylinder side '" + side + "': accepted values are inside (particles within R), outside");
      if (!(c.R > 0)) fail("zcylinder R must be > 0 (m), got " + std::string(arg[iarg + 1]));
      c.shape = side == "inside" ? drycoat::WallShape::CylinderInside : drycoat::WallShape::CylinderOutside;
      walls_.push_back(c);
      iarg += 5;
    } else if (k == "plane") {
      if (iarg + 6 >= narg) fail("plane needs PX PY PZ NX NY NZ");
      drycoat::AnalyticWall pl = defaults;
      pl.shape = drycoat::WallShape::Plane;
      for (int d = 0; d < 3; ++d) pl.p[d] = num("plane point", iarg + 1 + d);
      double n2 = 0;
      for (int d = 0; d < 3; ++d) {
        pl.n[d] = num("plane normal", iarg + 4 + d);
        n2 += pl.n[d] * pl.n[d];
      }
      if (!(n2 > 0)) fail("plane normal must be a non-zero vector");
      for (int d = 0; d < 3; ++d) pl.n[d] /= std::sqrt(n2);
      walls_.push_back(pl);
      iarg += 7;
    } else if (k == "type") {
      const long long t = drycoat_fix::integer(error, "wall/analytic", "type", iarg + 1 < narg ? arg[iarg + 1] : "");
      if (t < 1 || t > atom->ntypes)
        fail("type must be an atom type 1.." + std::to_string(atom->ntypes) + ", got " + arg[iarg + 1]);
      (w ? w->type : defaults.type) = static_cast<int>(t);
      iarg += 2;
    } else if (k == "omega" || k == "rotate") {   // the surface turns; with rotate the geometry too
      (w ? w->omega : defaults.omega) = num(k, iarg + 1);
      (w ? w->rotates : defaults.rotates) = k == "rotate";
      iarg += 2;
    } else if (k == "friction") {
      const double mu = num("friction", iarg + 1);
      if (mu < 0) fail("friction must be >= 0, got " + std::string(arg[iarg + 1]));
      (w ? w->friction : defaults.friction) = mu;
      iarg += 2;
    } else if (k == "slots" && !w) {
      slots_ = static_cast<int>(
          drycoat_fix::integer(error, "wall/analytic", "slots", iarg + 1 < narg ? arg[iarg + 1] : ""));
      if (slots_ < 1 || slots_ > 8) fail("slots must be 1..8, got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else if (k == "cell" && !w) {
      cell_ = num("cell", iarg + 1);
      if (!(cell_ > 0)) fail("cell must be > 0 (m), got " + std::string(arg[iarg + 1]));
      iarg += 2;
    } else {
      fail("unknown keyword '" + k + "'" +
           (w && (k == "slots" || k == "cell") ? " (slots and cell come before the walls)" : ""));
    }
  }
  if (walls_.empty()) fail("no wall given");
  for (size_t k = 0; k < walls_.size(); ++k)
    if (walls_[k].type < 1) fail("wall " + std::to_string(k + 1) + " has no type: give 'type T' before or after it");
  for (size_t k = 0; k < walls_.size(); ++k)
    if (walls_[k].rotates && walls_[k].omega != 0) moving_.push_back(static_cast<int>(k));
    else walls_[k].rotates = false;   // rotate 0: a still wall
  now_ = walls_;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = kSampleValues;
  peratom_freq = 1;
  time_depend = 1;      // the turning walls' angle follows the simulation clock
  restart_global = 1;   // which the restart files keep for it
}

int FixWallAnalytic::setmask() { return POST_FORCE; }

// The contact histories (restart yes: they travel with the atoms and into restart files) and the
// wall force of the step under the ID fix contact/events reads (wall/gran's store_force name)
void FixWallAnalytic::post_create() {
  history_ = drycoat_fix::add_per_atom(lmp, this, "contacts",
                                       std::vector<const char *>(1 + static_cast<size_t>(slots_) * kSlotValues, "0"));
  const std::string fid = std::string("force_") + id;
  std::vector<const char *> a = {fid.c_str(), "all", "property/atom", fid.c_str(), "vector", "no", "no", "no", "0",
                                 "0",         "0"};
  force_ = modify->add_fix_property_atom(static_cast<int>(a.size()), const_cast<char **>(a.data()), style);
  force_->set_internal();
  // this step's contact, for dumps (the fix's per-atom output): normal and tangential force,
  // largest overlap. Written again at every step, and kept in restart files: the setup of a
  // run continued from one computes the restart step's forces from the full-step velocities
  // (fix_restart_exact.md), and the dump frame of that step, which the continued run writes
  // again, keeps the values the uninterrupted run had (setup)
  const std::string sid = std::string(id) + "_sample";
  std::vector<const char *> b = {sid.c_str(), "all", "property/atom", sid.c_str(), "vector", "yes", "no", "no"};
  for (int k = 0; k < kSampleValues; ++k) b.push_back("0");
  sample_ = modify->add_fix_property_atom(static_cast<int>(b.size()), const_cast<char **>(b.data()), style);
  sample_->set_internal();
  sample_restored_ = recent_restart && modify->fix_restart_in_progress() && modify->have_restart_data(sample_);
  array_atom = sample_->array_atom;
  drycoat_fix::add_grow_callback(lmp, this);
}

void FixWallAnalytic::grow_arrays(int) { array_atom = sample_->array_atom; }

void FixWallAnalytic::pre_delete(bool unfixflag) {
  if (!unfixflag) return;
  drycoat_fix::delete_per_atom(lmp, history_);
  drycoat_fix::delete_per_atom(lmp, force_);
  drycoat_fix::delete_per_atom(lmp, sample_);
}

namespace {
double pair_value(LAMMPS *lmp, const char *name, int i, int j, int ntypes, const char *style) {
  Fix *f = lmp->modify->find_fix_property(name, "property/global", "peratomtypepair", ntypes, ntypes, style);
  return static_cast<FixPropertyGlobal *>(f)->compute_array(i - 1, j - 1);
}
// whether a fix property/global holds the per-type-pair value `name` (its variable name, not
// its fix ID: drycoat's inputs call them c_kc, c_e, ...)
bool has_property(LAMMPS *lmp, const char *name, const char *style, int ntypes) {
  return lmp->modify->find_fix_property(name, "property/global", "peratomtypepair", ntypes, ntypes, style, false) !=
         nullptr;
}
}   // namespace

// The laws from the same fix property/global values the pair style and wall/gran read
void FixWallAnalytic::read_laws() {
  ntypes_ = atom->ntypes;
  laws_.assign(walls_.size() * (ntypes_ + 1), drycoat::WallLaw());
  const double nktv2p = force->nktv2p;
  for (size_t k = 0; k < walls_.size(); ++k) {
    const int jt = walls_[k].type;
    for (int it = 1; it <= ntypes_; ++it) {
      drycoat::WallLaw &L = laws_[k * (ntypes_ + 1) + it];
      L.walton_braun = walton_braun_;
      L.mu = walls_[k].friction >= 0 ? walls_[k].friction
                                     : pair_value(lmp, "coefficientFriction", it, jt, ntypes_, style);
      if (walton_braun_) {
        L.k1 = pair_value(lmp, "LoadingStiffness", it, jt, ntypes_, style) / nktv2p;
        L.k2 = L.k1 * pair_value(lmp, "UnloadingStiffness", it, jt, ntypes_, style);
        L.kt = L.k1;
        if (!(L.k2 > L.k1))
          error->all(FLERR, "fix wall/analytic: model walton-braun needs UnloadingStiffness > 1 (k2 = k1/e^2 > k1)");
        // what the mapping of contacts.py sets and this fix does not model
        if (has_property(lmp, "coefficientAdhesionStiffness", style, ntypes_) &&
            pair_value(lmp, "coefficientAdhesionStiffness", it, jt, ntypes_, style) != 0)
          error->all(FLERR, "fix wall/analytic: model walton-braun has no adhesion (coefficientAdhesionStiffness 0)");
        if (has_property(lmp, "pullOffForce", style, ntypes_) &&
            pair_value(lmp, "pullOffForce", it, jt, ntypes_, style) != 0)
          error->all(FLERR, "fix wall/analytic: model walton-braun has no pull-off force (pullOffForce 0)");
        Fix *dex = modify->find_fix_property("overlapExponent", "property/global", "scalar", 0, 0, style, false);
        if (dex && static_cast<FixPropertyGlobal *>(dex)->compute_scalar() != 1)
          error->all(FLERR, "fix wall/analytic: model walton-braun is linear (overlapExponent 1)");
        if (has_property(lmp, "coefficientRestitution", style, ntypes_) &&
            pair_value(lmp, "coefficientRestitution", it, jt, ntypes_, style) != 1)
          error->all(FLERR,
                     "fix wall/analytic: model walton-braun has no viscous damping (coefficientRestitution 1; "
                     "e = sqrt(k1/k2) lives in UnloadingStiffness)");
      } else {
        L.k1 = pair_value(lmp, "kn", it, jt, ntypes_, style) / nktv2p;
        L.kt = pair_value(lmp, "kt", it, jt, ntypes_, style) / nktv2p;
        L.gamma_n = pair_value(lmp, "gamman_abs", it, jt, ntypes_, style);
      }
    }
  }
}

void FixWallAnalytic::init() { read_laws(); }

// The grid: cells of the xy box listing the walls a particle of the largest radius can touch
void FixWallAnalytic::build_grid() {
  double rmax_local = 0, rmax = 0;
  for (int i = 0; i < atom->nlocal; ++i) rmax_local = std::max(rmax_local, atom->radius[i]);
  MPI_Allreduce(&rmax_local, &rmax, 1, MPI_DOUBLE, MPI_MAX, world);
  const double *lo = domain->boxlo, *hi = domain->boxhi;
  const double span = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  // the cell hardly matters (1000 light particles, the reduced chamber: 0.6, 2 and 4 mm
  // within the scatter of the runs); fewer cells stay in cache
  const double h = cell_ > 0 ? cell_ : std::max(4.0 * rmax, span / 100.0);
  // a margin of one cell: a particle pushed a little past the box edge still finds its walls
  grid_.build(walls_, lo[0] - h, lo[1] - h, hi[0] + h, hi[1] + h, rmax, h);
  // the rigidly turning walls, if they turn together: their own grid at t = 0, over the
  // square that holds the box turned by any angle
  turning_grid_ = !moving_.empty();
  for (int k : moving_)
    if (walls_[k].omega != walls_[moving_[0]].omega) turning_grid_ = false;
  if (turning_grid_) {
    double reach = 0;
    for (double cx : {lo[0], hi[0]})
      for (double cy : {lo[1], hi[1]}) reach = std::max(reach, std::hypot(cx, cy));
    turning_.build(walls_, -reach - h, -reach - h, reach + h, reach + h, rmax, h, true);
  }
}

void FixWallAnalytic::setup(int) {
  build_grid();
  worst_run_ = 0;
  fix_time_ = 0;
  run_start_ = MPI_Wtime();
  run_first_step_ = update->ntimestep;
  // continued from a restart file of this step: the sample keeps the uninterrupted run's values
  const bool keep_sample = sample_restored_ && static_cast<double>(update->ntimestep) == restored_step_;
  sample_restored_ = false;
  std::vector<double> kept;
  if (keep_sample)
    for (int i = 0; i < atom->nlocal; ++i)
      kept.insert(kept.end(), sample_->array_atom[i], sample_->array_atom[i] + kSampleValues);
  compute(false);   // as wall/gran at a run's setup: forces, no shear increment
  if (keep_sample)
    for (int i = 0; i < atom->nlocal; ++i)
      std::copy(kept.begin() + static_cast<long>(i) * kSampleValues,
                kept.begin() + static_cast<long>(i + 1) * kSampleValues, sample_->array_atom[i]);
  if (comm->me != 0) return;
  int ncyl = 0, nplane = 0, nturn = 0;
  for (const auto &w : walls_) {
    (w.shape == drycoat::WallShape::Plane ? nplane : ncyl)++;
    if (w.omega != 0 && !w.rotates) ++nturn;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "fix wall/analytic: model %s, %d cylinders and %d planes (%d with a turning surface, %d turning "
                "rigidly%s); grid of %d cells, %.3g walls per cell on average, for radii up "
                "to %g m; %d contact slots per particle\n",
                walton_braun_ ? "walton-braun" : "hooke", ncyl, nplane, nturn, static_cast<int>(moving_.size()),
                moving_.empty() ? "" : (turning_grid_ ? ": their own turning grid" : ": tried for every particle"),
                grid_.cells(), grid_.mean_candidates(), grid_.rmax(), slots_);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

void FixWallAnalytic::post_force(int) {
  const double t0 = MPI_Wtime();
  compute(true);
  fix_time_ += MPI_Wtime() - t0;
}

void FixWallAnalytic::compute(bool update_shear) {
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius;
  const int *mask = atom->mask, *type = atom->type;
  const int nlocal = atom->nlocal;
  double **hist = history_->array_atom;
  double **fw = force_->array_atom;
  double **sample = sample_->array_atom;
  const double dt = update->dt;
  const int nt1 = ntypes_ + 1;
  const double rgrid = grid_.rmax();
  const int nwalls = static_cast<int>(walls_.size());
  int contacts = 0;
  double worst = 0;
  const int N = slots_;
  // the walls whose geometry turns: where they are at this step (angle omega t)
  const double t_now = update->get_cur_time();
  for (int k : moving_) now_[k] = walls_[k].turned(walls_[k].omega * t_now);
  const int nmoving = static_cast<int>(moving_.size());
  const double back = nmoving ? -walls_[moving_[0]].omega * t_now : 0.0;   // turns back to t = 0
  const double back_c = std::cos(back), back_s = std::sin(back);
  std::vector<int> &cand_all = scratch_;
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    double *h = hist[i];   // [walls in contact, N wall tags, N x (delta_max, shear xyz)]
    const double r = radius[i];
    const int *cand;
    int nc = grid_.candidates(x[i][0], x[i][1], cand);
    if (r > rgrid) {   // a particle larger than the grid was made for: every wall
      nc = nwalls;
      cand = nullptr;
    } else if (nmoving > 0) {   // the cell's still walls and the turning ones near
      cand_all.assign(cand, cand + nc);
      if (turning_grid_) {   // the particle's place at t = 0 in the turning walls' grid
        const double *xi = x[i];
        const int *tc;
        const int ntc = turning_.candidates(back_c * xi[0] - back_s * xi[1], back_s * xi[0] + back_c * xi[1], tc);
        cand_all.insert(cand_all.end(), tc, tc + ntc);
      } else {
        cand_all.insert(cand_all.end(), moving_.begin(), moving_.end());
      }
      cand = cand_all.data();
      nc = static_cast<int>(cand_all.size());
    }
    // the common case, in free flight: no wall near, none touched at the last step (its
    // force_ is zero then: it is written here only)
    if (nc == 0 && h[0] == 0) continue;
    double *fwi = fw[i], *smp = sample[i];
    fwi[0] = fwi[1] = fwi[2] = 0;
    for (int e = 0; e < kSampleValues; ++e) smp[e] = 0;
    double *tags = h + 1, *state = h + 1 + N;
    // the walls touched now, first: the slots of walls no longer touched are freed before a new
    // contact takes one (a particle leaving one wall as it meets another in the same step)
    hits_.clear();
    for (int c = 0; c < nc; ++c) {
      const int k = cand ? cand[c] : c;
      drycoat::WallTouch t;
      bool hit = false;
      try {
        hit = drycoat::touch(now_[k], x[i], r, t);
      } catch (const std::exception &e) {
        error->one(FLERR, (std::string("fix wall/analytic: ") + e.what()).c_str());
      }
      if (hit) hits_.push_back({k, t});
    }
    // the walls no longer touched: their history ends (as wall/gran's, zeroed out of contact)
    for (int q = 0; q < N; ++q) {
      if (tags[q] == 0) continue;
      bool still = false;
      for (const Hit &hit : hits_) still = still || tags[q] == hit.wall + 1;
      if (still) continue;
      tags[q] = 0;
      double *sl = state + 4 * q;
      sl[0] = sl[1] = sl[2] = sl[3] = 0;
    }
    for (const Hit &hit : hits_) {
      const int k = hit.wall;
      const drycoat::WallTouch &t = hit.touch;
      // this wall's slot: the one holding it, else a free one
      int s = -1, free_slot = -1;
      for (int q = 0; q < N; ++q) {
        if (tags[q] == k + 1) {
          s = q;
          break;
        }
        if (tags[q] == 0 && free_slot < 0) free_slot = q;
      }
      if (s < 0) {
        if (free_slot < 0)
          error->one(FLERR, ("fix wall/analytic: a particle touches more than " + std::to_string(N) +
                             " walls at once; raise 'slots' (up to 8)")
                                .c_str());
        s = free_slot;
        tags[s] = k + 1;
        double *sl = state + 4 * s;
        sl[0] = sl[1] = sl[2] = sl[3] = 0;
      }
      double *sl = state + 4 * s;
      drycoat::WallContactState st;
      st.delta_max = sl[0];
      st.shear[0] = sl[1];
      st.shear[1] = sl[2];
      st.shear[2] = sl[3];
      const drycoat::AnalyticWall &w = now_[k];
      double vwall[3] = {0, 0, 0};
      if (w.omega != 0) {   // the surface at the contact point c = x - (r - delta) en
        const double lever = r - t.delta;
        const double cx = x[i][0] - lever * t.en[0], cy = x[i][1] - lever * t.en[1];
        vwall[0] = -w.omega * cy;
        vwall[1] = w.omega * cx;
      }
      double F[3], T[3], Fn = 0;
      drycoat::wall_force(laws_[k * nt1 + type[i]], t, v[i], omega[i], vwall, r, dt, update_shear, st, F, T, &Fn);
      for (int d = 0; d < 3; ++d) {
        smp[d] += Fn * t.en[d];
        smp[3 + d] += F[d] - Fn * t.en[d];
      }
      smp[6] = std::max(smp[6], t.delta);
      sl[0] = st.delta_max;
      sl[1] = st.shear[0];
      sl[2] = st.shear[1];
      sl[3] = st.shear[2];
      for (int d = 0; d < 3; ++d) {
        f[i][d] += F[d];
        torque[i][d] += T[d];
        fwi[d] += F[d];
      }
      ++contacts;
      worst = std::max(worst, t.delta / r);
    }
    const int in_contact = static_cast<int>(hits_.size());
    h[0] = in_contact;
  }
  contacts_ = contacts;
  worst_now_ = worst;
  worst_run_ = std::max(worst_run_, worst);
  reduced_step_ = -1;
}

bool FixWallAnalytic::touches(const double *x, double r, double t) const {
  drycoat::WallTouch touch;
  for (const drycoat::AnalyticWall &w : walls_) {
    try {
      if (drycoat::touch(w.rotates ? w.turned(w.omega * t) : w, x, r, touch)) return true;
    } catch (const std::exception &) {
      return true;   // on a cylinder's axis: inside it
    }
  }
  return false;
}

double FixWallAnalytic::compute_vector(int n) {
  if (reduced_step_ != update->ntimestep) {
    const double in[1] = {contacts_};
    MPI_Allreduce(in, reduced_, 1, MPI_DOUBLE, MPI_SUM, world);
    const double mx[2] = {worst_now_, worst_run_};
    MPI_Allreduce(mx, reduced_ + 1, 2, MPI_DOUBLE, MPI_MAX, world);
    reduced_step_ = update->ntimestep;
  }
  return n >= 0 && n < 3 ? reduced_[n] : 0.0;
}

void FixWallAnalytic::post_run() {
  double mx[2] = {fix_time_, worst_run_}, out[2];
  MPI_Allreduce(mx, out, 2, MPI_DOUBLE, MPI_MAX, world);
  if (comm->me != 0) return;
  const double elapsed = MPI_Wtime() - run_start_;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "fix wall/analytic summary: %.0f steps; largest overlap %.4g of the radius; time in the fix %.4g s "
                "of %.4g s (%.3g %%, slowest rank)\n",
                static_cast<double>(update->ntimestep - run_first_step_), out[1], out[0], elapsed,
                elapsed > 0 ? 100.0 * out[0] / elapsed : 0.0);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

// ---------------------------------------------------------------------------------------------
// Restart files: the walls' angle is omega t on LIGGGHTS' clock, which its restart files do not
// keep (restart_sync.h): saved here, and set back at the same step.

void FixWallAnalytic::write_restart(FILE *fp) {
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  w.add(static_cast<double>(update->ntimestep));
  w.add(update->get_cur_time());
  w.write(fp, comm->me == 0);
}

void FixWallAnalytic::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  drycoat_restart::restore_clock(lmp, r.values()[0], r.values()[1], id, style);
  restored_step_ = r.values()[0];
}
