// Interpolation orders, the MRF frame transform, the sector variant and the OpenFOAM
// file parsers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "drycoat/openfoam_case.hpp"
#include "drycoat/sampler.hpp"

using namespace drycoat;

namespace {
using Fn = Vec3 (*)(const Vec3&);


std::shared_ptr<MeshField> sample_field(const TetMesh& m, Fn f, bool all_in_zone) {
  auto fld = std::make_shared<MeshField>();
  for (const auto& p : m.points) fld->point_U.push_back(f(p));
  fld->cell_U.resize(m.n_cells);
  // cell centres: average of tets (6 equal-volume tets per hex)
  std::vector<Vec3> c(m.n_cells, Vec3{0, 0, 0});
  for (size_t t = 0; t < m.tets.size(); ++t)
    for (int k = 0; k < 4; ++k) c[m.tet_cell[t]] = c[m.tet_cell[t]] + (1.0 / 24) * m.points[m.tets[t][k]];
  for (int i = 0; i < m.n_cells; ++i) fld->cell_U[i] = f(c[i]);
  fld->cell_in_zone.assign(m.n_cells, all_in_zone ? 1 : 0);
  return fld;
}

Vec3 linear_field(const Vec3& x) { return {1 + 2 * x[0] - x[1], 0.5 * x[2] - 3 * x[0], x[0] + x[1] + x[2]}; }
Vec3 smooth_field(const Vec3& x) {
  return {std::sin(3 * x[0]) * std::cos(2 * x[1]), std::exp(x[2]) * x[0], x[1] * x[1]};
}
// not axisymmetric, so a wrong frame transform shows
Vec3 swirl_field(const Vec3& x) { return {-x[1] + 0.3 * x[0] * x[0], x[0] + 0.2 * x[1], 0.1 * x[0]}; }
// six-fold symmetric in the rotor frame: u = R(theta) f(r) with f depending on cos(6 theta)
Vec3 six_fold(const Vec3& x) {
  const double r = std::hypot(x[0], x[1]), th = std::atan2(x[1], x[0]);
  const double ur = 0.2 * std::cos(6 * th) * r, ut = r * (1 + 0.1 * std::sin(6 * th));
  return {ur * std::cos(th) - ut * std::sin(th), ur * std::sin(th) + ut * std::cos(th), 0.0};
}

double max_error(Interpolation s, int n, Fn f) {
  auto m = std::make_shared<TetMesh>(make_box_mesh({0, 0, 0}, {1, 1, 1}, n, n, n));
  MeshFieldSampler smp(m, sample_field(*m, f, false), MrfZone{}, s, FrameOptions{});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  double e = 0;
  SampleState st;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 x{u(rng), u(rng), u(rng)};
    const Sample sm = smp.sample(x, 0, st);
    EXPECT_TRUE(sm.inside);
    e = std::max(e, norm(sm.U - f(x)));
  }
  return e;
}
}   // namespace

TEST(Interpolation, LinearReproducesLinearFieldExactly) {
  EXPECT_LT(max_error(Interpolation::Linear, 5, linear_field), 1e-12);
  EXPECT_GT(max_error(Interpolation::Cell, 5, linear_field), 1e-2);
  EXPECT_GT(max_error(Interpolation::Nearest, 5, linear_field), 1e-2);
}

TEST(Interpolation, ObservedOrders) {
  // error ratio on halving h: 4 for second order, 2 for first order
  const double l1 = max_error(Interpolation::Linear, 8, smooth_field),
               l2 = max_error(Interpolation::Linear, 16, smooth_field);
  const double c1 = max_error(Interpolation::Cell, 8, smooth_field),
               c2 = max_error(Interpolation::Cell, 16, smooth_field);
  const double n1 = max_error(Interpolation::Nearest, 8, smooth_field),
               n2 = max_error(Interpolation::Nearest, 16, smooth_field);
  EXPECT_GT(std::log2(l1 / l2), 1.7);
  EXPECT_NEAR(std::log2(c1 / c2), 1.0, 0.3);
  EXPECT_NEAR(std::log2(n1 / n2), 1.0, 0.3);
}

