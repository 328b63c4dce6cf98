#include "drycoat/sampler.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace drycoat {

std::string UniformFlow::describe() const {
  std::ostringstream s;
  s << "uniform flow (" << u_[0] << " " << u_[1] << " " << u_[2] << ") m/s";
  return s.str();
}

Sample SolidBodyRotation::sample(const Vec3& x, double, SampleState&) const {
  const Vec3 r = x - origin_;
  return {{-omega_ * r[1], omega_ * r[0], 0.0}, true, false};
}

std::string SolidBodyRotation::describe() const {
  std::ostringstream s;
  s << "solid-body rotation, omega " << omega_ << " rad/s about z";
  return s.str();
}

FrameMode parse_frame(const std::string& name) {
  if (name == "mrf") return FrameMode::Mrf;
  if (name == "stationary") return FrameMode::Stationary;
  if (name == "sector") return FrameMode::Sector;
  throw std::invalid_argument("frame '" + name + "': accepted values are mrf, stationary, sector");
}

MeshFieldSampler::MeshFieldSampler(std::shared_ptr<const TetMesh> mesh, std::shared_ptr<const MeshField> field,
                                   MrfZone zone, Interpolation scheme, FrameOptions frame)
    : mesh_(std::move(mesh)), field_(std::move(field)), zone_(zone), scheme_(scheme), frame_(frame), locator_(*mesh_) {
  if (field_->cell_U.size() != static_cast<size_t>(mesh_->n_cells) || field_->point_U.size() != mesh_->points.size())
    throw std::invalid_argument("MeshFieldSampler: field sizes do not match the mesh");
  if (frame_.mode == FrameMode::Sector && frame_.n_sectors < 1) throw std::invalid_argument("n_sectors must be >= 1");
  const double n = norm(zone_.axis);
  if (zone_.present && n == 0) throw std::invalid_argument("MRF axis must be non-zero");
  if (zone_.present) zone_.axis = (1.0 / n) * zone_.axis;
}

Sample MeshFieldSampler::at(const Vec3& x, int& hint) const {
  std::array<double, 4> b;
  const int t = locator_.locate(x, hint, &b);
  Sample s;
  if (t < 0) {
    s.inside = false;
    return s;
  }
  hint = t;
  s.U = interpolate(scheme_, *mesh_, *field_, t, b, x);
  s.in_zone = !field_->cell_in_zone.empty() && field_->cell_in_zone[mesh_->tet_cell[t]];
  return s;
}

Sample MeshFieldSampler::sample(const Vec3& x, double t, SampleState& st) const {
  if (frame_.mode == FrameMode::Stationary || !zone_.present) return at(x, st.lab_tet);
  // The zone is a body of revolution about the axis, so "in the zone" is the same in both
  // frames (up to the cell layer on its boundary). Try the frame the particle was in last
  // time first: one locate per particle and step unless it crossed the zone boundary.
  // A lab position in no cell is not "outside" yet: inside the zone the CFD blades are
  // frozen at their t = 0 place while the DEM blades have turned on, so the lab position
  // may lie in a frozen blade while the particle is in air; the rotor frame decides.
  if (!st.in_zone) {
    Sample s = at(x, st.lab_tet);
    if (s.inside && !s.in_zone) return s;   // in the stator: the field as solved
  }
  // rotor-frame position: undo the rotor's rotation since the field was frozen; (c, sn)
  // are the cosine and sine of the angle that turns the sampled velocity back
  const Vec3 rel = x - zone_.origin;
  double c, sn;
  rotor_angle(t, c, sn);
  Vec3 xr = rotate_cs(rel, zone_.axis, c, -sn);
  if (frame_.mode == FrameMode::Sector) {
    // fold the rotor-frame angle into the first sector [0, 2 pi / n)
    const Vec3 e1 = std::abs(zone_.axis[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 ex = (1.0 / norm(cross(zone_.axis, e1))) * cross(cross(zone_.axis, e1), zone_.axis);
    const Vec3 ey = cross(zone_.axis, ex);
    const double phi = std::atan2(dot(xr, ey), dot(xr, ex));
    const double sector = 2 * M_PI / frame_.n_sectors;
    const double k = std::floor(phi / sector);
    xr = rotate(xr, zone_.axis, -k * sector);
    const double a = zone_.omega * t + frame_.phase + k * sector;
    c = std::cos(a);
    sn = std::sin(a);
  }
  Sample s = at(zone_.origin + xr, st.rotor_tet);
  if (s.inside && s.in_zone) {
    st.in_zone = true;
    s.U = rotate_cs(s.U, zone_.axis, c, sn);
    return s;
  }
  const bool was_in_zone = st.in_zone;
  st.in_zone = false;
  if (s.inside) return at(x, st.lab_tet);   // left the zone (or its boundary layer): the lab field
  // the rotor-frame position is in no cell: inside a (rotating) blade or out of the mesh --
  // or the particle has just left the zone for a stator cell (the zone's faceted boundary,
  // the pipe), which only the lab position shows; a stator cell there gives its field
  if (was_in_zone) {
    Sample lab = at(x, st.lab_tet);
    if (lab.inside && !lab.in_zone) return lab;
  }
  // no air here: the lab-frame value would be the frozen field of another place
  s.inside = false;
  s.U = Vec3{0, 0, 0};
  return s;
}

void MeshFieldSampler::rotor_angle(double t, double& c, double& s) const {
  if (t != cached_t_) {
    const double a = zone_.omega * t + frame_.phase;
    cached_c_ = std::cos(a);
    cached_s_ = std::sin(a);
    cached_t_ = t;
  }
  c = cached_c_;
  s = cached_s_;
}

std::string MeshFieldSampler::describe() const {
  std::ostringstream s;
  s << "OpenFOAM field, " << mesh_->n_cells << " cells / " << mesh_->tets.size() << " tets, interpolation "
    << to_string(scheme_) << ", frame "
    << (frame_.mode == FrameMode::Mrf      ? "mrf"
        : frame_.mode == FrameMode::Sector ? "sector"
                                           : "stationary");
  if (zone_.present) s << ", omega " << zone_.omega << " rad/s";
  return s.str();
}

}   // namespace drycoat
