// drycoat: make LIGGGHTS 3.8.0's periodic restart files carry the pair contact histories of
// the step they are written at.
//
// pair gran keeps the tangential history of each contact in its neighbour list
// (listgranhistory); fix contact/history (ID and style "contacthistory") copies it into its
// per-atom partner arrays -- what pack_restart writes -- only in pre_exchange, i.e. when the
// lists are rebuilt, before that step's forces. LIGGGHTS does force a rebuild at a step that
// writes a restart file (Neighbor::decide asks Output::restart_requested), but the copy is
// made before the step's pair forces update the histories, and WriteRestart::write (the path
// of `restart N file`, unlike the write_restart command) does not copy again. So every
// restart file holds the histories of the step before, and none of the contacts that began
// at its step: a run continued from it gets other tangential forces at once (the undamped
// bed of tests/python/test_fix_restart.py: spins of the spheres in contact off by 1.1 rad/s
// of ~200 after one step).
//
// sync_pair_history(): called by our fixes after the step's pair forces (post_force,
// end_of_step) at a step whose restart file is about to be written, it makes the copy
// WriteRestart::write leaves out, as the write_restart command does
// (setup_pre_exchange -> pre_exchange). The run itself is not changed: the per-atom arrays
// are rebuilt from the (unchanged) list at the next rebuild anyway.
#pragma once
#include <liggghts/fix.h>
#include <liggghts/lammps.h>
#include <liggghts/modify.h>
#include <liggghts/output.h>
#include <liggghts/update.h>

#include <cstring>

namespace drycoat_restart {

inline void sync_pair_history(LAMMPS_NS::LAMMPS *lmp) {
  static LAMMPS_NS::LAMMPS *done_for = nullptr;   // one copy per step, whichever fix asks first
  static LAMMPS_NS::bigint done_step = -1;
  const LAMMPS_NS::bigint step = lmp->update->ntimestep;
  if (lmp->update->setupflag || !lmp->output->restart_requested(step)) return;
  if (done_for == lmp && done_step == step) return;
  done_for = lmp;
  done_step = step;
  LAMMPS_NS::Modify *modify = lmp->modify;
  for (int i = 0; i < modify->nfix; ++i) {
    LAMMPS_NS::Fix *f = modify->fix[i];
    if (f && std::strcmp(f->style, "contacthistory") == 0) f->pre_exchange();
  }
}

}  // namespace drycoat_restart
