// drycoat: finds the tetrahedron that contains a point.
//
// Built once per mesh: per-tet inverse Jacobians (barycentric coordinates in 9
// multiply-adds), face neighbours, and a uniform bucket grid of tet bounding boxes.
// locate(x, hint): from the hint tet (a particle's last tet) walk across the face whose
// barycentric coordinate is most negative (particles move little per step, so this
// takes 0-2 steps); if the walk leaves the mesh or takes too long, fall back to the
// bucket search. A point in no tet (inside a solid blade, outside the domain) returns
// -1: callers count and report it.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "drycoat/tet_mesh.hpp"

namespace drycoat {

struct LocateStats {
  std::uint64_t queries = 0, walk_hits = 0, global_searches = 0, outside = 0, walk_steps = 0;
};

class TetLocator {
 public:
  explicit TetLocator(const TetMesh& mesh, double tolerance = 1e-10);

  // Tet containing x, or -1. hint: last tet of this particle (or -1). bary gets the 4
  // barycentric coordinates when found.
  int locate(const Vec3& x, int hint, std::array<double, 4>* bary = nullptr) const;
  // Bucket search only (no walk).
  int locate_global(const Vec3& x, std::array<double, 4>* bary = nullptr) const;

  void barycentric(int tet, const Vec3& x, std::array<double, 4>& b) const;
  const TetMesh& mesh() const { return mesh_; }
  LocateStats& stats() const { return stats_; }
  int max_walk_steps = 64;

 private:
  const TetMesh& mesh_;
  double tol_;
  // per tet: inverse of [x1-x0, x2-x0, x3-x0] (9) and x0 (3), one cache line and a half,
  // so a walk step reads one record instead of chasing tet -> vertex -> point
  std::vector<std::array<double, 12>> inv_;
  std::vector<std::array<int, 4>> neighbour_;   // across the face opposite vertex i, -1 at boundary
  Vec3 lo_{}, inv_cell_{};
  std::array<int, 3> n_{};
  std::vector<int> bin_start_, bin_items_;
  mutable LocateStats stats_;
};

}   // namespace drycoat
