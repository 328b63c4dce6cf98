// drycoat: the one interface through which the DEM side asks for the air velocity.
//
// sample(x, t, state) -> gas velocity at lab-frame position x and time t. `state` is
// the per-particle cache (last tets) the sampler may use; it is the sampler's business.
// Implementations: MeshFieldSampler (an OpenFOAM field through locator, interpolation
// and frame), UniformFlow and SolidBodyRotation (analytic, for verification).
// A two-way coupling would add a matching `deposit(x, t, force, state)` here.
#pragma once
#include <array>
#include <limits>
#include <memory>
#include <string>

#include "drycoat/interpolation.hpp"
#include "drycoat/locator.hpp"
#include "drycoat/tet_mesh.hpp"

namespace drycoat {

struct SampleState {
  int lab_tet = -1;       // last tet found for the lab-frame position
  int rotor_tet = -1;     // last tet found for the rotor-frame position
  bool in_zone = false;   // where the particle was last time: that frame is tried first
};

struct Sample {
  Vec3 U{0, 0, 0};
  bool inside = true;   // false: x is in no cell (solid blade, outside): U is zero
  bool in_zone = false;
};

class VelocitySampler {
 public:
  virtual ~VelocitySampler() = default;
  virtual Sample sample(const Vec3& x, double t, SampleState& state) const = 0;
  virtual std::string describe() const = 0;
};

class UniformFlow : public VelocitySampler {
 public:
  explicit UniformFlow(const Vec3& u) : u_(u) {}
  Sample sample(const Vec3&, double, SampleState&) const override { return {u_, true, false}; }
  std::string describe() const override;

 private:
  Vec3 u_;
};

// u = omega e_z x (x - origin): solid-body rotation about the z axis through origin.
class SolidBodyRotation : public VelocitySampler {
 public:
  SolidBodyRotation(double omega, const Vec3& origin) : omega_(omega), origin_(origin) {}
  Sample sample(const Vec3& x, double, SampleState&) const override;
  std::string describe() const override;

 private:
  double omega_;
  Vec3 origin_;
};

// How the frozen MRF field is placed in the lab frame where the DEM blades rotate.
//   mrf         inside the zone: U(x,t) = R(a) U_f(R(-a) x), a = omega t + phase;
//               outside: U_f(x). phase = DEM rotor start angle - the mesh's blade angle.
//   stationary  U_f(x) everywhere (the field as solved, no rotation).
//   sector      as mrf, but only the sector [0, 2 pi / n_sectors) of the rotor-frame
//               field is used, copied to all sectors (the thesis's 60 deg variant).
enum class FrameMode { Mrf, Stationary, Sector };
FrameMode parse_frame(const std::string& name);

struct FrameOptions {
  FrameMode mode = FrameMode::Mrf;
  double phase = 0;   // rad
  int n_sectors = 6;
};

class MeshFieldSampler : public VelocitySampler {
 public:
  MeshFieldSampler(std::shared_ptr<const TetMesh> mesh, std::shared_ptr<const MeshField> field, MrfZone zone,
                   Interpolation scheme, FrameOptions frame);
  Sample sample(const Vec3& x, double t, SampleState& state) const override;
  std::string describe() const override;
  const TetLocator& locator() const { return locator_; }
  const MrfZone& zone() const { return zone_; }

 private:
  Sample at(const Vec3& x, int& hint) const;
  // cos/sin of the rotor angle at the last time asked for: every particle of a DEM step
  // shares one t, so the trigonometry is done once per step, not twice per particle.
  // (Not thread-safe; LIGGGHTS runs one sampler per MPI rank.)
  void rotor_angle(double t, double& c, double& s) const;
  mutable double cached_t_ = std::numeric_limits<double>::quiet_NaN(), cached_c_ = 1, cached_s_ = 0;
  std::shared_ptr<const TetMesh> mesh_;
  std::shared_ptr<const MeshField> field_;
  MrfZone zone_;
  Interpolation scheme_;
  FrameOptions frame_;
  TetLocator locator_;
};

}   // namespace drycoat
