// drycoat: LIGGGHTS fix frame/rotating -- run a DEM scene in a frame turning with a rigid
// container or rotor, so that its walls can be static meshes.
// Documentation: coupling/liggghts/fix_frame_rotating.md
//
//   fix ID group frame/rotating omega constant W                    (theta = W t)
//   fix ID group frame/rotating omega oscillating THETA0_DEG F_HZ   (theta = theta0 sin(2 pi f t))
//       [origin x y z] [axis 0 0 1|0 0 -1] [gravity g gx gy gz] [time_offset s]
//       [velocities frame|lab] [coriolis implicit|explicit]
//
// With theta(t) the frame's angle about the axis k, Omega = theta' k, Omega_dot = theta'' k,
// r = x - origin (frame coordinates), v the velocity and w the spin relative to the frame,
// each particle of mass m and radius r_p gets
//
//   F = m R(-theta) g  -  m Omega_dot x r  -  2 m Omega x v  -  m Omega x (Omega x r)
//       (lab gravity turned by -theta; Euler; Coriolis; centrifugal)
//   T = - I (Omega_dot + Omega x w)       (Euler term of the spin; gyroscopic; 0 in 2D for the latter)
//
// with I the moment of inertia fix nve/sphere integrates with: (2/5) m r_p^2 in 3D and
// (1/2) m r_p^2 in 2D (LIGGGHTS 3.8.0 treats 2D particles as discs), so that the spin
// follows alpha = -(Omega_dot + Omega x w) whatever the dimension. Contact forces are
// unchanged (relative velocities at a contact are frame-invariant). Lab quantities:
// x_lab = origin + R(theta) r, v_lab = R(theta)(v + Omega x r), w_lab = R(theta)(w + Omega).
// The physics lives in drycoat::RotatingFrame (coupling/include/drycoat/rotating_frame.hpp);
// this class is the adapter to LIGGGHTS' arrays.
#pragma once
#include <liggghts/fix.h>

#include <memory>

#include "drycoat/rotating_frame.hpp"

namespace LAMMPS_NS {

class FixFrameRotating : public Fix {
 public:
  FixFrameRotating(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  // restart files: whether the velocities are frame ones; the clock
  void write_restart(FILE *) override;
  void restart(char *) override;
  // for the fixes that need lab-frame positions and velocities (fix air/drag frame_fix)
  const drycoat::RotatingFrame &frame() const { return *frame_; }
  double frame_time() const;   // the frame's clock: LIGGGHTS' time + time_offset

 private:
  std::unique_ptr<drycoat::RotatingFrame> frame_;
  double time_offset_ = 0;
  bool convert_from_lab_ = false;   // velocities lab: convert v and w once, at the first run's setup
  bool converted_ = false;
  double n_converted_ = 0;
  drycoat::VelocityTerms velocity_terms_ = drycoat::VelocityTerms::Implicit;
  double inertia_factor_ = 0.4;   // I = inertia_factor_ m r^2, as fix nve/sphere
  void add_fictitious(bool half_step_velocities);
};

}   // namespace LAMMPS_NS
