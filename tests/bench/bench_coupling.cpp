// drycoat coupling benchmarks (prints ratios measured in one run; not a test).
//
//   bench_coupling CASE_DIR [n_points]
// 1. look-ups per second on the case's mesh: TetLocator with the cached walk (points
//    that move a little each "step", as particles do), TetLocator global search only,
//    and vtkProbeFilter (VTK's own probing) on the same points.
// 2. error vs run time of the three interpolation schemes on an analytic field sampled
//    on box meshes of increasing resolution.
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkProbeFilter.h>
#include <vtkTetra.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "drycoat/openfoam_case.hpp"
#include "drycoat/sampler.hpp"

using namespace drycoat;
using Clock = std::chrono::steady_clock;

static double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_coupling CASE_DIR [n_points]\n");
    return 2;
  }
  const int n = argc > 2 ? std::atoi(argv[2]) : 20000;
  const int steps = 10;
  auto f = read_openfoam_case(argv[1]);
  const TetMesh& m = *f.mesh;
  // points: random tet centroids, then moved by 1e-4 m per step in random directions
  std::mt19937 rng(3);
  std::uniform_int_distribution<size_t> pick(0, m.tets.size() - 1);
  std::normal_distribution<double> g(0, 1e-4);
  std::vector<Vec3> x(n);
  for (auto& p : x) {
    const auto& t = m.tets[pick(rng)];
    p = 0.25 * (m.points[t[0]] + m.points[t[1]] + m.points[t[2]] + m.points[t[3]]);
  }
  std::vector<std::vector<Vec3>> path(steps, x);
  for (int s = 1; s < steps; ++s)
    for (int i = 0; i < n; ++i) path[s][i] = path[s - 1][i] + Vec3{g(rng), g(rng), g(rng)};
  // vtkProbeFilter's input: the same mesh as a vtkUnstructuredGrid of tets with point U
  vtkNew<vtkUnstructuredGrid> ug;
  vtkNew<vtkPoints> pts;
  for (const auto& p : m.points) pts->InsertNextPoint(p.data());
  ug->SetPoints(pts);
  for (const auto& t : m.tets) {
    vtkIdType ids[4] = {t[0], t[1], t[2], t[3]};
    ug->InsertNextCell(VTK_TETRA, 4, ids);
  }
  vtkNew<vtkDoubleArray> U;
  U->SetName("U");
  U->SetNumberOfComponents(3);
  for (const auto& u : f.field->point_U) U->InsertNextTuple(u.data());
  ug->GetPointData()->AddArray(U);
  std::printf("mesh: %zu tets; %d points x %d steps (moves ~1e-4 m per step)\n", m.tets.size(), n, steps);
  std::printf("%-16s %-26s %12s %10s\n", "point order", "locator", "points/s", "found");
  const double N = static_cast<double>(n) * steps;
  // One measurement: the three look-ups on the same points (path), in their given order.
  // Each method runs `reps` times, interleaved; the fastest pass of each is reported (on a
  // shared machine the minimum is the least disturbed measurement).
  const int reps = 3;
  auto measure = [&](const char* order) {
    TetLocator loc(m);
    double t_walk = 1e300, t_glob = 1e300, t_probe = 1e300;
    long found = 0, found_g = 0, found_p = 0;
    for (int rep = 0; rep < reps; ++rep) {
      std::vector<int> hint(n, -1);
      found = found_g = found_p = 0;
      auto t0 = Clock::now();
      for (int s = 0; s < steps; ++s)
        for (int i = 0; i < n; ++i) {
          hint[i] = loc.locate(path[s][i], hint[i]);
          found += hint[i] >= 0;
        }
      t_walk = std::min(t_walk, seconds(t0));
      t0 = Clock::now();
      for (int s = 0; s < steps; ++s)
        for (int i = 0; i < n; ++i) found_g += loc.locate_global(path[s][i]) >= 0;
      t_glob = std::min(t_glob, seconds(t0));
      double tp = 0;
      for (int s = 0; s < steps; ++s) {
        vtkNew<vtkPolyData> probe;
        vtkNew<vtkPoints> pp;
        for (const auto& p : path[s]) pp->InsertNextPoint(p.data());
        probe->SetPoints(pp);
        vtkNew<vtkProbeFilter> pf;
        pf->SetInputData(probe);
        pf->SetSourceData(ug);
        t0 = Clock::now();
        pf->Update();
        tp += seconds(t0);
        auto* mask = pf->GetOutput()->GetPointData()->GetArray(pf->GetValidPointMaskArrayName());
        for (vtkIdType i = 0; i < mask->GetNumberOfTuples(); ++i) found_p += mask->GetTuple1(i) > 0;
      }
      t_probe = std::min(t_probe, tp);
    }
    std::printf("%-16s %-26s %12.3g %10ld\n", order, "TetLocator cached walk", N / t_walk, found);
    std::printf("%-16s %-26s %12.3g %10ld\n", order, "TetLocator global search", N / t_glob, found_g);
    std::printf("%-16s %-26s %12.3g %10ld\n", order, "vtkProbeFilter", N / t_probe, found_p);
    std::printf(
        "%-16s ratio walk / vtkProbeFilter: %.1f x (goal >= 50); %.2f walk steps per hit, %llu global "
        "fallbacks per pass\n",
        order, t_probe / t_walk,
        static_cast<double>(loc.stats().walk_steps) / std::max<unsigned long long>(1, loc.stats().walk_hits),
        static_cast<unsigned long long>(
            (loc.stats().global_searches - static_cast<unsigned long long>(reps) * n * steps) / reps));
  };
  measure("random");
  // LIGGGHTS keeps its atoms sorted in space (atom_modify sort, bins of half the neighbour
  // cutoff): the same points, ordered by 2 mm bins, as a DEM code hands them to the fix.
  {
    const double bin = 2e-3;
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    auto key = [&](int i) {
      const Vec3& p = path[0][i];
      return std::array<long, 3>{std::lround(std::floor(p[2] / bin)), std::lround(std::floor(p[1] / bin)),
                                 std::lround(std::floor(p[0] / bin))};
    };
    std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
    for (auto& step : path) {
      std::vector<Vec3> sorted(n);
      for (int i = 0; i < n; ++i) sorted[i] = step[order[i]];
      step.swap(sorted);
    }
  }
  measure("sorted (2 mm)");
  std::printf("\n");
  // error vs run time of the interpolation schemes on an analytic field
  auto field = [](const Vec3& p) {
    return Vec3{std::sin(3 * p[0]) * std::cos(2 * p[1]), std::exp(p[2]) * p[0], p[1] * p[1]};
  };
  std::printf("%-8s %6s %12s %14s %12s\n", "scheme", "cells", "max error", "samples/s", "error*time");
  for (int res : {8, 16, 32}) {
    auto bm = std::make_shared<TetMesh>(make_box_mesh({0, 0, 0}, {1, 1, 1}, res, res, res));
    auto fld = std::make_shared<MeshField>();
    for (const auto& p : bm->points) fld->point_U.push_back(field(p));
    std::vector<Vec3> c(bm->n_cells, Vec3{0, 0, 0});
    for (size_t t = 0; t < bm->tets.size(); ++t)
      for (int k = 0; k < 4; ++k) c[bm->tet_cell[t]] = c[bm->tet_cell[t]] + (1.0 / 24) * bm->points[bm->tets[t][k]];
    for (const auto& cc : c) fld->cell_U.push_back(field(cc));
    for (Interpolation s : {Interpolation::Nearest, Interpolation::Cell, Interpolation::Linear}) {
      MeshFieldSampler smp(bm, fld, MrfZone{}, s, FrameOptions{});
      std::mt19937 r2(5);
      std::uniform_real_distribution<double> u(0.02, 0.98);
      std::vector<Vec3> q(100000);
      for (auto& p : q) p = {u(r2), u(r2), u(r2)};
      SampleState st;
      double err = 0;
      const auto t0 = Clock::now();
      Vec3 acc{0, 0, 0};
      for (const auto& p : q) acc = acc + smp.sample(p, 0, st).U;
      const double dt = seconds(t0);
      for (size_t i = 0; i < 2000; ++i) err = std::max(err, norm(smp.sample(q[i], 0, st).U - field(q[i])));
      std::printf("%-8s %6d %12.3e %14.3g %12.3e\n", to_string(s), bm->n_cells, err, q.size() / dt, err * dt);
      if (acc[0] == 12345.678) std::printf("#");
    }
  }
  return 0;
}
