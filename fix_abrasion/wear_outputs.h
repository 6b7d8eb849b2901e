/* -*- c++ -*- ----------------------------------------------------------
   The outputs of fix abrasive/wear (doc page, "Output info"): the per-grain state whose first
   NOUT columns are the per-atom output, the global vector summed over the grains and
   processes, the loads' histograms as the global array, the restart record of what they hold
   beyond the grains (the removal per mesh, the histograms), and the warning at init when the
   fix's interval is too long for the loads to see the shortest impacts.
------------------------------------------------------------------------- */

#ifndef LMP_WEAR_OUTPUTS_H
#define LMP_WEAR_OUTPUTS_H

#include <stdio.h>
#include <vector>
#include "pointers.h"
#include "abrasion_law.h"
#include "contact_loads.h"

namespace LAMMPS_NS {

// columns of the per-grain state kept in a fix property/atom (survives migration and restart);
// the first NOUT are the fix's per-atom output. DEMAND: the removal the wear law asked for so
// far, before the hull rule and the scale, as a fraction of the initial mass. From LOADS0 the
// grain's loads, from SLOT0 its open loadings (contact_loads.h; doc page, "The loads")
namespace WearColumns {
enum { REMOVED = 0, RADIUS0 = 1, HULL_LEFT = 2, PCT_REMOVED = 3, DEMAND = 4, LOADS0 = 5,
       NOUT = LOADS0 + ContactLoads::NOUT, MASS0 = NOUT, REMOVED_PAIR = NOUT + 1, SLOT0 = NOUT + 2,
       NSTATE = SLOT0 + ContactLoads::NSLOT_COLS };
}

class WearOutputs : protected Pointers {
 public:
  // the global vector: seven fixed entries, then the mass removed on each mesh of the walls
  enum { V_REMOVED = 0, V_PCT = 1, V_WALLS = 2, V_PAIR = 3, V_SLIDING = 4, V_TAU = 5,
         V_NO_HULL = 6, V_FIXED = 7 };

  // fix: the wear fix whose outputs these are (its group, its errors)
  WearOutputs(class LAMMPS *lmp, class Fix *fix);

  // tell LIGGGHTS the fix's outputs: n_meshes meshes of the walls, loads the fix's (their
  // histograms are the array, n_cups blocks of rows)
  void declare(int n_meshes, int n_cups, ContactLoads *loads);

  // this process's sums: the sliding contacts of the last update and their mean shear stress
  // times their number; the mass removed on each mesh so far
  double sliding_local, tau_sum_local;
  std::vector<double> removed_mesh_local;

  // the grains or the loads changed: reduce anew when next asked
  void vector_changed() { vector_step_ = -1; }
  void changed() { vector_step_ = array_step_ = -1; }
  // entry n of the global vector, over the grains' state
  double vector(int n, double **state);
  // entry (i, j) of the global array
  double array(int i, int j);

  // at init: warn once when every steps exceed half the shortest impact of a grain of the group
  void check_sampling(const class WearMaterials &materials, const class ContactWalk &walk, int every);

  // the global restart record: the settings to compare (law and scale), the removal per mesh
  // and the histograms
  void write_restart(FILE *fp, const Abrasion::Law &law, double scale);
  void restart(const char *buf, const Abrasion::Law &law, double scale);

 private:
  class Fix *fix_;
  int n_meshes_, n_cups_;
  ContactLoads *loads_;
  std::vector<double> vector_;
  bigint vector_step_;
  std::vector<double> array_;
  bigint array_step_;
  bool sampling_warned_;                     // the warning of check_sampling() given

  void reduce_vector(double **state);
  void reduce_array();
};

}

#endif
