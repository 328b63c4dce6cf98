// drycoat: the per-atom state of our LIGGGHTS fixes, kept in LIGGGHTS' own fix property/atom
// (FixPropertyAtom) instead of arrays of each fix.
//
// A fix adds in its post_create() a fix property/atom with ID <fix ID>_<name> (group all,
// restart yes, no ghost communication), one value per atom (vector_atom) or several
// (array_atom), with the values a new atom starts with. LIGGGHTS then grows it with the atom
// arrays, copies it when atoms are sorted or deleted, sends it with an atom that moves to
// another rank, sets a created atom's values to the defaults and writes it to restart files.
// After read_restart nothing of it exists until the fix is defined again: its post_create()
// adds the property with the same ID, and Modify::add_fix hands it the values saved under that
// ID and style ("Resetting per-atom state of Fix <fix ID>_<name> Style property/atom").
// The fix deletes it in pre_delete(): at unfix, and when the fix is defined again with the same
// ID, which then starts afresh as before. The pointer stays valid otherwise (LIGGGHTS moves
// Fix pointers, not the fixes); its vector_atom / array_atom is reallocated when the atom
// arrays grow, so a fix reads it from the property each time (or, if the fix shows it as its
// own per-atom output, takes it again in grow_arrays: add_grow_callback()).
#pragma once
#include <liggghts/atom.h>
#include <liggghts/error.h>
#include <liggghts/fix.h>
#include <liggghts/fix_property_atom.h>
#include <liggghts/lammps.h>
#include <liggghts/memory.h>
#include <liggghts/modify.h>

#include <string>
#include <vector>

namespace drycoat_fix {

inline LAMMPS_NS::FixPropertyAtom *add_per_atom(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::Fix *owner, const std::string &name,
                                                const std::vector<const char *> &defaults) {
  const std::string pid = std::string(owner->id) + "_" + name;
  std::vector<const char *> arg = {
      pid.c_str(), "all", "property/atom", pid.c_str(), defaults.size() == 1 ? "scalar" : "vector", "yes", "no", "no"};
  arg.insert(arg.end(), defaults.begin(), defaults.end());
  LAMMPS_NS::FixPropertyAtom *p =
      lmp->modify->add_fix_property_atom(static_cast<int>(arg.size()), const_cast<char **>(arg.data()), owner->style);
  p->set_internal();
  // the fix's own data came from the restart file (Fix::restart) but the property's did not:
  // the file was written by a build that kept the per-atom state in the fix itself. Going on
  // would start it afresh (contact/events would count the contacts going on as new events)
  if (owner->recent_restart && lmp->modify->fix_restart_in_progress() && !lmp->modify->have_restart_data(p))
    lmp->error->all(FLERR, ("fix " + std::string(owner->style) + ": the restart file has fix " + owner->id +
                            "'s global data but not its per-atom state (fix property/atom " + pid +
                            "): it was written by a drycoat build that kept that state in the fix itself; "
                            "continue with that build, or define the fix with another ID to start afresh")
                               .c_str());
  return p;
}

// The owner's callback for atom->grow, after its properties' (so that it runs after theirs):
// there the owner takes their reallocated vector_atom / array_atom as its own output.
// Atom::add_callback registers only the fix under construction, which the owner, defined
// already, no longer is: it is appended here as add_callback does. Atom::delete_callback (by
// ID, in the owner's destructor) and Atom::update_callback (when fixes are deleted) keep it.
inline void add_grow_callback(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::Fix *owner) {
  LAMMPS_NS::Atom *atom = lmp->atom;
  if (atom->nextra_grow == atom->nextra_grow_max) {
    atom->nextra_grow_max += 16;
    lmp->memory->grow(atom->extra_grow, atom->nextra_grow_max, "atom:extra_grow");
  }
  atom->extra_grow[atom->nextra_grow++] = lmp->modify->find_fix(owner->id);
}

// The fix's properties at unfix, or when the fix is replaced by one of the same ID
inline void delete_per_atom(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::Fix *property) {
  if (property && lmp->modify->find_fix(property->id) >= 0) lmp->modify->delete_fix(property->id);
}

}   // namespace drycoat_fix
