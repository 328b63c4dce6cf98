#include "drycoat/openfoam_case.hpp"

#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkCompositeDataIterator.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkOpenFOAMReader.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include <sys/stat.h>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace drycoat {

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

std::string strip_comments(const std::string& t) {
  std::string o;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t.compare(i, 2, "//") == 0) {
      while (i < t.size() && t[i] != '\n') ++i;
      o += '\n';
    } else if (t.compare(i, 2, "/*") == 0) {
      size_t e = t.find("*/", i + 2);
      i = (e == std::string::npos) ? t.size() : e + 1;
    } else {
      o += t[i];
    }
  }
  return o;
}

// value text of "key ...;" after position pos
bool entry(const std::string& t, const std::string& key, std::string& value) {
  size_t p = 0;
  while ((p = t.find(key, p)) != std::string::npos) {
    const bool left = p == 0 || std::isspace(static_cast<unsigned char>(t[p - 1])) || t[p - 1] == '{';
    const size_t q = p + key.size();
    if (left && q < t.size() && std::isspace(static_cast<unsigned char>(t[q]))) {
      const size_t e = t.find(';', q);
      value = t.substr(q, e - q);
      return true;
    }
    p = q;
  }
  return false;
}

Vec3 parse_vec(const std::string& v, const std::string& what) {
  Vec3 r;
  std::string s = v;
  for (auto& c : s)
    if (c == '(' || c == ')') c = ' ';
  std::istringstream in(s);
  if (!(in >> r[0] >> r[1] >> r[2])) throw std::runtime_error("MRFProperties: cannot read " + what + " '" + v + "'");
  return r;
}

}   // namespace

MrfZone parse_mrf_properties(const std::string& text, std::string* zone_name) {
  const std::string t = strip_comments(text);
  MrfZone z;
  std::string v;
  if (!entry(t, "cellZone", v)) return z;
  std::istringstream(v) >> *zone_name;
  if (entry(t, "active", v) && (v.find("no") != std::string::npos || v.find("false") != std::string::npos)) return z;
  z.present = true;
  if (!entry(t, "origin", v)) throw std::runtime_error("MRFProperties: no origin");
  z.origin = parse_vec(v, "origin");
  if (!entry(t, "axis", v)) throw std::runtime_error("MRFProperties: no axis");
  z.axis = parse_vec(v, "axis");
  const double n = norm(z.axis);
  if (n == 0) throw std::runtime_error("MRFProperties: zero axis");
  z.axis = (1.0 / n) * z.axis;
  if (entry(t, "omega", v)) {
    z.omega = std::stod(v);
  } else if (entry(t, "rpm", v)) {
    z.omega = std::stod(v) * 2 * M_PI / 60;
  } else {
    throw std::runtime_error("MRFProperties: neither omega nor rpm");
  }
  return z;
}

// The continuous phase's sub-dictionary of a two-phase (drift-flux) transportProperties,
// "phases (dispersed continuous);" -> the text between the braces of "continuous { ... }";
// the whole text for a single-phase file (no phases entry).
static std::string continuous_phase(const std::string& t) {
  std::string v;
  if (!entry(t, "phases", v)) return t;
  for (auto& c : v)
    if (c == '(' || c == ')') c = ' ';
  std::istringstream in(v);
  std::string dispersed, continuous;
  if (!(in >> dispersed >> continuous))
    throw std::runtime_error("transportProperties: cannot read phases '" + v + "'");
  size_t p = 0;
  while ((p = t.find(continuous, p)) != std::string::npos) {
    const bool left = p == 0 || std::isspace(static_cast<unsigned char>(t[p - 1]));
    size_t q = p + continuous.size();
    while (q < t.size() && std::isspace(static_cast<unsigned char>(t[q]))) ++q;
    if (left && q < t.size() && t[q] == '{') {
      int depth = 0;
      for (size_t e = q; e < t.size(); ++e) {
        depth += t[e] == '{' ? 1 : t[e] == '}' ? -1 : 0;
        if (depth == 0) return t.substr(q + 1, e - q - 1);
      }
      break;
    }
    p += continuous.size();
  }
  throw std::runtime_error("transportProperties: phases (" + dispersed + " " + continuous + ") but no '" + continuous +
                           "' sub-dictionary");
}

