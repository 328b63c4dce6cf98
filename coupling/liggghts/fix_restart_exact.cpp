#include "fix_restart_exact.h"

#include <liggghts/atom.h>
#include <liggghts/comm.h>
#include <liggghts/error.h>
#include <liggghts/fix_property_atom.h>
#include <liggghts/modify.h>
#include <liggghts/output.h>
#include <liggghts/update.h>

#include <cstdio>
#include <string>

#include "per_atom.h"
#include "restart_blob.h"
#include "restart_sync.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
const char *kUsage = "fix ID all restart/exact";
constexpr std::uint32_t kRestartMagic = drycoat_restart::magic("dcRF");
constexpr std::uint32_t kRestartVersion = 1;
constexpr int kRestartValues = 1;   // the step the kept forces are of
}   // namespace

FixRestartExact::FixRestartExact(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  if (narg != 3) error->all(FLERR, (std::string("fix restart/exact: takes no arguments. Usage: ") + kUsage).c_str());
  if (igroup != 0) error->all(FLERR, "fix restart/exact: must be of group all (every particle's force is kept)");
  if (!atom->torque_flag) error->all(FLERR, "fix restart/exact: needs atoms with torque (atom_style sphere)");
  restart_global = 1;
}

void FixRestartExact::post_create() {
  ft_ = drycoat_fix::add_per_atom(lmp, this, "ft", {"0", "0", "0", "0", "0", "0"});
}

void FixRestartExact::pre_delete(bool) {
  drycoat_fix::delete_per_atom(lmp, ft_);
  ft_ = nullptr;
}

int FixRestartExact::setmask() { return END_OF_STEP; }

// A fix defined after this one that adds forces in post_force (and at its setup) would add them
// on top of the ones put back: its setup runs after this one's. (setup_pre_force runs before
// the pair forces, so pre_force fixes do not matter.)
void FixRestartExact::init() {
  drycoat_restart::apply_clock_origin(lmp);   // a continued run's clock as the uninterrupted run's (restart_sync.h)
  const int me = modify->find_fix(id);
  for (int i = me + 1; i < modify->nfix; ++i)
    if (modify->fmask[i] & (POST_FORCE | POST_FORCE_RESPA))
      error->all(FLERR, ("fix restart/exact: fix " + std::string(modify->fix[i]->id) + " (" + modify->fix[i]->style +
                         ") is defined after fix " + id +
                         " and acts on the forces: define fix restart/exact after every fix that does")
                            .c_str());
}

// LIGGGHTS' Verlet::setup computed the forces of this step again and the fixes' setups added
// theirs; this fix's setup is the last of them (init)
void FixRestartExact::setup(int) {
  if (restored_step_ >= 0 && static_cast<double>(update->ntimestep) == restored_step_) {
    double **f = atom->f, **torque = atom->torque, **ft = ft_->array_atom;
    for (int i = 0; i < atom->nlocal; ++i)
      for (int k = 0; k < 3; ++k) f[i][k] = ft[i][k], torque[i][k] = ft[i][3 + k];
    if (comm->me == 0) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "fix restart/exact %s: forces and torques of step %.0f put back as the uninterrupted run had "
                    "them\n",
                    id, restored_step_);
      if (screen) std::fputs(buf, screen);
      if (logfile) std::fputs(buf, logfile);
    }
  }
  restored_step_ = -1;   // once: a later run of the same input starts from its own forces
}

// At a step that writes a restart file (Output::write follows end_of_step) fix contacthistory's
// per-atom partners and histories are brought up to this step's (restart_sync.h: LIGGGHTS
// copies them only at neighbour builds, before the step's forces). contact/events,
// frame/rotating and air/drag make the same copy; this fix makes it for every input, e.g. the
// sector in the lab frame, which has none of them. Once per step, whichever asks first.
// Only the forces of a step that writes a restart file are needed: copied there, not every step.
void FixRestartExact::end_of_step() {
  if (!output->restart_requested(update->ntimestep)) return;
  keep();
  drycoat_restart::sync_pair_history(lmp);
}

void FixRestartExact::keep() {
  double **f = atom->f, **torque = atom->torque, **ft = ft_->array_atom;
  for (int i = 0; i < atom->nlocal; ++i)
    for (int k = 0; k < 3; ++k) ft[i][k] = f[i][k], ft[i][3 + k] = torque[i][k];
  kept_step_ = static_cast<double>(update->ntimestep);
}

void FixRestartExact::write_restart(FILE *fp) {
  drycoat_restart::Writer w(kRestartMagic, kRestartVersion);
  w.add(kept_step_);
  w.write(fp, comm->me == 0);
}

void FixRestartExact::restart(char *buf) {
  const drycoat_restart::Reader r =
      drycoat_restart::read_fix_blob(error, buf, kRestartMagic, kRestartVersion, kRestartValues, style, id);
  restored_step_ = r.values()[0];
}
