// drycoat: a tetrahedral mesh with the field values the samplers need.
// Non-tetrahedral cells (hexes, prisms, polyhedra) are split into tets that keep the
// index of their parent cell, so cell values and zone membership stay per cell.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "drycoat/vec3.hpp"

namespace drycoat {

struct TetMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 4>> tets;
  std::vector<int> tet_cell;   // parent cell of each tet
  int n_cells = 0;
};

// Field values on the mesh: per parent cell (cell-centred, what the finite-volume
// solver computes) and per point (interpolated to the nodes by the reader).
struct MeshField {
  std::vector<Vec3> cell_U, point_U;
  std::vector<char> cell_in_zone;   // 1 where the cell belongs to the rotating (MRF) zone
};

// Rotating zone: rotation rate omega (rad/s) about axis (unit) through origin.
struct MrfZone {
  bool present = false;
  Vec3 origin{0, 0, 0};
  Vec3 axis{0, 0, 1};
  double omega = 0;
};

// A box [lo, hi] split into nx*ny*nz hexahedra, each cut into 6 tets (Kuhn
// triangulation, conforming). For tests and analytic fields.
TetMesh make_box_mesh(const Vec3& lo, const Vec3& hi, int nx, int ny, int nz);

}   // namespace drycoat
