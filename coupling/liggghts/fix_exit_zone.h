// drycoat: LIGGGHTS fix exit/zone -- the exit of the reduced hybridizer model (thesis ch. 5):
// a particle that touches an arc of the outer (casing) cylinder leaves the chamber and comes
// back at a random point on the outer surface of the inner cylinder (the return through the
// recirculation pipe); the re-entries are counted.
// Documentation: coupling/liggghts/fix_exit_zone.md
//
//   fix ID group exit/zone outer R_OUT arc PHI1_DEG PHI2_DEG inner R_IN zrange Z0 Z1
//       [frame_omega W] [seed N] [skin S] [gap G] [attempts N] [avoid WALL_ID]
//
// Axis z through the origin. Touches: sqrt(x^2 + y^2) > R_OUT - r - S; lab angle
// phi = atan2(y, x) + W t inside [PHI1, PHI2] (counter-clockwise). Re-entry at radius
// R_IN + r + G, a uniform random angle and z in [Z0 + r + G, Z1 - r - G], not overlapping any
// particle (distance > r + r_j + G) nor, with avoid, any wall of the fix wall/analytic WALL_ID
// (a sphere of radius r + G there touches none of them: not inside or against a blade), lab
// velocity and spin zero (v = -W e_z x x, w = -W e_z in
// a frame turning at W, at the end of the step). Done in post_integrate, with a forced
// reneighbouring the same step.
#pragma once
#include <liggghts/fix.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixExitZone : public Fix {
 public:
  FixExitZone(class LAMMPS *, int, char **);
  ~FixExitZone() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_integrate() override;
  void post_run() override;
  double compute_vector(int) override;
  // the per-atom counts: a fix property/atom (per_atom.h)
  void post_create() override;
  void pre_delete(bool) override;
  void grow_arrays(int) override;
  // restart files: the counts and the random generator's state (the per-atom counts: their property's)
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  double r_out_ = 0, r_in_ = 0, phi1_deg_ = 0, phi2_deg_ = 0, z0_ = 0, z1_ = 0;
  double omega_ = 0, skin_ = 0, gap_ = -1;   // gap < 0: 1 % of each particle's radius
  long long seed_ = 1;
  int attempts_ = 1000;
  bool two_d_ = false;
  std::string avoid_id_;   // a fix wall/analytic whose walls re-entries avoid
  class FixWallAnalytic *avoid_ = nullptr;
  double refused_by_walls_ = 0;   // re-entry points refused for touching a wall (this run)
  std::mt19937_64 rng_;
  // per atom: re-entries (its vector_atom is this fix's); counts in a double, exact to 2^53
  class FixPropertyAtom *count_ = nullptr;
  double n_step_ = 0, n_cum_ = 0, run_n0_ = 0;
  bigint run_first_step_ = 0;
  double fix_time_ = 0, run_start_ = 0, max_attempts_used_ = 0;

  bool in_arc(double x, double y, double t) const;
  double uniform();   // [0, 1), 53 random bits: the same sequence on every platform for a seed
  void place(int i);
};

}   // namespace LAMMPS_NS
