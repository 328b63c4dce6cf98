// wall_values_check CASE_DIR MESH_DIR: what the field reader gives at the nodes of the
// walls. The nodes of rotor.stl and chamber.stl (the same gmsh nodes as the CFD mesh's
// boundary) are matched to the case's points; prints per wall
//   "<wall> <nodes matched> <mean |U_node - U_wall|> <mean |U_wall|>"
// with U_wall = omega x r on the rotor (absolute frame, omega from MRFProperties) and 0
// on the stationary chamber and pipe walls (no slip).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <tuple>

#include "drycoat/openfoam_case.hpp"

using namespace drycoat;

static std::vector<Vec3> stl_vertices(const std::string& path) {
  std::ifstream f(path);
  std::vector<Vec3> v;
  std::string w;
  while (f >> w)
    if (w == "vertex") {
      Vec3 x;
      f >> x[0] >> x[1] >> x[2];
      v.push_back(x);
    }
  return v;
}

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const auto f = read_openfoam_case(argv[1]);
  auto key = [](const Vec3& x) {
    return std::make_tuple(std::lround(x[0] * 1e7), std::lround(x[1] * 1e7), std::lround(x[2] * 1e7));
  };
  std::map<std::tuple<long, long, long>, size_t> index;
  for (size_t i = 0; i < f.mesh->points.size(); ++i) index[key(f.mesh->points[i])] = i;
  for (const std::string wall : {"rotor", "chamber"}) {
    double dev = 0, ref = 0;
    int n = 0;
    for (const auto& x : stl_vertices(std::string(argv[2]) + "/" + wall + ".stl")) {
      const auto it = index.find(key(x));
      if (it == index.end()) continue;
      const Vec3 u = f.field->point_U[it->second];
      const Vec3 r = x - f.zone.origin;
      const Vec3 uw = wall == "rotor" ? f.zone.omega * cross(f.zone.axis, r) : Vec3{0, 0, 0};
      dev += norm(u - uw);
      ref += norm(uw);
      ++n;
    }
    if (n == 0) return 3;
    std::printf("%s %d %.6g %.6g\n", wall.c_str(), n, dev / n, ref / n);
  }
  return 0;
}