bool parse_transport_properties(const std::string& text, Gas* gas) {
  const std::string t = continuous_phase(strip_comments(text));
  std::string v_rho, v_nu;
  if (!entry(t, "rho", v_rho) || !entry(t, "nu", v_nu)) return false;
  // the value is the last word: "1.2" or "[1 -3 0 0 0 0 0] 1.2" (with dimensions)
  auto last_number = [](std::string v, const char* what) {
    v.erase(v.find_last_not_of(" \t\r\n") + 1);   // "nu 1.5e-05 ;": blanks before the ';'
    std::istringstream in(v.substr(v.find_last_of(" ]\t") == std::string::npos ? 0 : v.find_last_of(" ]\t") + 1));
    double x;
    if (!(in >> x)) throw std::runtime_error(std::string("transportProperties: cannot read ") + what + " '" + v + "'");
    return x;
  };
  gas->rho = last_number(v_rho, "rho");
  gas->mu = gas->rho * last_number(v_nu, "nu");
  return true;
}

std::vector<int> parse_cell_zone(const std::string& bytes, const std::string& name) {
  const bool binary = bytes.find("format      binary") != std::string::npos ||
                      bytes.find("format binary") != std::string::npos;
  const bool label64 = bytes.find("label=64") != std::string::npos;
  size_t p = 0;
  // the zone's name is followed by '{' ... cellLabels List<label> N ( ... )
  while ((p = bytes.find(name, p)) != std::string::npos) {
    size_t q = p + name.size();
    while (q < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[q]))) ++q;
    if (q < bytes.size() && bytes[q] == '{') break;
    p = q;
  }
  if (p == std::string::npos) throw std::runtime_error("cellZones: zone '" + name + "' not found");
  size_t c = bytes.find("cellLabels", p);
  if (c == std::string::npos) throw std::runtime_error("cellZones: no cellLabels for " + name);
  c = bytes.find("List<label>", c) + std::strlen("List<label>");
  while (std::isspace(static_cast<unsigned char>(bytes[c]))) ++c;
  std::vector<int> out;
  if (bytes[c] == '0' && bytes.compare(c, 2, "0(") == 0) return out;
  size_t e;
  const long n = std::stol(bytes.substr(c, 32), &e);
  c += e;
  while (std::isspace(static_cast<unsigned char>(bytes[c]))) ++c;
  if (bytes[c] == '{') {   // uniform list N{value}
    const long v = std::stol(bytes.substr(c + 1, 32));
    out.assign(n, static_cast<int>(v));
    return out;
  }
  if (bytes[c] != '(') throw std::runtime_error("cellZones: malformed list for " + name);
  ++c;
  out.resize(n);
  if (binary) {
    const size_t w = label64 ? 8 : 4;
    if (c + n * w > bytes.size()) throw std::runtime_error("cellZones: truncated binary list");
    for (long i = 0; i < n; ++i) {
      if (label64) {
        int64_t v;
        std::memcpy(&v, bytes.data() + c + i * w, 8);
        out[i] = static_cast<int>(v);
      } else {
        int32_t v;
        std::memcpy(&v, bytes.data() + c + i * w, 4);
        out[i] = v;
      }
    }
  } else {
    std::istringstream in(bytes.substr(c));
    for (long i = 0; i < n; ++i)
      if (!(in >> out[i])) throw std::runtime_error("cellZones: short ascii list");
  }
  return out;
}

