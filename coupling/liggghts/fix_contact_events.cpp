#include "fix_contact_events.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/error.h>
#include <liggghts/force.h>
#include <liggghts/modify.h>
#include <liggghts/neigh_list.h>
#include <liggghts/pair.h>
#include <liggghts/update.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "per_atom.h"
#include "restart_blob.h"
#include "restart_sync.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *kUsage = "fix ID group contact/events [walls WALL_ID ...] [initial skip|count]";
constexpr int kMaxWalls = 32;   // one bit per wall in the per-atom state
constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcCE");
constexpr std::uint32_t kRestartVersion = 2;
constexpr int kRestartValues = 11;   // the 9 output values, the most partners, primed
}   // namespace

FixContactEvents::FixContactEvents(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto fail = [&](const std::string &m) { error->all(FLERR, ("fix contact/events: " + m).c_str()); };
  if (!atom->radius_flag) fail("needs per-particle radius (atom_style granular/sphere)");
  int iarg = 3;
  bool walls_given = false;
  while (iarg < narg) {
    const std::string k = arg[iarg];
    if (k == "walls") {
      if (walls_given) fail("keyword walls given twice; list all wall fixes after one 'walls'");
      walls_given = true;
      ++iarg;
      while (iarg < narg && std::strcmp(arg[iarg], "initial") != 0 && std::strcmp(arg[iarg], "walls") != 0)
        wall_ids_.emplace_back(arg[iarg++]);
      if (wall_ids_.empty()) fail("keyword walls needs at least one wall/gran fix ID");
    } else if (k == "initial") {
      if (iarg + 1 >= narg) fail("keyword initial needs skip or count");
      const std::string v = arg[iarg + 1];
      if (v != "skip" && v != "count") fail("initial '" + v + "': accepted values are skip, count");
      initial_count_ = v == "count";
      iarg += 2;
    } else {
      fail("unknown keyword '" + k + "'. Usage: " + kUsage);
    }
  }
  if (static_cast<int>(wall_ids_.size()) > kMaxWalls)
    fail("at most " + std::to_string(kMaxWalls) + " wall fixes (got " + std::to_string(wall_ids_.size()) + ")");
  for (size_t a = 0; a < wall_ids_.size(); ++a)
    for (size_t b = 0; b < a; ++b)
      if (wall_ids_[a] == wall_ids_[b]) fail("wall fix " + wall_ids_[a] + " listed twice");
  find_walls(true);

  vector_flag = 1;
  size_vector = kValues;
  global_freq = 1;
  extvector = 0;   // counts, printed as they are (thermo_modify norm does not divide them)
  peratom_flag = 1;
  size_peratom_cols = 3;   // pp events, pw events, contact area of its ended pp contacts (its share)
  peratom_freq = 1;
  nevery = 1;
  restart_global = 1;
}

FixContactEvents::~FixContactEvents() {
  if (state_) atom->delete_callback(id, 0);
}

// The per-atom state: a new atom has no partners and zero counts; after read_restart, the
// file's, with as many partner blocks as its max_partners_ (restart() has run) needed
void FixContactEvents::post_create() {
  state_ = drycoat_fix::add_per_atom(lmp, this, "events", std::vector<const char *>(kStateValues, "0"));
  array_atom = state_->array_atom;
  do add_block();
  while (static_cast<int>(partners_.size()) * kSlots < max_partners_);
  drycoat_fix::add_grow_callback(lmp, this);
}

void FixContactEvents::pre_delete(bool unfixflag) {
  if (!unfixflag) return;
  drycoat_fix::delete_per_atom(lmp, state_);
  for (FixPropertyAtom *p : partners_) drycoat_fix::delete_per_atom(lmp, p);
}

void FixContactEvents::grow_arrays(int) { array_atom = state_->array_atom; }

void FixContactEvents::add_block() {
  FixPropertyAtom *p = drycoat_fix::add_per_atom(lmp, this, "partners" + std::to_string(partners_.size() + 1),
                                                 std::vector<const char *>(2 * kSlots, "0"));
  // a block added during a run holds its atoms' state already: the next run's setup must not
  // set it to the defaults as it does for a fix created since the last run (Modify::setup)
  p->just_created = 0;
  partners_.push_back(p);
}

