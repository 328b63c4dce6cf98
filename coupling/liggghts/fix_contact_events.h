// drycoat: LIGGGHTS fix contact/events -- collision events (contacts that begin) and
// contact-steps, particle-particle and particle-wall, cumulative and per particle.
// Documentation: coupling/liggghts/fix_contact_events.md
//
//   fix ID group contact/events [walls WALL_ID ...] [initial skip|count]
//
// particle-particle: from the pair style's neighbour list, contact = |x_i - x_j| < r_i + r_j
// (the test pair gran applies); an event = a pair in contact now that was not at the previous
// step (the partners' tags of the previous step are kept per atom).
// particle-wall: wall/gran fixes defined with store_force yes; an atom is in contact with wall k
// when its stored force from k (fix property/atom force_<k>) is non-zero; an event = that turns on.
#pragma once
#include <liggghts/fix.h>

#include <cstdint>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixContactEvents : public Fix {
 public:
  FixContactEvents(class LAMMPS *, int, char **);
  ~FixContactEvents() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  void post_run() override;
  double compute_vector(int) override;
  // the per-atom counts and previous step's contacts: fix property/atom (per_atom.h)
  void post_create() override;
  void pre_delete(bool) override;
  void grow_arrays(int) override;
  // restart files: the counters (global; the per-atom state: its properties'), so that a run
  // continued with read_restart counts as the uninterrupted one
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  std::vector<std::string> wall_ids_;
  std::vector<int> wall_force_fix_;   // indices in modify->fix of the walls' force_<ID> property/atom
  bool initial_count_ = false;        // contacts present at the first setup count as events
  bool primed_ = false;               // the previous-step state exists
  bool have_pairs_ = false;           // a pair style gran is defined: particle-particle contacts counted
  bool counting_ = true;              // this pass counts new contacts as events

  // Per atom, in fix property/atom (per_atom.h; integers in doubles, exact to 2^53):
  // state_ (<ID>_events): pp events, pw events, the contact area of its ended pp contacts (the
  // first 3 columns: this fix's array_atom), the bit set of walls in contact at the previous
  // step and the number of partners (particles in contact) then;
  // partners_ (<ID>_partners1, 2, ...): kSlots of those partners each, k in block k / kSlots:
  // their tags, then the largest contact area of each contact so far (count()) times its
  // weight (1/2 for two group atoms: each side holds half). A block is added, on every rank,
  // when a particle has more partners than the blocks hold: there are as many as
  // max_partners_ needs, which the restart data keeps.
  static constexpr int kSlots = 10;   // 20 values: fix property/atom warns above 20
  enum { kPpEvents, kPwEvents, kArea, kWalls, kPartners, kStateValues };
  class FixPropertyAtom *state_ = nullptr;
  std::vector<class FixPropertyAtom *> partners_;
  // this step's partners (kcap_ slots per local atom): count()'s scratch,
  // the partners copied into the properties at its end
  int kcap_ = 16;
  std::vector<int> cur_tag_, cur_n_;
  std::vector<double> cur_area_;

  // the output vector's values on this rank (pp/pw events this step, cumulative events,
  // cumulative contact-steps, contacts now, the contact area of the pp contacts that ended)
  // and their sum over the ranks, made when asked for
  static constexpr int kValues = 9;
  double local_[kValues] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  double global_[kValues] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  bool reduced_ = false;
  // run bookkeeping, for the summary line
  double run0_[kValues] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  bigint run_first_step_ = 0;
  double fix_time_ = 0, run_start_ = 0;
  int max_partners_ = 0;

  void reduce();
  std::string wall_list() const;

  void find_walls(bool constructor);
  void count(bool is_step);
  void add_partner(int a, int other_tag, bool other_in_group, double area, double &now, double &fresh);
  void widen(int kcap);
  void add_block();
};

}   // namespace LAMMPS_NS
