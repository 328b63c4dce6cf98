#include "drycoat/interpolation.hpp"

#include <stdexcept>

namespace drycoat {

Interpolation parse_interpolation(const std::string& name) {
  if (name == "nearest") return Interpolation::Nearest;
  if (name == "cell") return Interpolation::Cell;
  if (name == "linear") return Interpolation::Linear;
  throw std::invalid_argument("interpolation '" + name + "': accepted values are nearest, cell, linear");
}

const char* to_string(Interpolation s) {
  switch (s) {
    case Interpolation::Nearest: return "nearest";
    case Interpolation::Cell: return "cell";
    case Interpolation::Linear: return "linear";
  }
  return "?";
}

Vec3 interpolate(Interpolation scheme, const TetMesh& mesh, const MeshField& field, int tet,
                 const std::array<double, 4>& bary, const Vec3& x) {
  const auto& v = mesh.tets[tet];
  switch (scheme) {
    case Interpolation::Cell: return field.cell_U[mesh.tet_cell[tet]];
    case Interpolation::Nearest: {
      int best = 0;
      double d2 = 1e300;
      for (int i = 0; i < 4; ++i) {
        const Vec3 d = mesh.points[v[i]] - x;
        const double e = dot(d, d);
        if (e < d2) d2 = e, best = i;
      }
      return field.point_U[v[best]];
    }
    case Interpolation::Linear:
    default: {
      Vec3 u{0, 0, 0};
      for (int i = 0; i < 4; ++i) u = u + bary[i] * field.point_U[v[i]];
      return u;
    }
  }
}

}   // namespace drycoat