int FixContactEvents::setmask() { return END_OF_STEP; }

// The walls must be wall/gran fixes with store_force yes: LIGGGHTS (fix_wall_gran.cpp,
// post_create) then adds a fix property/atom with ID force_<wall ID>, a 3-vector per atom that
// the wall zeroes in its post_force and into which it adds the force of each of its contacts.
void FixContactEvents::find_walls(bool constructor) {
  wall_force_fix_.clear();
  for (const std::string &w : wall_ids_) {
    const int iw = modify->find_fix(w.c_str());
    if (iw < 0)
      error->all(FLERR, ("fix contact/events: wall fix '" + w + "' not found" +
                         (constructor ? " (define the wall fixes before contact/events)" : ""))
                            .c_str());
    if (std::strncmp(modify->fix[iw]->style, "wall/gran", 9) != 0 &&
        std::strcmp(modify->fix[iw]->style, "wall/analytic") != 0)
      error->all(FLERR, ("fix contact/events: fix " + w + " is a " + modify->fix[iw]->style +
                         ", not a wall/gran or wall/analytic fix")
                            .c_str());
    const std::string prop = "force_" + w;
    const int ip = modify->find_fix(prop.c_str());
    if (ip < 0 || std::strcmp(modify->fix[ip]->style, "property/atom") != 0 || !modify->fix[ip]->peratom_flag ||
        modify->fix[ip]->size_peratom_cols != 3)
      error->all(FLERR, ("fix contact/events: wall fix " + w +
                         " does not store its per-atom force: add 'store_force yes' to it")
                            .c_str());
    wall_force_fix_.push_back(ip);
  }
}

void FixContactEvents::init() {
  find_walls(false);   // fix indices change when fixes are deleted
  have_pairs_ = force->pair != nullptr;
  if (have_pairs_ && std::strncmp(force->pair_style, "gran", 4) != 0)
    error->all(FLERR, (std::string("fix contact/events: particle-particle contacts need pair_style gran (this "
                                   "scene has pair_style ") +
                       force->pair_style + ")")
                          .c_str());
  if (have_pairs_ && force->newton_pair)
    error->all(FLERR,
               "fix contact/events: needs newton_pair off (as pair gran with tangential history does): "
               "with newton on a pair with a ghost atom is listed once, on one side only");
}

void FixContactEvents::setup(int) {
  // at the first setup the state of the previous step does not exist: the contacts found now
  // become it (they are events only with 'initial count'); later runs continue from the last step
  if (!primed_) {
    count(false);
    primed_ = true;
  }
  reduce();
  std::copy_n(global_, kValues, run0_);
  run_first_step_ = update->ntimestep;
  fix_time_ = 0;
  run_start_ = MPI_Wtime();
  if (comm->me != 0) return;
  std::string walls;
  for (const std::string &w : wall_ids_) walls += (walls.empty() ? "" : " ") + w;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "fix contact/events: particle-particle contacts %s; particle-wall contacts with %s; "
                "now %.0f pp and %.0f pw contacts (initial contacts %s)\n",
                have_pairs_ ? "from pair gran's neighbour list" : "not counted (no pair style)",
                walls.empty() ? "no wall fixes" : ("wall fixes " + walls + " (stored force non-zero)").c_str(),
                global_[6], global_[7], initial_count_ ? "counted as events" : "not events");
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

void FixContactEvents::end_of_step() {
  const double t0 = MPI_Wtime();
  count(true);
  drycoat_restart::sync_pair_history(lmp);   // a restart file is written after this step
  fix_time_ += MPI_Wtime() - t0;
}

// this step's partners of the local atoms, kcap slots each
void FixContactEvents::widen(int kcap) {
  const size_t rows = cur_n_.size();
  std::vector<int> t(rows * kcap, 0);
  std::vector<double> a(rows * kcap, 0.0);
  for (int i = 0; i < atom->nlocal; ++i)
    for (int k = 0; k < cur_n_[i]; ++k) {
      t[static_cast<size_t>(i) * kcap + k] = cur_tag_[static_cast<size_t>(i) * kcap_ + k];
      a[static_cast<size_t>(i) * kcap + k] = cur_area_[static_cast<size_t>(i) * kcap_ + k];
    }
  cur_tag_.swap(t);
  cur_area_.swap(a);
  kcap_ = kcap;
}

