// drycoat: LIGGGHTS fix air/drag -- one-way air drag on granular particles.
// Documentation: coupling/liggghts/fix_air_drag.md
#pragma once
#include <liggghts/fix.h>

#include <memory>
#include <string>

#include "drycoat/drag_integrator.hpp"
#include "drycoat/sampler.hpp"

namespace LAMMPS_NS {

class FixAirDrag : public Fix {
 public:
  FixAirDrag(class LAMMPS *, int, char **);
  ~FixAirDrag() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void post_run() override;
  double compute_vector(int) override;
  // the per-particle sampling cache (last tets): a fix property/atom (per_atom.h), which
  // travels with the particles and is saved in restart files
  void post_create() override;
  void pre_delete(bool) override;
  // restart files: the cumulative statistics (the sampling cache: its property's)
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  std::unique_ptr<drycoat::VelocitySampler> sampler_;
  drycoat::Gas gas_;
  drycoat::DragLawParams law_;
  drycoat::DragIntegration integration_ = drycoat::DragIntegration::Auto;
  bool outside_is_error_ = false;
  double time_offset_ = 0;
  // per atom: drycoat::SampleState's lab_tet, rotor_tet (cell numbers in a double, exact),
  // in_zone (0 or 1); -1 -1 0 (none) for a new atom
  class FixPropertyAtom *cache_ = nullptr;
  // frame_fix ID: the scene runs in the frame of that fix frame/rotating; positions and
  // velocities are mapped to the lab to sample the (lab) field, the force back to the frame
  std::string frame_fix_id_;
  class FixFrameRotating *frame_fix_ = nullptr;
  // z_plane Z: sample the field at lab z = Z whatever the particle's z (a thin periodic
  // slab taken as one plane of a 3D field, e.g. the reduced model at the chamber's mid-depth)
  bool has_z_plane_ = false;
  double z_plane_ = 0;
  // statistics of the last step (local) and cumulative since the fix was defined (local):
  // over the first run's setup (the state of its first step) and the steps; a later setup
  // (another run, or a run continued from a restart file) evaluates a state counted already
  double n_sampled_ = 0, n_outside_ = 0, n_implicit_ = 0, sum_re_ = 0, max_re_ = 0;
  double cum_outside_ = 0, cum_sampled_ = 0, cum_implicit_ = 0, cum_re_ = 0, run_max_re_ = 0;
  double fix_time_ = 0, run_start_ = 0;   // wall time in post_force since setup(), MPI_Wtime at setup()
  bool setup_counted_ = false, count_setup_ = false;
  double stats_[7] = {0, 0, 0, 0, 0, 0, 0};
  bigint stats_step_ = -1;
  void reduce_stats();
};

}   // namespace LAMMPS_NS