TEST(Frame, RotatingFieldSampledConsistentlyAtAllTimes) {
  // the frozen field, carried round with the rotor, must satisfy
  // U(R(a) x0, t) = R(a) U_f(x0), a = omega t
  auto m = std::make_shared<TetMesh>(make_box_mesh({-1, -1, 0}, {1, 1, 0.2}, 40, 40, 2));
  MrfZone z;
  z.present = true;
  z.omega = 523.6;   // 5000 rpm
  MeshFieldSampler smp(m, sample_field(*m, swirl_field, true), z, Interpolation::Linear, FrameOptions{});
  SampleState st;
  const Vec3 x0{0.3, -0.2, 0.1};
  const Vec3 ez{0, 0, 1};
  for (double t : {0.0, 1e-4, 7.3e-4, 3e-3, 0.1}) {
    const double a = z.omega * t;
    const Sample s = smp.sample(rotate(x0, ez, a), t, st);
    ASSERT_TRUE(s.inside);
    const Vec3 expect = rotate(swirl_field(x0), ez, a);
    EXPECT_NEAR(norm(s.U - expect), 0.0, 0.02) << "t=" << t;   // only interpolation error remains
  }
  // a point seen in the same rotor-frame place gives the same rotor-frame velocity
  const Sample s1 = smp.sample(rotate(x0, ez, 1.0), 1.0 / z.omega, st);
  const Sample s2 = smp.sample(rotate(x0, ez, 2.5), 2.5 / z.omega, st);
  EXPECT_NEAR(norm(rotate(s1.U, ez, -1.0) - rotate(s2.U, ez, -2.5)), 0.0, 1e-9);
}

// A box mesh with a "blade" cut out: the tets whose centroid lies in the slab
// x > 0.2, |y| < 0.1 (a blade along +x at t = 0), as gmsh leaves the CFD rotor.
std::shared_ptr<TetMesh> mesh_with_blade_hole() {
  TetMesh full = make_box_mesh({-1, -1, 0}, {1, 1, 0.2}, 40, 40, 2);
  auto m = std::make_shared<TetMesh>();
  m->points = full.points;
  m->n_cells = full.n_cells;
  for (size_t t = 0; t < full.tets.size(); ++t) {
    Vec3 c{0, 0, 0};
    for (int k = 0; k < 4; ++k) c = c + 0.25 * full.points[full.tets[t][k]];
    if (c[0] > 0.2 && std::abs(c[1]) < 0.1) continue;
    m->tets.push_back(full.tets[t]);
    m->tet_cell.push_back(full.tet_cell[t]);
  }
  return m;
}

TEST(Frame, ParticleOverAFrozenBladeHoleGetsTheRotorFrameField) {
  // At a = 90 deg the DEM blade points along +y. A particle at (0.6, 0, 0.1) is in air
  // (the blade has turned away) although the CFD mesh has its frozen blade there: it must
  // get the rotated field of its rotor-frame place (0, -0.6, 0.1), from a fresh cache and
  // from one that says it was outside the zone last step.
  auto m = mesh_with_blade_hole();
  MrfZone z;
  z.present = true;
  z.omega = 100;
  MeshFieldSampler smp(m, sample_field(*m, swirl_field, true), z, Interpolation::Linear, FrameOptions{});
  const double t = M_PI / 2 / z.omega;
  const Vec3 ez{0, 0, 1}, x{0.6, 0.0, 0.1};
  const Vec3 expect = rotate(swirl_field({0.0, -0.6, 0.1}), ez, M_PI / 2);
  for (bool cached_in_zone : {false, true}) {
    SampleState st;
    st.in_zone = cached_in_zone;
    const Sample s = smp.sample(x, t, st);
    ASSERT_TRUE(s.inside) << "cache in_zone=" << cached_in_zone;
    EXPECT_NEAR(norm(s.U - expect), 0.0, 0.02) << "cache in_zone=" << cached_in_zone;
    EXPECT_TRUE(st.in_zone);
  }
}