// Atom a (local, in the group) touches the atom with tag other_tag now. Each contact is recorded
// on both of its sides; a contact between two group atoms thus counts 1/2 at each.
void FixContactEvents::add_partner(int a, int other_tag, bool other_in_group, double area, double &now,
                                   double &fresh) {
  if (cur_n_[a] == kcap_) widen(2 * kcap_);
  double *st = state_->array_atom[a];
  const int np = static_cast<int>(st[kPartners]);
  const double w = other_in_group ? 0.5 : 1.0;
  bool seen = false;
  double largest = w * area;
  for (int k = 0; k < np; ++k) {
    const double *b = partners_[k / kSlots]->array_atom[a];
    if (b[k % kSlots] == other_tag) {
      seen = true;
      largest = std::max(largest, b[kSlots + k % kSlots]);
      break;
    }
  }
  cur_area_[static_cast<size_t>(a) * kcap_ + cur_n_[a]] = largest;
  cur_tag_[static_cast<size_t>(a) * kcap_ + cur_n_[a]++] = other_tag;
  now += w;
  if (!seen && counting_) {
    fresh += w;
    st[kPpEvents] += 1;
  }
}

void FixContactEvents::count(bool is_step) {
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask, *tag = atom->tag;
  double **x = atom->x;
  const double *radius = atom->radius;
  double **st = state_->array_atom;
  if (cur_n_.size() < static_cast<size_t>(nlocal)) {
    cur_n_.resize(nlocal);
    cur_tag_.resize(static_cast<size_t>(nlocal) * kcap_);
    cur_area_.resize(static_cast<size_t>(nlocal) * kcap_);
  }
  std::fill(cur_n_.begin(), cur_n_.begin() + nlocal, 0);
  double pp_now = 0, pp_new = 0, pw_now = 0, pw_new = 0;
  counting_ = is_step || initial_count_;   // the first setup's contacts are events only with initial count

  NeighList *list = have_pairs_ ? force->pair->list : nullptr;
  if (list) {
    const int inum = list->inum;
    const int *ilist = list->ilist, *numneigh = list->numneigh;
    int **firstneigh = list->firstneigh;
    for (int ii = 0; ii < inum; ++ii) {
      const int i = ilist[ii];
      if (i >= nlocal) continue;
      const bool gi = mask[i] & groupbit;
      const double xi = x[i][0], yi = x[i][1], zi = x[i][2], ri = radius[i];
      const int *jlist = firstneigh[i];
      const int jnum = numneigh[i];
      for (int jj = 0; jj < jnum; ++jj) {
        const int j = jlist[jj] & NEIGHMASK;
        const double dx = xi - x[j][0], dy = yi - x[j][1], dz = zi - x[j][2];
        const double rs = ri + radius[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rs * rs) continue;   // pair gran's contact test
        const bool gj = mask[j] & groupbit;
        if (!gi && !gj) continue;
        if (tag[i] == tag[j]) continue;   // an atom's own periodic image
        // newton off: a pair of two owned atoms is listed once (record both sides); a pair with
        // a ghost is listed by each owner (record the owned side; the other listing does the rest)
        // contact area pi a^2 with a^2 = 2 delta R* (R* = r_i r_j / (r_i + r_j)): the circle
        // where two overlapping spheres meet, for small overlaps; equal spheres: a^2 = delta R,
        // the thesis' a = sqrt(d R) (coating time, PHYSICS.md section 4). Hertz's contact
        // circle would be half of it
        const double area = 2.0 * M_PI * (rs - std::sqrt(r2)) * ri * radius[j] / rs;
        if (gi) add_partner(i, tag[j], gj, area, pp_now, pp_new);
        if (gj && j < nlocal) add_partner(j, tag[i], gi, area, pp_now, pp_new);
      }
    }
  }
  // the partner blocks must hold the most partners of a particle on any rank before they are
  // written (on every rank: the fix list is the same on all)
  int need = 0, all = 0;
  for (int i = 0; i < nlocal; ++i) need = std::max(need, cur_n_[i]);
  MPI_Allreduce(&need, &all, 1, MPI_INT, MPI_MAX, world);
  while (static_cast<int>(partners_.size()) * kSlots < all) add_block();
  // then one pass over the atoms: the walls in contact (a force is "non-zero" if any component
  // has a bit set other than the sign: -0.0 is zero), the pp contacts that ended at this step (a
  // partner of the previous step that is not one now: its largest area is final), the wall
  // events, and this step's partners kept as the previous step's. Values are written only where
  // they change (in a dilute bed most particles touch nothing, step after step)
  const int nwalls = static_cast<int>(wall_force_fix_.size());
  double **wall_f[32];
  for (int k = 0; k < nwalls; ++k) wall_f[k] = modify->fix[wall_force_fix_[k]]->array_atom;
  double ended_area = 0;
  int most = max_partners_;
  for (int i = 0; i < nlocal; ++i) {
    double *sti = st[i];
    if (!(mask[i] & groupbit)) {   // no contact of its own is kept (it may have left the group)
      if (sti[kWalls] != 0) sti[kWalls] = 0;
      if (sti[kPartners] != 0) sti[kPartners] = 0;
      continue;
    }
    const int n_now = cur_n_[i];
    const int np = static_cast<int>(sti[kPartners]);
    most = std::max(most, n_now);
    if (list && counting_ && np > 0) {
      const int *ct = &cur_tag_[static_cast<size_t>(i) * kcap_];
      for (int k = 0; k < np; ++k) {
        const double *b = partners_[k / kSlots]->array_atom[i];
        if (std::find(ct, ct + n_now, static_cast<int>(b[k % kSlots])) != ct + n_now) continue;
        const double a = b[kSlots + k % kSlots];
        ended_area += a;
        sti[kArea] += a;
      }
    }
    if (np != n_now) sti[kPartners] = n_now;
    for (int k = 0; k < n_now; ++k) {
      double *b = partners_[k / kSlots]->array_atom[i];
      b[k % kSlots] = cur_tag_[static_cast<size_t>(i) * kcap_ + k];
      b[kSlots + k % kSlots] = cur_area_[static_cast<size_t>(i) * kcap_ + k];
    }
    if (nwalls == 0) continue;
    std::uint32_t on = 0;
    for (int k = 0; k < nwalls; ++k) {
      std::uint64_t b[3];
      std::memcpy(b, wall_f[k][i], sizeof b);
      if ((b[0] | b[1] | b[2]) & ~(std::uint64_t{1} << 63)) on |= 1u << k;
    }
    const std::uint32_t before = static_cast<std::uint32_t>(sti[kWalls]);
    if (!on && !before) continue;
    const std::uint32_t fresh = counting_ ? on & ~before : 0u;
    if (on != before) sti[kWalls] = on;
    if (!on) continue;
    int n_on = 0, n_new = 0;
    for (int k = 0; k < nwalls; ++k) {
      n_on += (on >> k) & 1u;
      n_new += (fresh >> k) & 1u;
    }
    pw_now += n_on;
    pw_new += n_new;
    sti[kPwEvents] += n_new;
  }
  max_partners_ = most;
  local_[8] += ended_area;
  local_[0] = pp_new;
  local_[1] = pw_new;
  local_[2] += pp_new;
  local_[3] += pw_new;
  if (is_step) {
    local_[4] += pp_now;
    local_[5] += pw_now;
  }
  local_[6] = pp_now;
  local_[7] = pw_now;
  reduced_ = false;
}

