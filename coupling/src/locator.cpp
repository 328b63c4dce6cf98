#include "drycoat/locator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace drycoat {

namespace {
// Faces are keyed by their three sorted vertex ids.
struct FaceKey {
  int a, b, c;
  bool operator==(const FaceKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct FaceHash {
  size_t operator()(const FaceKey& k) const {
    return (static_cast<size_t>(k.a) * 73856093u) ^ (static_cast<size_t>(k.b) * 19349663u) ^
           (static_cast<size_t>(k.c) * 83492791u);
  }
};
FaceKey key(int a, int b, int c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}
}   // namespace

TetLocator::TetLocator(const TetMesh& mesh, double tolerance) : mesh_(mesh), tol_(tolerance) {
  const size_t nt = mesh.tets.size();
  if (nt == 0) throw std::invalid_argument("TetLocator: empty mesh");
  inv_.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    const Vec3& p0 = mesh.points[v[0]];
    const Vec3 a = mesh.points[v[1]] - p0, b = mesh.points[v[2]] - p0, c = mesh.points[v[3]] - p0;
    // columns a, b, c; inverse = adj / det
    const double det = dot(a, cross(b, c));
    if (std::abs(det) < 1e-300) throw std::runtime_error("TetLocator: degenerate tet " + std::to_string(t));
    const Vec3 r0 = cross(b, c), r1 = cross(c, a), r2 = cross(a, b);
    inv_[t] = {r0[0] / det, r0[1] / det, r0[2] / det, r1[0] / det, r1[1] / det, r1[2] / det,
               r2[0] / det, r2[1] / det, r2[2] / det, p0[0],       p0[1],       p0[2]};
  }
  // face neighbours
  neighbour_.assign(nt, {-1, -1, -1, -1});
  std::unordered_map<FaceKey, std::pair<int, int>, FaceHash> faces;
  faces.reserve(nt * 3);
  for (size_t t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    for (int i = 0; i < 4; ++i) {
      int f[3], n = 0;
      for (int j = 0; j < 4; ++j)
        if (j != i) f[n++] = v[j];
      auto k = key(f[0], f[1], f[2]);
      auto it = faces.find(k);
      if (it == faces.end()) {
        faces.emplace(k, std::make_pair(static_cast<int>(t), i));
      } else {
        neighbour_[t][i] = it->second.first;
        neighbour_[it->second.first][it->second.second] = static_cast<int>(t);
        faces.erase(it);
      }
    }
  }
  // bucket grid over tet bounding boxes, about 2 tets per bin
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& p : mesh.points)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  const double vol = std::max((hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]), 1e-300);
  const double cell = std::cbrt(vol / std::max<double>(1.0, nt / 2.0));
  for (int d = 0; d < 3; ++d) {
    n_[d] = std::max(1, std::min(1024, static_cast<int>(std::ceil((hi[d] - lo[d]) / cell))));
    inv_cell_[d] = n_[d] / std::max(hi[d] - lo[d], 1e-300);
  }
  lo_ = lo;
  const size_t nb = static_cast<size_t>(n_[0]) * n_[1] * n_[2];
  std::vector<int> count(nb + 1, 0);
  auto bin_range = [&](size_t t, std::array<int, 3>& a, std::array<int, 3>& b) {
    Vec3 tl{1e300, 1e300, 1e300}, th{-1e300, -1e300, -1e300};
    for (int j = 0; j < 4; ++j)
      for (int d = 0; d < 3; ++d)
        tl[d] = std::min(tl[d], mesh.points[mesh.tets[t][j]][d]),
        th[d] = std::max(th[d], mesh.points[mesh.tets[t][j]][d]);
    for (int d = 0; d < 3; ++d) {
      a[d] = std::clamp(static_cast<int>((tl[d] - lo_[d]) * inv_cell_[d]), 0, n_[d] - 1);
      b[d] = std::clamp(static_cast<int>((th[d] - lo_[d]) * inv_cell_[d]), 0, n_[d] - 1);
    }
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t t = 0; t < nt; ++t) {
      std::array<int, 3> a, b;
      bin_range(t, a, b);
      for (int k = a[2]; k <= b[2]; ++k)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int i = a[0]; i <= b[0]; ++i) {
            const size_t bin = (static_cast<size_t>(k) * n_[1] + j) * n_[0] + i;
            if (pass == 0) ++count[bin + 1];
            else bin_items_[bin_start_[bin] + count[bin]++] = static_cast<int>(t);
          }
    }
    if (pass == 0) {
      bin_start_.assign(nb + 1, 0);
      for (size_t b = 0; b < nb; ++b) bin_start_[b + 1] = bin_start_[b] + count[b + 1];
      bin_items_.resize(bin_start_[nb]);
      std::fill(count.begin(), count.end(), 0);
    }
  }
}

void TetLocator::barycentric(int t, const Vec3& x, std::array<double, 4>& b) const {
  const auto& m = inv_[t];
  const Vec3 d{x[0] - m[9], x[1] - m[10], x[2] - m[11]};
  b[1] = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
  b[2] = m[3] * d[0] + m[4] * d[1] + m[5] * d[2];
  b[3] = m[6] * d[0] + m[7] * d[1] + m[8] * d[2];
  b[0] = 1.0 - b[1] - b[2] - b[3];
}

int TetLocator::locate_global(const Vec3& x, std::array<double, 4>* bary) const {
  ++stats_.global_searches;
  int ijk[3];
  for (int d = 0; d < 3; ++d) {
    const double s = (x[d] - lo_[d]) * inv_cell_[d];
    if (s < -1e-9 * n_[d] || s > n_[d] * (1 + 1e-9)) return -1;
    ijk[d] = std::clamp(static_cast<int>(s), 0, n_[d] - 1);
  }
  const size_t bin = (static_cast<size_t>(ijk[2]) * n_[1] + ijk[1]) * n_[0] + ijk[0];
  std::array<double, 4> b;
  for (int i = bin_start_[bin]; i < bin_start_[bin + 1]; ++i) {
    const int t = bin_items_[i];
    barycentric(t, x, b);
    const double mn = std::min(std::min(b[0], b[1]), std::min(b[2], b[3]));
    if (mn >= -tol_) {
      if (bary) *bary = b;
      return t;
    }
  }
  return -1;
}

int TetLocator::locate(const Vec3& x, int hint, std::array<double, 4>* bary) const {
  ++stats_.queries;
  std::array<double, 4> b;
  int t = hint;
  if (t >= 0 && t < static_cast<int>(mesh_.tets.size())) {
    for (int step = 0; step < max_walk_steps; ++step) {
      barycentric(t, x, b);
      int worst = 0;
      for (int i = 1; i < 4; ++i)
        if (b[i] < b[worst]) worst = i;
      if (b[worst] >= -tol_) {
        ++stats_.walk_hits;
        stats_.walk_steps += step;
        if (bary) *bary = b;
        return t;
      }
      const int next = neighbour_[t][worst];
      if (next < 0) break;   // walked into the boundary: maybe outside, maybe a concave wall
      t = next;
    }
  }
  const int g = locate_global(x, bary);
  if (g < 0) ++stats_.outside;
  return g;
}

}   // namespace drycoat
