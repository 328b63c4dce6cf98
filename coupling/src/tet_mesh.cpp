#include "drycoat/tet_mesh.hpp"

#include <stdexcept>

namespace drycoat {

TetMesh make_box_mesh(const Vec3& lo, const Vec3& hi, int nx, int ny, int nz) {
  if (nx < 1 || ny < 1 || nz < 1) throw std::invalid_argument("make_box_mesh: need at least one cell per axis");
  TetMesh m;
  auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        m.points.push_back(
            {lo[0] + (hi[0] - lo[0]) * i / nx, lo[1] + (hi[1] - lo[1]) * j / ny, lo[2] + (hi[2] - lo[2]) * k / nz});
  // Kuhn triangulation: 6 tets sharing the main diagonal v0-v7 of every hex.
  static const int paths[6][3] = {{1, 3, 7}, {1, 5, 7}, {2, 3, 7}, {2, 6, 7}, {4, 5, 7}, {4, 6, 7}};
  int cell = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++cell) {
        int v[8];
        for (int c = 0; c < 8; ++c) v[c] = id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        for (const auto& p : paths) {
          m.tets.push_back({v[0], v[p[0]], v[p[1]], v[7]});
          m.tet_cell.push_back(cell);
        }
      }
  m.n_cells = cell;
  return m;
}

}   // namespace drycoat