// Each rank counts the contacts of the atoms it owns (a contact with an atom of another rank
// counts 1/2 on each, as between two owned atoms): the totals are sums over the ranks.
void FixContactEvents::reduce() {
  if (reduced_) return;
  MPI_Allreduce(local_, global_, kValues, MPI_DOUBLE, MPI_SUM, world);
  reduced_ = true;
}

double FixContactEvents::compute_vector(int n) {
  reduce();
  return n >= 0 && n < kValues ? global_[n] : 0.0;
}

void FixContactEvents::post_run() {
  reduce();
  double ngroup = 0;
  for (int i = 0; i < atom->nlocal; ++i)
    if (atom->mask[i] & groupbit) ngroup += 1;
  double sum_in[1] = {ngroup}, sum_out[1];
  MPI_Allreduce(sum_in, sum_out, 1, MPI_DOUBLE, MPI_SUM, world);
  double max_in[2] = {static_cast<double>(max_partners_), fix_time_}, max_out[2];
  MPI_Allreduce(max_in, max_out, 2, MPI_DOUBLE, MPI_MAX, world);
  if (comm->me != 0) return;
  const double *g = global_;
  const double steps = static_cast<double>(update->ntimestep - run_first_step_);
  const double epp = g[2] - run0_[2], epw = g[3] - run0_[3];
  const double cpp = g[4] - run0_[4], cpw = g[5] - run0_[5];
  const double elapsed = MPI_Wtime() - run_start_;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "fix contact/events summary: %.0f steps, %.0f particles in the group; particle-particle: %.0f "
                "events (%.0f since the fix was defined), %.0f contact-steps (%.0f), %.4g steps per contact; "
                "particle-wall: %.0f events (%.0f), %.0f contact-steps (%.0f), %.4g steps per contact; up to %.0f "
                "partners of one particle; contact area of the ended particle-particle contacts %.6g m2 (%.6g "
                "since the fix was defined); time in the fix %.4g s of %.4g s (%.3g %%, slowest rank)\n",
                steps, sum_out[0], epp, g[2], cpp, g[4], epp > 0 ? cpp / epp : 0.0, epw, g[3], cpw, g[5],
                epw > 0 ? cpw / epw : 0.0, max_out[0], g[8] - run0_[8], g[8], max_out[1], elapsed,
                elapsed > 0 ? 100.0 * max_out[1] / elapsed : 0.0);
  if (screen) fputs(buf, screen);
  if (logfile) fputs(buf, logfile);
}