TEST(Frame, ParticleInsideTheTurningBladeIsOutsideTheField) {
  // At a = 90 deg the point (0, 0.6, 0.1) is inside the DEM blade; its rotor-frame place
  // (0.6, 0, 0.1) is the CFD blade's hole. No air there: reported outside, zero velocity,
  // not the frozen lab-frame value of (0, 0.6, 0.1).
  auto m = mesh_with_blade_hole();
  MrfZone z;
  z.present = true;
  z.omega = 100;
  MeshFieldSampler smp(m, sample_field(*m, swirl_field, true), z, Interpolation::Linear, FrameOptions{});
  const double t = M_PI / 2 / z.omega;
  for (bool cached_in_zone : {false, true}) {
    SampleState st;
    st.in_zone = cached_in_zone;
    const Sample s = smp.sample({0.0, 0.6, 0.1}, t, st);
    EXPECT_FALSE(s.inside) << "cache in_zone=" << cached_in_zone;
    EXPECT_EQ(norm(s.U), 0.0);
  }
}

TEST(Frame, LeavingTheZoneForAStatorCellKeepsTheDrag) {
  // zone: the cells within r < 0.7 (a body of revolution); the blade hole reaches beyond
  // it. A particle cached in the zone now sits at (0, 0.8) at a = 90 deg: a stator cell in
  // the lab, while its rotor-frame place (0.8, 0) is the blade hole. It must get the
  // stator field at its lab position, not "outside".
  auto m = mesh_with_blade_hole();
  auto fld = sample_field(*m, swirl_field, false);
  for (size_t t = 0; t < m->tets.size(); ++t) {
    Vec3 c{0, 0, 0};
    for (int k = 0; k < 4; ++k) c = c + 0.25 * m->points[m->tets[t][k]];
    if (std::hypot(c[0], c[1]) < 0.7) fld->cell_in_zone[m->tet_cell[t]] = 1;
  }
  MrfZone z;
  z.present = true;
  z.omega = 100;
  MeshFieldSampler smp(m, fld, z, Interpolation::Linear, FrameOptions{});
  SampleState st;
  st.in_zone = true;
  const Sample s = smp.sample({0.0, 0.8, 0.1}, M_PI / 2 / z.omega, st);
  ASSERT_TRUE(s.inside);
  EXPECT_FALSE(s.in_zone);
  EXPECT_NEAR(norm(s.U - swirl_field({0.0, 0.8, 0.1})), 0.0, 0.02);
}

TEST(Frame, StationaryIgnoresRotation) {
  auto m = std::make_shared<TetMesh>(make_box_mesh({-1, -1, 0}, {1, 1, 0.2}, 10, 10, 1));
  MrfZone z;
  z.present = true;
  z.omega = 100;
  FrameOptions f;
  f.mode = FrameMode::Stationary;
  MeshFieldSampler smp(m, sample_field(*m, linear_field, true), z, Interpolation::Linear, f);
  SampleState st;
  EXPECT_NEAR(norm(smp.sample({0.2, 0.1, 0.1}, 0.37, st).U - linear_field({0.2, 0.1, 0.1})), 0.0, 1e-12);
}

TEST(Frame, SectorEqualsFullFieldForSixFoldSymmetry) {
  auto m = std::make_shared<TetMesh>(make_box_mesh({-1, -1, 0}, {1, 1, 0.1}, 60, 60, 1));
  MrfZone z;
  z.present = true;
  z.omega = 50;
  FrameOptions full, sector;
  sector.mode = FrameMode::Sector;
  MeshFieldSampler a(m, sample_field(*m, six_fold, true), z, Interpolation::Linear, full);
  MeshFieldSampler b(m, sample_field(*m, six_fold, true), z, Interpolation::Linear, sector);
  SampleState sa, sb;
  for (double th = 0.1; th < 6.2; th += 0.37) {
    const Vec3 x{0.6 * std::cos(th), 0.6 * std::sin(th), 0.05};
    const Sample ua = a.sample(x, 0.013, sa), ub = b.sample(x, 0.013, sb);
    ASSERT_TRUE(ua.inside && ub.inside);
    EXPECT_NEAR(norm(ua.U - ub.U), 0.0, 0.02 * norm(ua.U)) << "theta=" << th;
  }
}

TEST(Sampler, PointsOutsideMeshReported) {
  auto m = std::make_shared<TetMesh>(make_box_mesh({0, 0, 0}, {1, 1, 1}, 3, 3, 3));
  MeshFieldSampler smp(m, sample_field(*m, linear_field, false), MrfZone{}, Interpolation::Linear, FrameOptions{});
  SampleState st;
  const Sample s = smp.sample({2, 2, 2}, 0, st);
  EXPECT_FALSE(s.inside);
  EXPECT_EQ(norm(s.U), 0.0);
}

