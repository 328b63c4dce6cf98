// drycoat: two things LIGGGHTS 3.8.0's restart files miss, made good by our fixes.
//
// 1. The pair contact histories of the step the file is written at.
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
//
// 2. The simulation time. Restart files do not carry it (Update::atime), and
// Integrate::init() sets Update::atimestep to the current step at every run, so after
// read_restart `time` = Update::get_cur_time() starts again at 0 at the restart step --
// whereas fix move/mesh keeps its own clock in its restart data and goes on. Every fix that
// reads the clock (frame/rotating: the frame's angle and the turned gravity; exit/zone with
// frame_omega: the exit arc in the lab; air/drag: the rotor angle of an MRF field) would
// jump back to t = 0. restore_clock(): those fixes save the step and the time with their
// restart data and, given them back at the same step, set the clock to that time (the
// first of them; the others find it set). After reset_timestep (another step) the clock
// is left as the input made it.
#pragma once
#include <liggghts/fix.h>
#include <liggghts/lammps.h>
#include <liggghts/modify.h>
#include <liggghts/output.h>
#include <liggghts/update.h>

#include <liggghts/comm.h>

#include <cstdio>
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

// The clock of a run from step 0 with one time step is t(n) = (n - 0) dt (get_cur_time: atime 0,
// atimestep 0). Set back at the restart step s as atime = t(s), atimestep = s, a continued run's
// clock is t(s) + (n - s) dt: the same time up to round-off, which a chaotic bed then grows (the
// reduced chamber continued from a restart file parted from the uninterrupted run ~340000 steps
// on, 2026-12-21). So restore_clock notes the saved clock, and apply_clock_origin(), called by
// fix restart/exact's init() -- after Integrate::init() has set atimestep to the current step,
// before any fix's setup reads the clock --, gives the clock back its origin (0, 0) when the saved
// time is exactly s dt with the run's dt: then t(n) = n dt as in the uninterrupted run.
struct PendingClock {
  LAMMPS_NS::LAMMPS *lmp = nullptr;
  double step = -1, time = 0;
};
inline PendingClock &pending_clock() {
  static PendingClock p;
  return p;
}

inline void apply_clock_origin(LAMMPS_NS::LAMMPS *lmp) {
  PendingClock &pc = pending_clock();
  if (pc.lmp != lmp) return;
  LAMMPS_NS::Update *update = lmp->update;
  const bool same = static_cast<double>(update->ntimestep) == pc.step && update->atime == pc.time &&
                    update->atimestep == update->ntimestep &&
                    pc.time == static_cast<double>(update->ntimestep) * update->dt;
  pc.lmp = nullptr;
  if (!same) return;
  update->atime = 0.0;
  update->atimestep = 0;
}

// at Fix::restart: step and time as saved by write_restart (LIGGGHTS' clock, update->get_cur_time())
inline void restore_clock(LAMMPS_NS::LAMMPS *lmp, double saved_step, double saved_time, const char *fix_id,
                          const char *fix_style) {
  LAMMPS_NS::Update *update = lmp->update;
  if (static_cast<double>(update->ntimestep) != saved_step) return;
  pending_clock() = PendingClock{lmp, saved_step, saved_time};
  // get_cur_time() = atime + (ntimestep - atimestep) dt, and the run's Integrate::init() sets
  // atimestep = ntimestep: the run starts at atime (0 after read_restart)
  const double was = update->atime;
  if (was == saved_time) return;   // another fix has set it
  update->atime = saved_time;
  update->atimestep = update->ntimestep;
  if (lmp->comm->me != 0) return;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "fix %s %s: simulation time set to %.17g s at step " BIGINT_FORMAT
                " as when the restart file was written (it was %.17g s: LIGGGHTS 3.8.0 does not save it)\n",
                fix_style, fix_id, saved_time, update->ntimestep, was);
  if (lmp->screen) std::fputs(buf, lmp->screen);
  if (lmp->logfile) std::fputs(buf, lmp->logfile);
}

}   // namespace drycoat_restart
