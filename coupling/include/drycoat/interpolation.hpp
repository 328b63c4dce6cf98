// drycoat: field value at a located point.
//
//   nearest  value at the mesh node nearest to x among the containing tet's vertices
//            (what the thesis did); piecewise constant: error O(h).
//   cell     value of the containing cell (finite-volume cell average); O(h).
//   linear   barycentric (cell-point) interpolation of the node values:
//            sum_i lambda_i U_i; reproduces linear fields exactly; error O(h^2).
#pragma once
#include <array>
#include <string>

#include "drycoat/tet_mesh.hpp"

namespace drycoat {

enum class Interpolation { Nearest, Cell, Linear };

Interpolation parse_interpolation(const std::string& name);   // nearest | cell | linear
const char* to_string(Interpolation s);

Vec3 interpolate(Interpolation scheme, const TetMesh& mesh, const MeshField& field, int tet,
                 const std::array<double, 4>& bary, const Vec3& x);

}   // namespace drycoat
