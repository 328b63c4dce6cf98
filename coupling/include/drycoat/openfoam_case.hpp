// drycoat: reads a converged OpenFOAM case with VTK's vtkOpenFOAMReader.
//
// Reads the internal mesh and U (cell values and the reader's cell-to-point values) of
// the latest time (or the one asked for), the MRF zone (cellZone, origin, axis, omega)
// from constant/MRFProperties and that zone's cells from constant/polyMesh/cellZones
// (ascii or binary), and the air's density and viscosity from constant/transportProperties
// (rho, and mu = rho nu: the air stage owns them, PHYSICS.md section 2). Needs
// <case>/case.foam (an empty file; written if missing).
#pragma once
#include <memory>
#include <string>

#include "drycoat/drag_law.hpp"
#include "drycoat/tet_mesh.hpp"

namespace drycoat {

struct OpenFoamField {
  std::shared_ptr<TetMesh> mesh;
  std::shared_ptr<MeshField> field;
  MrfZone zone;
  double time = 0;
  std::string zone_name;
  Gas gas;                // rho and mu = rho nu of constant/transportProperties
  bool has_gas = false;   // false if the case records no rho (not written by drycoat's air stage)
};

// time < 0: latest time. Throws std::runtime_error with a clear message.
OpenFoamField read_openfoam_case(const std::string& case_dir, double time = -1);

// Parsers, exposed for tests.
MrfZone parse_mrf_properties(const std::string& text, std::string* zone_name);
std::vector<int> parse_cell_zone(const std::string& file_bytes, const std::string& zone_name);
// rho and nu of a transportProperties text -> Gas{rho, rho nu}; false if either is missing.
bool parse_transport_properties(const std::string& text, Gas* gas);

}   // namespace drycoat
