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
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  // restart files: the counters and the previous step's contacts (global and per atom), so
  // that a run continued with read_restart counts as the uninterrupted one
  void write_restart(FILE *) override;
  void restart(char *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

 private:
  std::vector<std::string> wall_ids_;
  std::vector<int> wall_force_fix_;   // indices in modify->fix of the walls' force_<ID> property/atom
  bool initial_count_ = false;        // contacts present at the first setup count as events
  bool primed_ = false;               // the previous-step state exists
  bool have_pairs_ = false;           // a pair style gran is defined: particle-particle contacts counted
  bool counting_ = true;              // this pass counts new contacts as events

  // per atom: the partners (tags) in contact at the previous step, kcap_ slots per atom, and
  // the bit set of walls in contact then; cur_* is this step's scratch, swapped in at the end
  int kcap_ = 16;
  int nmax_ = 0;
  std::vector<int> prev_tag_, prev_n_, cur_tag_, cur_n_;
  // per partner slot: the largest pi delta R* (delta the overlap, R* = r_i r_j / (r_i + r_j)) of
  // that contact so far, times its weight (1/2 for two group atoms: each side holds half)
  std::vector<double> prev_area_, cur_area_;
  std::vector<std::uint32_t> prev_wall_, wall_on_;
  double **counts_ = nullptr;   // per atom: pp events, pw events (array_atom)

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
};

}  // namespace LAMMPS_NS
