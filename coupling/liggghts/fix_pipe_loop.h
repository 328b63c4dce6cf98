// drycoat: LIGGGHTS fix pipe/loop -- closes a pipe into a loop (the recirculation pipe's
// particles, thesis ch. 5): a particle whose centre passes the exit disc is put at the same
// place of the inlet disc, its velocity and spin turned with it; passes and transit times are
// counted. Documentation: coupling/liggghts/fix_pipe_loop.md
//
//   fix ID group pipe/loop exit PX PY PZ NX NY NZ inlet QX QY QZ MX MY MZ radius R
//       rotation R11 R12 R13 R21 R22 R23 R31 R32 R33 [gap G] [attempts N]
//
// Exit: 0 < (x - P) . N < R and the distance of x from the exit axis below R. The particle goes
// to x' = Q + Rot (x - P), v' = Rot v, w' = Rot w, with Rot a proper rotation taking N to M
// (the pipe's cross-section frame at the exit to the one at the inlet); one back past the inlet
// disc the inverse way (the loop is periodic both ways). A place overlapping another particle is
// moved on into the pipe until it is free. Post_integrate, with a forced reneighbouring the same
// step.
#pragma once
#include <liggghts/fix.h>

#include <array>

namespace LAMMPS_NS {

class FixPipeLoop : public Fix {
 public:
  FixPipeLoop(class LAMMPS *, int, char **);
  ~FixPipeLoop() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_integrate() override;
  void post_run() override;
  double compute_vector(int) override;
  // the per-atom passes and entry times: a fix property/atom (per_atom.h)
  void post_create() override;
  void pre_delete(bool) override;
  void grow_arrays(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  std::array<double, 3> p_out_{}, n_out_{}, p_in_{}, n_in_{};
  std::array<std::array<double, 3>, 3> rot_{};
  double radius_ = 0, gap_ = -1;   // gap < 0: 1 % of each particle's radius
  int attempts_ = 100;
  // per atom: passes (a count in a double, exact to 2^53), time of the last entry at the inlet
  // (-1: none); its array_atom is this fix's
  class FixPropertyAtom *peratom_ = nullptr;
  double n_step_ = 0, n_cum_ = 0, run_n0_ = 0, transits_ = 0, transit_sum_ = 0, transit_min_ = 0, transit_max_ = 0,
         shifted_ = 0, backward_ = 0;
  bigint run_first_step_ = 0;
  double fix_time_ = 0, run_start_ = 0;

  void move(int i, double t, bool forward);
};

}   // namespace LAMMPS_NS
