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
  TetLocator loc(m);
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
  std::vector<int> hint(n, -1);
  long found = 0;
  auto t0 = Clock::now();
  for (int s = 0; s < steps; ++s)
    for (int i = 0; i < n; ++i) {
      hint[i] = loc.locate(path[s][i], hint[i]);
      found += hint[i] >= 0;
    }
  const double t_walk = seconds(t0);
  t0 = Clock::now();
  long found_g = 0;
  for (int s = 0; s < steps; ++s)
    for (int i = 0; i < n; ++i) found_g += loc.locate_global(path[s][i]) >= 0;
  const double t_glob = seconds(t0);

  // vtkProbeFilter on the same mesh (as a vtkUnstructuredGrid of tets with point U)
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
  double t_probe = 0;
  long found_p = 0;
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
    t_probe += seconds(t0);
    auto* mask = pf->GetOutput()->GetPointData()->GetArray(pf->GetValidPointMaskArrayName());
    for (vtkIdType i = 0; i < mask->GetNumberOfTuples(); ++i) found_p += mask->GetTuple1(i) > 0;
  }
  const double N = static_cast<double>(n) * steps;
  std::printf("mesh: %zu tets; %d points x %d steps (moves ~1e-4 m per step)\n", m.tets.size(), n, steps);
  std::printf("%-28s %12s %10s\n", "locator", "points/s", "found");
  std::printf("%-28s %12.3g %10ld\n", "TetLocator cached walk", N / t_walk, found);
  std::printf("%-28s %12.3g %10ld\n", "TetLocator global search", N / t_glob, found_g);
  std::printf("%-28s %12.3g %10ld\n", "vtkProbeFilter", N / t_probe, found_p);
  std::printf("ratio walk / vtkProbeFilter: %.1f x (goal >= 50)\n", t_probe / t_walk);
  std::printf("walk statistics: %.2f steps per hit, %llu global fallbacks\n\n",
              static_cast<double>(loc.stats().walk_steps) / std::max<unsigned long long>(1, loc.stats().walk_hits),
              static_cast<unsigned long long>(loc.stats().global_searches - n * steps));

  // error vs run time of the interpolation schemes on an analytic field
  auto field = [](const Vec3& p) { return Vec3{std::sin(3 * p[0]) * std::cos(2 * p[1]), std::exp(p[2]) * p[0], p[1] * p[1]}; };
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
      t0 = Clock::now();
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
