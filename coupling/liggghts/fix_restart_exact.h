// drycoat: LIGGGHTS fix restart/exact -- restart files that hold the whole state of the step
// they are written at, so that a run continued from one goes on as the uninterrupted run does,
// bit for bit. Documentation: coupling/liggghts/fix_restart_exact.md
//
//   fix ID all restart/exact
//
// Defined after every fix that acts on the forces (it checks). Two things LIGGGHTS 3.8.0 misses:
// (1) the forces: a continued run's setup computes the restart step's forces again from the
// full-step velocities (the uninterrupted run had them from the half-step ones, a damping force
// O(dt) apart). The fix keeps the force and torque of each step that writes a restart file in a fix property/atom
// (<ID>_ft, written to restart files) and puts them back at the setup of the first run after read_restart. (2) the
// pair contact history: a restart file written during a run holds the tangential history as fix contacthistory last
// copied it from the neighbour lists (at the step's neighbour build, before that step's increment). At a step that
// writes a restart file the fix has it copied after the forces (FixContactHistory::pre_exchange, as write_restart
// does).
#pragma once
#include <liggghts/fix.h>

namespace LAMMPS_NS {

class FixRestartExact : public Fix {
 public:
  FixRestartExact(class LAMMPS *, int, char **);
  void post_create() override;
  void pre_delete(bool) override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  class FixPropertyAtom *ft_ = nullptr;   // per atom: fx fy fz tx ty tz of the last step
  double kept_step_ = -1;                 // the step they are of (-1: none)
  double restored_step_ = -1;             // from the restart file: the step its forces are of
  void keep();
};

}   // namespace LAMMPS_NS
