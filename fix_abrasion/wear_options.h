/* -*- c++ -*- ----------------------------------------------------------
   The settings of fix abrasive/wear from its command line, each refused with an error naming
   the keyword and the word when out of range: after 'wall ID ...' (read by the contact walk)
   the optional moduli 'shear_modulus G_1 ... G_N', then the keywords in any order (model, per,
   curvature, pair, hull, endosperm, scale, min_radius, every, cup_groups). Defaults as on the
   doc page: model cap, per distance, pair yes, hull 1, endosperm 1, scale 1, min_radius 0.5,
   every 1.
------------------------------------------------------------------------- */

#ifndef LMP_WEAR_OPTIONS_H
#define LMP_WEAR_OPTIONS_H

#include <string>
#include <vector>
#include "abrasion_law.h"

namespace LAMMPS_NS {

struct WearOptions {
  // the fix's keywords, NULL-terminated (a list of values runs up to the next one)
  static const char *const KEYWORDS[];

  std::vector<double> shear_modulus;         // per atom type, index type-1 (Pa); empty = material
  std::vector<double> hull_fraction;         // one value for all types, or one per type
  Abrasion::Law law;
  std::vector<double> tau;                   // per time: one TAU for all types, or one per type
  bool pair_on;                              // grain-grain contacts wear too
  double endosperm;                          // removal rate of the endosperm against the hull's
  double scale;                              // factor on the removal the law asks for
  double min_radius;                         // a grain shrinks to no less than this of its radius
  int every;                                 // steps between updates
  std::vector<std::string> cup_groups;       // the groups of keyword cup_groups (a grain's cup), in order

  WearOptions();

  // the words from iarg (after the walls) to the end of the line; 'curvature' is the walk's
  void parse(const class FixArgs &args, class ContactWalk &walk, int iarg, int ntypes,
             class Group *group);

 private:
  int parse_shear_modulus(const class FixArgs &args, int iarg, int ntypes);
  int parse_per_time(const class FixArgs &args, int iarg, int ntypes);
  int parse_hull(const class FixArgs &args, int iarg, int ntypes);
};

}

#endif
