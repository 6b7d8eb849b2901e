/* -*- c++ -*- ----------------------------------------------------------
   fix abrasive/wear: bran removal from spherical grains sliding on abrasive mesh walls
   (the disk and cups of a TADD) and on each other. Grains shrink at constant density.
   Doc page: fix_abrasion/doc/fix_abrasive_wear.txt
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(abrasive/wear,FixAbrasiveWear)

#else

#ifndef LMP_FIX_ABRASIVE_WEAR_H
#define LMP_FIX_ABRASIVE_WEAR_H

#include <string>
#include <vector>
#include "fix.h"
#include "abrasion_law.h"
#include "contact_loads.h"
#include "fix_args.h"
#include "contact_walk.h"
#include "wear_materials.h"
#include "wear_options.h"
#include "wear_outputs.h"

namespace LAMMPS_NS {

class FixAbrasiveWear : public Fix {
 public:
  FixAbrasiveWear(class LAMMPS *, int, char **);
  ~FixAbrasiveWear();

  void post_create();
  int setmask();
  void init();
  void setup_pre_neighbor();
  void setup(int);
  void pre_neighbor();
  void pre_force(int);
  void post_force(int);
  void end_of_step();
  void post_run();

  double compute_scalar();
  double compute_vector(int);
  double compute_array(int, int);

  void write_restart(FILE *);
  void restart(char *);

  // for fix kernel/breakage: a grain's initial mass (0 until first seen), the bran removed from
  // it so far, and a fracture that leaves grain i the given fraction of its mass, shrunk by this
  // fix's rule, its hull in proportion
  double initial_mass(int i) const;
  double bran_removed(int i) const;
  void fracture(int i, double fraction);
  // the loads of the contacts, and the loadings that ended in this fix's last update
  const ContactLoads &loads() const { return *loads_; }

 private:
  // the command line: its keywords, and the errors naming a bad word (also at init)
  FixArgs args_;
  // the contacts of the walls and of the grains, as LIGGGHTS stored them
  ContactWalk walk_;

  // the settings of the command line
  WearOptions opt_;
  int n_meshes_;                             // meshes of the walls at definition
  std::vector<int> cup_bits_;                // the cup groups' bitmasks, index cup

  class FixPropertyAtom *fix_state_;
  char *state_id_;

  WearMaterials materials_;                  // compliance, friction, E*, law per type; per-kernel values

  // per-grain scratch for one update: volume asked for by each mesh and by grain contacts
  std::vector<double *> dv_mesh_;
  double *dv_pair_;
  int nmax_scratch_;
  bool pair_done_;                           // grain contacts of this step already read

  // the loads (histograms local until reduced into the global array)
  ContactLoads *loads_;
  // the per-atom, global and restart outputs, and this process's sums behind them
  WearOutputs outputs_;

  void request_pair_storage();
  int pair_every_needed();

  void seen_grains(double **state);
  void grow_scratch();
  void abrade_on_walls(double dt_slip);
  void abrade_on_grains(double dt_slip, bool half_step);
  // the per-contact work of the walls and of the grains, inlined into walk_'s loops
  struct OnWalls;
  struct OnGrains;
  inline void abrade_contact(double *dv, int itype, double fn, double ft, double c_own, double c_sum,
                             double r1, double r_eff, double slip);
  inline int cup_of(int mask_i) const;
  void shrink_grains(double **state);
};

}

#endif
#endif
