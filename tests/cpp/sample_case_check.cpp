// sample_case_check CASE_DIR: samples the case's U (the test writes the analytic field
// U = (1 + 100x - 50y, 20x + 30z, 5 - 10y) into it) at random points inside the mesh with
// each interpolation scheme and prints "scheme max_error rms_error" (m/s).
#include <cmath>
#include <cstdio>
#include <random>

#include "drycoat/openfoam_case.hpp"
#include "drycoat/sampler.hpp"

using namespace drycoat;

static Vec3 analytic(const Vec3& x) { return {1 + 100 * x[0] - 50 * x[1], 20 * x[0] + 30 * x[2], 5 - 10 * x[1]}; }

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  auto f = read_openfoam_case(argv[1]);
  FrameOptions stationary;
  stationary.mode = FrameMode::Stationary;
  std::mt19937 rng(11);
  std::uniform_int_distribution<size_t> pick(0, f.mesh->tets.size() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> pts;
  for (int i = 0; i < 20000; ++i) {
    const auto& t = f.mesh->tets[pick(rng)];
    double b[4] = {u(rng), u(rng), u(rng), u(rng)}, s = b[0] + b[1] + b[2] + b[3];
    Vec3 x{0, 0, 0};
    for (int k = 0; k < 4; ++k) x = x + (b[k] / s) * f.mesh->points[t[k]];
    pts.push_back(x);
  }
  for (Interpolation sch : {Interpolation::Nearest, Interpolation::Cell, Interpolation::Linear}) {
    MeshFieldSampler smp(f.mesh, f.field, f.zone, sch, stationary);
    SampleState st;
    double mx = 0, sq = 0;
    for (const auto& x : pts) {
      const Sample s = smp.sample(x, 0, st);
      if (!s.inside) return 3;
      const double e = norm(s.U - analytic(x));
      mx = std::max(mx, e);
      sq += e * e;
    }
    std::printf("%s %.6g %.6g\n", to_string(sch), mx, std::sqrt(sq / pts.size()));
  }
  return 0;
}
