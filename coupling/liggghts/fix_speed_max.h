// drycoat: LIGGGHTS fix speed/max -- the fastest particle of the run, looked at every step,
// and how many particle-steps went faster than a given speed (e.g. the speed at which a
// head-on wall impact overlaps half a diameter: the particle can pass through the wall).
// With omega W the speed is the larger of |v| and, within the distance rmax of the z axis,
// |v - W z x r|: relative to the walls at rest and to those turning at W about the z axis (a
// rotor in the lab, the casing in the rotor's frame). Documentation:
// coupling/liggghts/fix_speed_max.md
//
//   fix ID group speed/max [limit V] [omega W [rmax R]]
//
// Global vector: 1 the largest such speed since the fix was defined (over restarts), 2 that
// particle's id, 3 the step, 4 the largest at the last step, 5 particle-steps above V, 6 the
// first step with one (-1: none).
#pragma once
#include <liggghts/fix.h>

namespace LAMMPS_NS {

class FixSpeedMax : public Fix {
 public:
  FixSpeedMax(class LAMMPS *, int, char **);
  int setmask() override;
  void setup(int) override;
  void end_of_step() override;
  void post_run() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  double limit_ = -1;   // < 0: no limit
  double omega_ = 0;    // rad/s about +z: walls turning at it
  double rmax_ = -1;    // turning walls within this distance of the axis (< 0: anywhere)
  // this rank's: fastest since the start (its id and step), at the last step; counts above the limit
  double vmax_ = -1, vmax_id_ = -1, vmax_step_ = -1, v_last_ = 0;
  double above_ = 0, first_above_ = -1;
  bigint looked_ = -1;   // the last step looked at (a run's setup repeats the step before it)
  void look();
  void reduce(double out[6]);
};

}   // namespace LAMMPS_NS
