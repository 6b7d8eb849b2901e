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

namespace LAMMPS_NS {

class FixAbrasiveWear : public Fix {
 public:
  FixAbrasiveWear(class LAMMPS *, int, char **);
  ~FixAbrasiveWear();

  void post_create();
  int setmask();
  void init();
  void setup(int);
  void pre_force(int);
  void end_of_step();
  void post_run();

  double compute_scalar();
  double compute_vector(int);

  void write_restart(FILE *);
  void restart(char *);

 private:
  // columns of the per-grain state kept in a fix property/atom (survives migration and restart)
  enum { REMOVED = 0, RADIUS0 = 1, HULL_LEFT = 2, MASS0 = 3, REMOVED_PAIR = 4, NSTATE = 5 };

  // one mesh of one wall fix, with what its contacts need (resolved in init)
  struct AbrasiveMesh {
    class FixMeshSurface *mesh;
    class FixContactPropertyAtomWall *contacts;
    int wall_type;
    double curvature;           // 1/R2 of the surface as the grain meets it (0 flat)
  };

  // settings from the command line
  std::vector<std::string> wall_ids_;        // resolved anew in init(): decks may redefine walls
  std::vector<double> shear_modulus_;        // per atom type, index type-1 (Pa)
  std::vector<std::string> curvature_mesh_;  // mesh IDs named by 'curvature'
  std::vector<double> curvature_radius_;     // their signed radii (m)
  Abrasion::Law law_;
  bool pair_on_;
  double hull_fraction_;
  double endosperm_;
  double scale_;
  double min_radius_;
  int every_;

  // resolved in init()
  std::vector<AbrasiveMesh> meshes_;
  std::vector<class FixWallGran *> thinned_walls_;  // walls told to store contacts only on our steps
  class FixContactPropertyAtom *pair_contacts_;
  std::vector<double> own_compliance_;       // (1-nu)/G per type, index type
  std::vector<double> friction_;             // mu per type pair, index itype*ntype1+jtype
  int ntype1_;

  class FixPropertyAtom *fix_state_;
  char *state_id_;

  // per-grain scratch for one update: volume asked for by wall and by grain contacts
  double *dv_wall_, *dv_pair_;
  int nmax_scratch_;

  // diagnostics of the last update (local), and the cached global vector
  double sliding_local_, tau_sum_local_;
  double vector_[7];
  bigint vector_step_;

  void parse_error(const char *what, const char *word);
  double parse_number(const char *keyword, const char *word);
  bool is_keyword(const char *word) const;
  void seen_grains(double **state);
  void abrade_on_walls(double **state, double dt_slip);
  void abrade_on_grains(double **state, double dt_slip);
  void shrink_grains(double **state);
  void refresh_contact_storage_sizes();
  class FixWallGran *find_wall(const char *wall_id, bool at_init);
  void reduce_vector();
  void store_wall_contacts_for(bigint step);
};

}

#endif
#endif