OpenFoamField read_openfoam_case(const std::string& case_dir, double time) {
  if (!exists(case_dir + "/constant/polyMesh/points") && !exists(case_dir + "/constant/polyMesh/points.gz"))
    throw std::runtime_error("field " + case_dir + ": not an OpenFOAM case (no constant/polyMesh/points)");
  const std::string foam = case_dir + "/case.foam";
  if (!exists(foam)) std::ofstream(foam).close();
  vtkNew<vtkOpenFOAMReader> r;
  r->SetFileName(foam.c_str());
  r->UpdateInformation();
  r->EnableAllCellArrays();
  r->EnableAllPointArrays();
  r->DisableAllPatchArrays();
  r->SetPatchArrayStatus("internalMesh", 1);
  r->CreateCellToPointOn();
  r->DecomposePolyhedraOn();
  r->ReadZonesOff();
  vtkDoubleArray* times = r->GetTimeValues();
  if (!times || times->GetNumberOfTuples() == 0)
    throw std::runtime_error("field " + case_dir + ": no time directories");
  double t = times->GetValue(times->GetNumberOfTuples() - 1);
  if (time >= 0) {
    bool found = false;
    for (vtkIdType i = 0; i < times->GetNumberOfTuples(); ++i)
      if (std::abs(times->GetValue(i) - time) < 1e-9 * std::max(1.0, time)) t = times->GetValue(i), found = true;
    if (!found) throw std::runtime_error("field " + case_dir + ": no time " + std::to_string(time));
  }
  r->UpdateTimeStep(t);
  r->Update();
  vtkUnstructuredGrid* grid = nullptr;
  auto iter = vtkSmartPointer<vtkCompositeDataIterator>::Take(r->GetOutput()->NewIterator());
  for (iter->InitTraversal(); !iter->IsDoneWithTraversal(); iter->GoToNextItem()) {
    grid = vtkUnstructuredGrid::SafeDownCast(iter->GetCurrentDataObject());
    if (grid) break;
  }
  if (!grid) throw std::runtime_error("field " + case_dir + ": no internal mesh");
  vtkDataArray* cu = grid->GetCellData()->GetArray("U");
  vtkDataArray* pu = grid->GetPointData()->GetArray("U");
  if (!cu || !pu) throw std::runtime_error("field " + case_dir + ": no U at time " + std::to_string(t));

  OpenFoamField out;
  out.time = t;
  out.mesh = std::make_shared<TetMesh>();
  out.field = std::make_shared<MeshField>();
  TetMesh& m = *out.mesh;
  MeshField& f = *out.field;
  const vtkIdType np = grid->GetNumberOfPoints(), nc = grid->GetNumberOfCells();
  m.points.resize(np);
  f.point_U.resize(np);
  for (vtkIdType i = 0; i < np; ++i) {
    grid->GetPoint(i, m.points[i].data());
    pu->GetTuple(i, f.point_U[i].data());
  }
  // Decomposed polyhedra add cells at the end; their parent is in "CellId" when present.
  vtkDataArray* parent = grid->GetCellData()->GetArray("CellId");
  f.cell_U.resize(nc);
  vtkNew<vtkIdList> ids;
  vtkNew<vtkPoints> pts;
  for (vtkIdType c = 0; c < nc; ++c) {
    cu->GetTuple(c, f.cell_U[c].data());
    vtkCell* cell = grid->GetCell(c);
    if (cell->GetCellType() == VTK_TETRA) {
      m.tets.push_back({static_cast<int>(cell->GetPointId(0)), static_cast<int>(cell->GetPointId(1)),
                        static_cast<int>(cell->GetPointId(2)), static_cast<int>(cell->GetPointId(3))});
      m.tet_cell.push_back(static_cast<int>(c));
    } else {
      cell->Triangulate(0, ids, pts);   // ids: global point ids, 4 per tet
      for (vtkIdType k = 0; k + 3 < ids->GetNumberOfIds(); k += 4) {
        const std::array<int, 4> t{static_cast<int>(ids->GetId(k)), static_cast<int>(ids->GetId(k + 1)),
                                   static_cast<int>(ids->GetId(k + 2)), static_cast<int>(ids->GetId(k + 3))};
        // a split hex of a castellated mesh (a refinement interface: points in the middle of
        // its faces) triangulates into some flat tets of four coplanar points; they hold no
        // volume and are left out (a point on them lies in a neighbouring tet)
        const Vec3 p0 = m.points[t[0]], a = m.points[t[1]] - p0, b = m.points[t[2]] - p0, e = m.points[t[3]] - p0;
        const double l = std::max({norm(a), norm(b), norm(e)});
        if (std::abs(dot(a, cross(b, e))) <= 1e-9 * l * l * l) continue;
        m.tets.push_back(t);
        m.tet_cell.push_back(static_cast<int>(c));
      }
    }
  }
  m.n_cells = static_cast<int>(nc);

  const std::string tp = case_dir + "/constant/transportProperties";
  if (exists(tp)) out.has_gas = parse_transport_properties(slurp(tp), &out.gas);
  const std::string mrf = case_dir + "/constant/MRFProperties";
  if (exists(mrf)) {
    out.zone = parse_mrf_properties(slurp(mrf), &out.zone_name);
    if (out.zone.present) {
      const std::string zf = case_dir + "/constant/polyMesh/cellZones";
      if (!exists(zf))
        throw std::runtime_error("field " + case_dir + ": MRF zone " + out.zone_name + " but no cellZones");
      const auto cells = parse_cell_zone(slurp(zf), out.zone_name);
      f.cell_in_zone.assign(nc, 0);
      // polyhedra decomposed by VTK come after the original cells: map through CellId
      std::vector<char> orig(nc, 0);
      for (int c : cells) {
        if (c < 0 || c >= nc) throw std::runtime_error("cellZones: cell index out of range");
        orig[c] = 1;
      }
      for (vtkIdType c = 0; c < nc; ++c) {
        const vtkIdType o = parent ? static_cast<vtkIdType>(parent->GetTuple1(c)) : c;
        f.cell_in_zone[c] = (o >= 0 && o < nc) ? orig[o] : 0;
      }
    }
  }
  return out;
}

}   // namespace drycoat