// ---------------------------------------------------------------------------------------------
// Restart files. Global: the 8 output values summed over the ranks, the most partners of one
// atom, whether the previous-step state exists, and the wall list (the per-atom wall bits
// are positions in it). Restored on rank 0 (the others start from 0): the totals are sums
// over the ranks, so they continue on any number of ranks. Per atom, written and restored by
// its fix property/atom (post_create): its counts, its wall bits and its partners' tags of the
// step the file was written at; with them the first step after read_restart tells a contact
// that goes on from one that begins, as the uninterrupted run does, and the setup does not
// take the contacts found then as the previous step's.

std::string FixContactEvents::wall_list() const {
  std::string w;
  for (const std::string &s : wall_ids_) w += (w.empty() ? "" : " ") + s;
  return w;
}

void FixContactEvents::write_restart(FILE *fp) {
  reduce();   // collective: Modify::write_restart calls this on every rank
  int most = 0;
  MPI_Allreduce(&max_partners_, &most, 1, MPI_INT, MPI_MAX, world);
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  for (double g : global_) w.add(g);
  w.add(most);
  w.add(primed_ ? 1.0 : 0.0);
  w.text(wall_list());
  w.write(fp, comm->me == 0);
}

void FixContactEvents::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  if (r.text() != wall_list())
    error->all(FLERR, ("fix contact/events: fix " + std::string(id) + " is redefined with walls '" + wall_list() +
                       "' but the restart file's fix " + id + " counted walls '" + r.text() +
                       "' (its per-particle wall contacts refer to those): list the same walls in the same order, "
                       "or give the fix another ID to count afresh")
                          .c_str());
  const std::vector<double> &v = r.values();
  for (int k = 0; k < kValues; ++k) {
    local_[k] = comm->me == 0 ? v[k] : 0.0;
    global_[k] = v[k];
  }
  reduced_ = true;
  max_partners_ = static_cast<int>(v[kValues]);
  primed_ = v[kValues + 1] != 0;
}