TEST(OpenFoamParsers, MrfProperties) {
  const std::string t =
      "FoamFile { version 2.0; }\n// comment\nMRF1\n{\n    cellZone    rotor_zone;\n    active      yes;\n"
      "    nonRotatingPatches (a b);\n    origin      (0 0 0.01);\n    axis        (0 0 2);\n"
      "    omega       523.6;   // rad/s\n}\n";
  std::string name;
  const MrfZone z = parse_mrf_properties(t, &name);
  EXPECT_TRUE(z.present);
  EXPECT_EQ(name, "rotor_zone");
  EXPECT_DOUBLE_EQ(z.axis[2], 1.0);
  EXPECT_DOUBLE_EQ(z.origin[2], 0.01);
  EXPECT_DOUBLE_EQ(z.omega, 523.6);
  std::string n2;
  EXPECT_NEAR(parse_mrf_properties("MRF1 { cellZone r; origin (0 0 0); axis (0 0 1); rpm 60; }", &n2).omega, 2 * M_PI,
              1e-12);
}

TEST(OpenFoamParsers, CellZonesAsciiAndBinary) {
  const std::string ascii =
      "FoamFile\n{\n    format      ascii;\n}\n2\n(\nstator_zone\n{\n    type cellZone;\ncellLabels      List<label> "
      "3(0 1 2);\n}\nrotor_zone\n{\n    type cellZone;\ncellLabels      List<label> 4\n(\n5\n6\n7\n9\n)\n;\n}\n)\n";
  EXPECT_EQ(parse_cell_zone(ascii, "rotor_zone"), (std::vector<int>{5, 6, 7, 9}));
  EXPECT_EQ(parse_cell_zone(ascii, "stator_zone"), (std::vector<int>{0, 1, 2}));
  std::string bin =
      "FoamFile\n{\n    format      binary;\n    arch \"LSB;label=32;scalar=64\";\n}\n1\n(\nrotor_zone\n{\n"
      "cellLabels      List<label> 3(";
  const int32_t v[3] = {4, 40, 400};
  bin.append(reinterpret_cast<const char*>(v), sizeof v);
  bin += ");\n}\n)\n";
  EXPECT_EQ(parse_cell_zone(bin, "rotor_zone"), (std::vector<int>{4, 40, 400}));
  EXPECT_THROW(parse_cell_zone(ascii, "nozone"), std::runtime_error);
}

TEST(OpenFoamParsers, TransportPropertiesGiveRhoAndMu) {
  Gas g;
  ASSERT_TRUE(
      parse_transport_properties("FoamFile { object transportProperties; }\n// air\ntransportModel  Newtonian;\n"
                                 "nu              1.5e-05;\nrho             1.2;\n",
                                 &g));
  EXPECT_DOUBLE_EQ(g.rho, 1.2);
  EXPECT_NEAR(g.mu, 1.8e-5, 1e-18);
  ASSERT_TRUE(parse_transport_properties("nu [0 2 -1 0 0 0 0] 1e-6 ;\nrho [1 -3 0 0 0 0 0] 1000\t;\n", &g));
  EXPECT_NEAR(g.mu, 1e-3, 1e-15);
  EXPECT_FALSE(parse_transport_properties("transportModel Newtonian;\nnu 1.5e-05;\n", &g));
  // a drift-flux mixture (driftFluxFoam): the continuous phase's (the air's) rho and nu, not the
  // particles' rho that comes first in the file
  const std::string drift =
      "phases (particles air);\nparticles\n{\n    transportModel  plastic;\n    \"(plastic|BinghamPlastic)Coeffs\"\n"
      "    {\n        coeff 0; exponent 1; muMax 1;\n    }\n    rho         2330;\n}\nair\n{\n    transportModel  Newtonian;\n"
      "    nu              1.5e-05;   // m2/s\n    rho             1.2;\n}\nrelativeVelocityModel simple;\n";
  ASSERT_TRUE(parse_transport_properties(drift, &g));
  EXPECT_DOUBLE_EQ(g.rho, 1.2);
  EXPECT_NEAR(g.mu, 1.8e-5, 1e-18);
  EXPECT_THROW(parse_transport_properties("phases (particles gas);\nparticles { rho 2330; }\n", &g),
               std::runtime_error);
}
