/* ----------------------------------------------------------------------
   The command line of fix abrasive/wear: see wear_options.h
------------------------------------------------------------------------- */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wear_options.h"
#include "contact_walk.h"
#include "fix_args.h"

using namespace LAMMPS_NS;

const char *const WearOptions::KEYWORDS[] = {"wall", "shear_modulus", "model", "per", "curvature", "pair",
                                             "hull", "endosperm", "scale", "min_radius", "every", "cup_groups", NULL};

WearOptions::WearOptions() :
  hull_fraction(1, 1.0),
  pair_on(true),
  endosperm(1.0),
  scale(1.0),
  min_radius(0.5),
  every(1)
{
  law.model = Abrasion::MODEL_CAP;
  law.per = Abrasion::PER_DISTANCE;
  law.archard_k_over_h = 0.0;
  law.tau = 0.0;
}

void WearOptions::parse(const FixArgs &args, ContactWalk &walk, int iarg, int ntypes, Group *group)
{
  const int narg = args.narg();
  iarg = parse_shear_modulus(args, iarg, ntypes);
  bool per_step_given = false;
  while (iarg < narg) {
    const char *key = args.word(iarg);
    const char *value = iarg + 1 < narg ? args.word(iarg + 1) : NULL;
    if (strcmp(key, "model") == 0) {
      if (!value) args.fail("missing value after", key);
      if (strcmp(value, "cap") == 0) {
        law.model = Abrasion::MODEL_CAP;
        iarg += 2;
      } else if (strcmp(value, "archard") == 0) {
        if (iarg + 3 >= narg || args.is_keyword(args.word(iarg+2)) || args.is_keyword(args.word(iarg+3)))
          args.fail("model archard needs K and H, e.g. 'model archard 1e-4 1e8'; got too few values after", "archard");
        const double k = args.number("model archard K", iarg+2);
        const double h = args.number("model archard H", iarg+3);
        if (k <= 0.0) args.fail("model archard: K must be > 0, got", args.word(iarg+2));
        if (h <= 0.0) args.fail("model archard: H must be > 0 (Pa), got", args.word(iarg+3));
        law.model = Abrasion::MODEL_ARCHARD;
        law.archard_k_over_h = k / h;
        iarg += 4;
      } else args.fail("model must be 'cap' or 'archard', got", value);
    } else if (strcmp(key, "per") == 0) {
      if (!value) args.fail("missing value after", key);
      if (strcmp(value, "distance") == 0) { law.per = Abrasion::PER_DISTANCE; iarg += 2; }
      else if (strcmp(value, "step") == 0) {
        law.per = Abrasion::PER_STEP; per_step_given = true; iarg += 2;
      } else if (strcmp(value, "time") == 0) {
        iarg = parse_per_time(args, iarg, ntypes);
        per_step_given = true;
      } else args.fail("per must be 'distance', 'step' or 'time TAU', got", value);
    } else if (strcmp(key, "curvature") == 0) {
      iarg = walk.parse_curvature(iarg);
    } else if (strcmp(key, "pair") == 0) {
      if (!value) args.fail("missing value after", key);
      if (strcmp(value, "yes") == 0) pair_on = true;
      else if (strcmp(value, "no") == 0) pair_on = false;
      else args.fail("pair must be 'yes' or 'no', got", value);
      iarg += 2;
    } else if (strcmp(key, "hull") == 0) {
      iarg = parse_hull(args, iarg, ntypes);
    } else if (strcmp(key, "endosperm") == 0) {
      if (!value) args.fail("missing value after", key);
      endosperm = args.number(key, iarg+1);
      if (endosperm < 0.0) args.fail("endosperm must be >= 0, got", value);
      iarg += 2;
    } else if (strcmp(key, "scale") == 0) {
      if (!value) args.fail("missing value after", key);
      scale = args.number(key, iarg+1);
      if (scale < 0.0) args.fail("scale must be >= 0, got", value);
      iarg += 2;
    } else if (strcmp(key, "min_radius") == 0) {
      if (!value) args.fail("missing value after", key);
      min_radius = args.number(key, iarg+1);
      if (min_radius <= 0.0 || min_radius >= 1.0) args.fail("min_radius must be in (0,1), got", value);
      iarg += 2;
    } else if (strcmp(key, "every") == 0) {
      if (!value) args.fail("missing value after", key);
      char *end = NULL;
      const long n = strtol(value, &end, 10);
      if (end == value || *end != '\0' || n < 1 || n > 1000000000L)
        args.fail("every must be an integer >= 1, got", value);
      every = (int)n;
      iarg += 2;
    } else if (strcmp(key, "cup_groups") == 0) {
      iarg = args.groups("cup_groups", iarg + 1, group, cup_groups);
    } else if (strcmp(key, "wall") == 0 || strcmp(key, "shear_modulus") == 0) {
      args.fail("keyword given twice or out of place (wall, then shear_modulus, come first):", key);
    } else {
      args.fail("unknown keyword", key);
    }
  }
  if (per_step_given && law.model == Abrasion::MODEL_ARCHARD)
    args.fail("model archard removes K F_n s / H per slip distance; it has no per step or per time form:",
              law.per == Abrasion::PER_TIME ? "time" : "step");
}

/* optional: without it the moduli come from fix property/global shearModulusWear at init */
int WearOptions::parse_shear_modulus(const FixArgs &args, int iarg, int ntypes)
{
  if (iarg >= args.narg() || strcmp(args.word(iarg), "shear_modulus") != 0) return iarg;
  iarg++;
  while (!args.at_keyword(iarg)) {
    const double g = args.number("shear_modulus", iarg);
    if (g <= 0.0) args.fail("shear_modulus must be > 0 (Pa), got", args.word(iarg));
    shear_modulus.push_back(g);
    iarg++;
  }
  if ((int)shear_modulus.size() != ntypes) {
    char msg[200];
    snprintf(msg, sizeof(msg), "shear_modulus needs %d values (one per atom type), got %d",
             ntypes, (int)shear_modulus.size());
    args.fail(msg);
  }
  return iarg;
}

/* per time TAU (all grains) or per time TAU_1 ... TAU_N (one per atom type; 0 for types that
   never abrade, e.g. walls): one cap per TAU of sliding. Without values, TAU per type is the
   material capTimeWear (read at init) */
int WearOptions::parse_per_time(const FixArgs &args, int iarg, int ntypes)
{
  law.per = Abrasion::PER_TIME;
  const int at = args.per_type("per time", "TAU", iarg + 2, ntypes, tau);
  if (tau.empty()) return at;                        // from the material at init
  for (size_t k = 0; k < tau.size(); k++)
    if (tau[k] < 0.0 || (tau.size() == 1 && tau[k] == 0.0))
      args.fail("per time: TAU must be > 0 (s), got", args.word(iarg + 2 + (int)k));
  law.tau = tau[0];
  return at;
}

/* hull f (all grains) or hull f_1 ... f_N (one per atom type) */
int WearOptions::parse_hull(const FixArgs &args, int iarg, int ntypes)
{
  std::vector<double> values;
  const int at = args.per_type("hull", "value", iarg + 1, ntypes, values);
  if (values.empty()) args.fail("missing value after", "hull");
  for (size_t k = 0; k < values.size(); k++)
    if (values[k] <= 0.0 || values[k] > 1.0) args.fail("hull must be in (0,1], got", args.word(iarg + 1 + (int)k));
  hull_fraction = values;
  return at;
}
