// drycoat-liggghts: LIGGGHTS with drycoat's fix styles registered.
//
//   mpirun -np N drycoat-liggghts -in in.script [-var name value] [-log file] ...
//
// It is LIGGGHTS' own main() plus one step: adding every fix style listed in fix_styles.h
// to the fix registry (Modify::fix_map). That registry is private; a pointer to it is obtained through an
// explicit template instantiation, where C++ ([temp.explicit]/12) allows naming
// private members. No LIGGGHTS source is changed or rebuilt.
#include <liggghts/input.h>
#include <liggghts/lammps.h>
#include <liggghts/modify.h>
#include <mpi.h>

#include <map>
#include <string>

#include "fix_style_headers.h"   // the header of every style in fix_styles.h (CMakeLists.txt writes it)

namespace {
using FixFactory = LAMMPS_NS::Fix *(*)(LAMMPS_NS::LAMMPS *, int, char **);
using FixMapPtr = std::map<std::string, FixFactory> *LAMMPS_NS::Modify::*;

struct FixMapTag {
  friend FixMapPtr fix_map_member(FixMapTag);
};
template <FixMapPtr M>
struct ExposeFixMap {
  friend FixMapPtr fix_map_member(FixMapTag) { return M; }
};
template struct ExposeFixMap<&LAMMPS_NS::Modify::fix_map>;

template <class T>
LAMMPS_NS::Fix *make_fix(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg) {
  return new T(lmp, narg, arg);
}
}   // namespace

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  auto *lmp = new LAMMPS_NS::LAMMPS(argc, argv, MPI_COMM_WORLD);
  auto &fix_map = *(lmp->modify->*fix_map_member(FixMapTag{}));
#define DRYCOAT_FIX_STYLE(style, Class, stem) fix_map[style] = &make_fix<LAMMPS_NS::Class>;
#include "fix_styles.h"
#undef DRYCOAT_FIX_STYLE
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}
