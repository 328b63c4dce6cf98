// drycoat: LIGGGHTS fix wall/analytic -- exact walls made of cylinders parallel to z (contact
// from inside or outside) and planes, each optionally turning about the z axis (a surface
// velocity), with the contact laws of wall/gran (Walton-Braun or spring-dashpot normal,
// tangential history), in one fix and without facets. Documentation:
// coupling/liggghts/fix_wall_analytic.md; geometry and laws: drycoat/analytic_walls.hpp.
//
//   fix ID group wall/analytic model walton-braun|hooke [type T] [omega W|rotate W] [friction MU]
//       [slots N] [cell H]  WALL ...
//   WALL: zcylinder R CX CY inside|outside [type T] [omega W|rotate W] [friction MU]
//       | plane PX PY PZ NX NY NZ [type T] [omega W|rotate W] [friction MU]
// omega: the surface turns about z (the wall stays); rotate: the wall turns rigidly, at angle W t
//
// Per atom (fix property/atom, kept over restarts and MPI exchange): the contact history of
// up to N walls at once; and force_<ID>, the wall force of this step (as wall/gran's
// store_force: fix contact/events counts its contacts).
#pragma once
#include <liggghts/fix.h>

#include <vector>

#include "drycoat/analytic_walls.hpp"

namespace LAMMPS_NS {

class FixWallAnalytic : public Fix {
 public:
  FixWallAnalytic(class LAMMPS *, int, char **);
  int setmask() override;
  void post_create() override;
  void grow_arrays(int) override;
  void pre_delete(bool) override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void post_run() override;
  double compute_vector(int) override;
  // whether a sphere at x of radius r touches any of the walls at the simulation time t (fix
  // exit/zone's `avoid`: a re-entry point inside or against a blade is refused)
  bool touches(const double *x, double r, double t) const;
  // restart files: the clock (the angle of the walls that turn rigidly)
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  bool sample_restored_ = false;   // the sample's values came from a restart file
  double restored_step_ = -1;      // the step of the restart file this fix was continued from
  bool walton_braun_ = true;
  std::vector<drycoat::AnalyticWall> walls_;   // as given (at t = 0)
  std::vector<drycoat::AnalyticWall> now_;     // at this step (the rigidly turning ones turned)
  std::vector<int> moving_;                    // the rigidly turning walls: tried for every particle
  std::vector<int> scratch_;
  struct Hit {
    int wall;
    drycoat::WallTouch touch;
  };
  std::vector<Hit> hits_;   // one particle's walls in contact at this step (compute's scratch)
  int slots_ = 4;
  double cell_ = -1;   // grid cell (m); < 0: chosen from the particles and the box
  // laws_[k * (ntypes + 1) + itype]: wall k, particle type itype (1..ntypes)
  std::vector<drycoat::WallLaw> laws_;
  int ntypes_ = 0;
  drycoat::WallGrid grid_;      // the still walls
  drycoat::WallGrid turning_;   // the rigidly turning walls at t = 0, if they turn at one omega
  bool turning_grid_ = false;
  class FixPropertyAtom *history_ =
      nullptr;   // <ID>_contacts: walls in contact, slots x wall + 1, slots x (delta_max, shear xyz)
  class FixPropertyAtom *force_ = nullptr;    // force_<ID>: this step's wall force
  class FixPropertyAtom *sample_ = nullptr;   // <ID>_sample: the fix's per-atom output
  // output: contacts now, the largest overlap / radius at the last step and since the run began
  double contacts_ = 0, worst_now_ = 0, worst_run_ = 0;
  double reduced_[3] = {0, 0, 0};
  bigint reduced_step_ = -1;
  double fix_time_ = 0, run_start_ = 0;
  bigint run_first_step_ = 0;
  void read_laws();
  void build_grid();
  void compute(bool update_shear);
};

}   // namespace LAMMPS_NS
