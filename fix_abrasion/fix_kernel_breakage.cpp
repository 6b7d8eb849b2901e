/* ----------------------------------------------------------------------
   fix kernel/breakage: kernel breakage by Tavares and King's incremental damage model
   ('Modeling of particle fracture by repeated impacts using continuum damage mechanics',
   Powder Technology 123:138-146, 2002) on their distribution of fracture energies and its size
   effect ('Single-particle fracture under impact loading', Int J Miner Process 54:1-28, 1998),
   driven by the loadings fix abrasive/wear measures (its doc page, "the loads"): each loading
   of a kernel, at its peak normal energy, either breaks it or damages it. A broken kernel keeps
   its largest fragment; of the rest a breakage function (Tavares' t10 form) makes fines, the
   other pieces stay in the kernel's cup as brokens (booked mass, no new particle). Every kernel's
   mass is booked per cup as the miller books it: whole, brokens, fines, bran, left the mill.
   Doc page: fix_abrasion/doc/fix_kernel_breakage.txt
------------------------------------------------------------------------- */

#include <math.h>
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <string>

#include "fix_kernel_breakage.h"
#include "fix_abrasive_wear.h"
#include "fix_args.h"
#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_property_atom.h"
#include "grain_state.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// version of the global restart record (the totals per cup)
const double RESTART_VERSION = 2.0;

const char *const KEYWORDS[] = {"median", "spread", "upper", "gamma", "fragment", "sieve", "seed",
                                "cup_groups", "fines", "size_effect", "threshold", NULL};

// the defaults of the breakage function, the size effect and the damage threshold: assumptions,
// no measurement of a cereal kernel (the doc page and data/grains/kernel_damage.csv say why
// these and their ranges)
const double FINES_MAX = 0.1, FINES_RATE = 1.0, SIZE_D0 = 2e-3, SIZE_PHI = 1.0, THRESHOLD = 0.0;

/* The damage D of one loading of mass-specific energy e below the kernel's fracture energy
   `strength` (J/kg), Tavares and King 2002 (the form of validation/breakage/gate.py):
       D = [ 2 gamma / (2 gamma - 5 D + 5) * e / strength ]^(2 gamma / 5),
   D on both sides, solved by fixed point from D = 0 (an increasing sequence); 1 means the
   weakened kernel fails under this loading. */
double damage_one_loading(double e, double strength, double gamma)
{
  const double beta = 2.0 * gamma / 5.0;
  double d = 0.0;
  for (int k = 0; k < 200; k++) {
    const double next = pow(2.0 * gamma / (2.0 * gamma - 5.0 * d + 5.0) * e / strength, beta);
    if (next >= 1.0) return 1.0;
    if (fabs(next - d) <= 1e-15) return next;
    d = next;
  }
  return d;
}

/* a counter-based hash (splitmix64's finaliser): the same number for the same seed and grain
   whatever the processes or the restarts */
inline uint64_t mix64(uint64_t x)
{
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/* a uniform number in (0,1) from the seed, the grain's tag and a stream k */
inline double uniform_of(long seed, tagint tag, int k)
{
  const uint64_t h = mix64(mix64((uint64_t)seed) ^ mix64(2 * (uint64_t)tag + (uint64_t)k));
  return ((double)(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);   // 2^53
}

} // namespace

/* ---------------------------------------------------------------------- */

FixKernelBreakage::FixKernelBreakage(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  args_(error, this, narg, arg, KEYWORDS),
  upper_(0.0), fragment_(0.0), sieve_(0.0), fines_max_(FINES_MAX), fines_rate_(FINES_RATE),
  size_d0_(SIZE_D0), size_phi_(SIZE_PHI), threshold_(THRESHOLD), seed_(0), fragment_set_(false),
  sieve_set_(false),
  seed_set_(false),
  wear_(NULL), n_cups_(1), fix_state_(NULL), state_id_(NULL), reduced_step_(-1)
{
  if (!atom->rmass_flag || !atom->radius_flag)
    error->fix_error(FLERR, this, "needs per-grain radius and mass (atom_style granular or sphere)");
  int iarg = 3;
  while (iarg < narg) {
    const char *key = arg[iarg];
    if (strcmp(key, "median") == 0) {
      iarg = parse_per_type(iarg, median_);
    } else if (strcmp(key, "spread") == 0) {
      iarg = parse_per_type(iarg, spread_);
    } else if (strcmp(key, "upper") == 0) {
      if (iarg + 1 < narg && strcmp(arg[iarg+1], "none") == 0) upper_ = 0.0;
      else {
        upper_ = args_.number(key, iarg + 1);
        if (upper_ <= 0.0) args_.fail("upper truncation must be > 0 (J/kg) or none, got", arg[iarg+1]);
      }
      iarg += 2;
    } else if (strcmp(key, "gamma") == 0) {
      iarg = parse_per_type(iarg, gamma_);
    } else if (strcmp(key, "fragment") == 0) {
      fragment_ = args_.number(key, iarg + 1);
      if (fragment_ <= 0.0 || fragment_ >= 1.0)
        args_.fail("fragment (the largest fragment's mass fraction) must be in (0,1), got", arg[iarg+1]);
      fragment_set_ = true;
      iarg += 2;
    } else if (strcmp(key, "sieve") == 0) {
      sieve_ = args_.number(key, iarg + 1);
      if (sieve_ <= 0.0 || sieve_ > 1.0) args_.fail("sieve (mass fraction) must be in (0,1], got", arg[iarg+1]);
      sieve_set_ = true;
      iarg += 2;
    } else if (strcmp(key, "seed") == 0) {
      if (iarg + 1 >= narg) args_.fail("missing value after", key);
      char *end = NULL;
      const long n = strtol(arg[iarg+1], &end, 10);
      if (end == arg[iarg+1] || *end != '\0' || n <= 0 || n > 2147483647L)
        args_.fail("seed must be an integer > 0, got", arg[iarg+1]);
      seed_ = force->inumeric(FLERR, arg[iarg+1]);
      seed_set_ = true;
      iarg += 2;
    } else if (strcmp(key, "cup_groups") == 0) {
      iarg = args_.groups("cup_groups", iarg + 1, group, cup_groups_);
    } else if (strcmp(key, "fines") == 0) {
      fines_max_ = args_.number(key, iarg + 1);
      fines_rate_ = args_.number(key, iarg + 2);
      if (fines_max_ < 0.0 || fines_max_ >= 1.0)
        args_.fail("fines: A (the largest mass fraction of fines) must be in [0,1), got", arg[iarg+1]);
      if (fines_rate_ <= 0.0) args_.fail("fines: b' must be > 0, got", arg[iarg+2]);
      iarg += 3;
    } else if (strcmp(key, "size_effect") == 0) {
      if (iarg + 1 < narg && strcmp(arg[iarg+1], "none") == 0) {
        size_d0_ = 0.0;
        iarg += 2;
      } else {
        size_d0_ = args_.number(key, iarg + 1);
        size_phi_ = args_.number(key, iarg + 2);
        if (size_d0_ <= 0.0) args_.fail("size_effect: d0 must be > 0 (length) or none, got", arg[iarg+1]);
        if (size_phi_ <= 0.0) args_.fail("size_effect: phi must be > 0, got", arg[iarg+2]);
        iarg += 3;
      }
    } else if (strcmp(key, "threshold") == 0) {
      threshold_ = args_.number(key, iarg + 1);
      if (threshold_ < 0.0 || threshold_ >= 1.0)
        args_.fail("threshold (a fraction of the current fracture energy) must be in [0,1), got", arg[iarg+1]);
      iarg += 2;
    } else {
      args_.fail("unknown keyword", key);
    }
  }
  check_settings();

  n_cups_ = cup_groups_.empty() ? 1 : (int)cup_groups_.size();
  vector_flag = 1;
  size_vector = NO;
  array_flag = 1;
  size_array_rows = n_cups_;
  size_array_cols = NO;
  global_freq = 1;
  extvector = -1;
  extlist = new int[NO];
  const int extensive[NO] = {1, 1, 0, 1, 0, 1, 1, 1, 1, 1, 1, 1, 0};
  for (int k = 0; k < NO; k++) extlist[k] = extensive[k];
  extarray = 0;
  peratom_flag = 1;
  size_peratom_cols = NSTATE;
  peratom_freq = 1;
  restart_global = 1;
  vector_.assign(NO, 0.0);
  array_.assign(n_cups_ * NO, 0.0);
  totals_local_.assign((n_cups_ + 1) * NR, 0.0);

  state_id_ = new char[strlen(id) + 20];
  sprintf(state_id_, "kernel_breakage_%s", id);
}

FixKernelBreakage::~FixKernelBreakage()
{
  delete [] state_id_;
  delete [] extlist;
}

/* every setting of the damage model is on the command line: none has a default but upper
   (none: the untruncated lognormal, as the breakage gate takes it) */
void FixKernelBreakage::check_settings()
{
  const char *missing = median_.empty() ? "median" : spread_.empty() ? "spread" : gamma_.empty() ? "gamma"
                      : !fragment_set_ ? "fragment" : !sieve_set_ ? "sieve" : !seed_set_ ? "seed" : NULL;
  if (missing) args_.fail("needs keyword", missing);
  if (fines_max_ > 1.0 - fragment_) {
    char msg[300];
    snprintf(msg, sizeof(msg), "fines: A %g is more than the pieces a fracture leaves beside the largest fragment (1 - fragment = %g)",
             fines_max_, 1.0 - fragment_);
    error->fix_error(FLERR, this, msg);
  }
  for (int t = 1; t <= atom->ntypes; t++) {
    const double median = value_of(median_, t), spread = value_of(spread_, t), gamma = value_of(gamma_, t);
    char msg[300];
    msg[0] = '\0';
    if (median < 0.0)
      snprintf(msg, sizeof(msg), "median fracture energy of atom type %d is %g; it must be > 0 (J/kg), or 0 for a type that does not break (walls)", t, median);
    else if (spread < 0.0)
      snprintf(msg, sizeof(msg), "spread (sigma of ln E) of atom type %d is %g; it must be >= 0", t, spread);
    else if (median > 0.0 && gamma <= 0.0)
      snprintf(msg, sizeof(msg), "gamma (damage coefficient) of atom type %d is %g; it must be > 0", t, gamma);
    else if (median > 0.0 && upper_ > 0.0 && upper_ <= median)
      snprintf(msg, sizeof(msg), "upper truncation %g J/kg must be above the median %g J/kg of atom type %d", upper_, median, t);
    if (msg[0]) error->fix_error(FLERR, this, msg);
  }
}

/* KEYWORD v (every atom type) or KEYWORD v_1 ... v_N (one per atom type, walls included) */
int FixKernelBreakage::parse_per_type(int iarg, std::vector<double> &values)
{
  const int at = args_.per_type(args_.word(iarg), "value", iarg + 1, atom->ntypes, values);
  if (values.empty()) args_.fail("missing value after", args_.word(iarg));
  return at;
}

double FixKernelBreakage::value_of(const std::vector<double> &values, int type) const
{
  return values.size() == 1 ? values[0] : values[type - 1];
}

/* ----------------------------------------------------------------------
   the per-kernel state: a fix property/atom (migrates with the grain, restart yes)
------------------------------------------------------------------------- */

void FixKernelBreakage::post_create()
{
  fix_state_ = GrainState::find_or_create(modify, state_id_, NSTATE, style);
  array_atom = fix_state_->array_atom;
}

int FixKernelBreakage::setmask()
{
  return PRE_FORCE | END_OF_STEP;
}

/* the one fix abrasive/wear whose loadings break the kernels, and the cups' bitmasks */
void FixKernelBreakage::init()
{
  fix_state_ = static_cast<FixPropertyAtom *>(
      modify->find_fix_property(state_id_, "property/atom", "vector", NSTATE, 0, style));
  array_atom = fix_state_->array_atom;
  wear_ = NULL;
  int n_wear = 0, wear_index = -1, self_index = -1;
  for (int f = 0; f < modify->nfix; f++) {
    if (strcmp(modify->fix[f]->style, "abrasive/wear") == 0) {
      wear_ = static_cast<FixAbrasiveWear *>(modify->fix[f]);
      wear_index = f;
      n_wear++;
    }
    if (modify->fix[f] == this) self_index = f;
  }
  if (n_wear != 1) {
    char msg[200];
    snprintf(msg, sizeof(msg), "needs exactly one fix abrasive/wear (its loadings break the kernels); found %d", n_wear);
    error->fix_error(FLERR, this, msg);
  }
  // fixes' end_of_step run in the order of definition: this one reads the loadings that ended
  // in the wear fix's update of the same step
  if (wear_index > self_index) {
    std::string msg = std::string("must be defined after fix abrasive/wear ") + wear_->id +
                      " (it reads the loadings that ended in that fix's update, at the end of the same step)";
    error->fix_error(FLERR, this, msg.c_str());
  }
  int n_self = 0;
  for (int f = 0; f < modify->nfix; f++)
    if (strcmp(modify->fix[f]->style, style) == 0) n_self++;
  if (n_self != 1) error->fix_error(FLERR, this, "only one fix kernel/breakage may be defined");
  args_.group_bits("cup_groups", group, cup_groups_, cup_bits_);
}

void FixKernelBreakage::setup(int)
{
  array_atom = fix_state_->array_atom;
  reduced_step_ = -1;
}

/* LIGGGHTS grows per-atom arrays (this state too) when grains arrive or migrate; the per-atom
   output must follow */
void FixKernelBreakage::pre_force(int)
{
  array_atom = fix_state_->array_atom;
}

/* ----------------------------------------------------------------------
   a kernel's own fracture energy: Tavares and King's upper-truncated lognormal,
   F(E) = Phi(ln(E* / E50) / sigma), E* = E E_max / (E_max - E), drawn by inversion
   (E* = E50 exp(sigma z), z standard normal by Box-Muller; E = E* E_max / (E_max + E*))
------------------------------------------------------------------------- */

double FixKernelBreakage::draw_fracture_energy(tagint tag, int type) const
{
  const double median = value_of(median_, type);
  if (median <= 0.0) return 0.0;                 // a type that does not break
  const double u1 = uniform_of(seed_, tag, 0), u2 = uniform_of(seed_, tag, 1);
  const double z = sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
  const double e_star = median * exp(value_of(spread_, type) * z);
  return upper_ > 0.0 ? e_star * upper_ / (upper_ + e_star) : e_star;
}

/* a kernel first seen (fix abrasive/wear has its initial mass): its fracture energy, undamaged;
   from now on its mass is tracked */
void FixKernelBreakage::first_seen(int i, double *s)
{
  s[MASS0] = wear_->initial_mass(i);
  s[E_OWN] = s[E_NOW] = draw_fracture_energy(atom->tag[i], atom->type[i]);
  s[MEDIAN] = value_of(median_, atom->type[i]);
  s[DAMAGE] = s[BROKEN] = s[FRACTURES] = s[FINES] = s[PENDING] = s[BROKENS] = s[E_BREAK] = 0.0;
  s[LAST_MASS] = s[LAST_BRAN] = 0.0;
  const int cup = cup_of(atom->mask[i]);
  book(cup, R_KERNELS, 1.0);
  book(cup, R_MASS0, s[MASS0]);
  book(cup, R_TRACKED_KERNELS, 1.0);
  track(i, s);
}

/* the kernel's mass and bran now become its last known ones, and the tracked sums follow */
void FixKernelBreakage::track(int i, double *s)
{
  const int cup = cup_of(atom->mask[i]);
  const double mass = atom->rmass[i], bran = wear_->bran_removed(i);
  book(cup, R_TRACKED_MASS, mass - s[LAST_MASS]);
  book(cup, R_TRACKED_BRAN, bran - s[LAST_BRAN]);
  s[LAST_MASS] = mass;
  s[LAST_BRAN] = bran;
}

/* an event of a kernel of cup `cup` (-1: none) added to the cup's and to all kernels' totals */
void FixKernelBreakage::book(int cup, int what, double amount)
{
  if (cup >= 0) totals_local_[cup * NR + what] += amount;
  totals_local_[n_cups_ * NR + what] += amount;
}

/* ----------------------------------------------------------------------
   the loadings that ended in the wear fix's update of this step (its loads' buffer), each
   through the damage law, then the fractures
------------------------------------------------------------------------- */

void FixKernelBreakage::end_of_step()
{
  const ContactLoads &loads = wear_->loads();
  if (loads.ended_step() != update->ntimestep) return;   // no update of the wear fix this step
  for (int k = 0; k < loads.n_ended(); k++) loading_ended(loads.ended_grain(k), loads.ended_energy(k));
  break_kernels();
}

/* ----------------------------------------------------------------------
   a loading of kernel i ended, at peak normal energy e_n (J): the damage law on e = e_n / m
------------------------------------------------------------------------- */

void FixKernelBreakage::loading_ended(int i, double e_n)
{
  if (!(atom->mask[i] & groupbit)) return;
  double *s = fix_state_->array_atom[i];
  if (s[MASS0] <= 0.0) first_seen(i, s);
  if (s[PENDING] > 0.0 || s[E_OWN] <= 0.0) return;   // broken by a loading of this update; or unbreakable
  const double e = e_n / atom->rmass[i];
  if (e >= s[E_NOW]) {
    s[PENDING] = 1.0;
    s[E_BREAK] = e;
    return;
  }
  if (e < threshold_ * s[E_NOW]) return;            // too weak a loading to damage the kernel
  const double d = damage_one_loading(e, s[E_NOW], value_of(gamma_, atom->type[i]));
  if (d >= 1.0) {
    s[PENDING] = 1.0;
    s[E_BREAK] = e;
    return;
  }
  s[E_NOW] *= 1.0 - d;
  s[DAMAGE] = 1.0 - s[E_NOW] / s[E_OWN];
}

/* ----------------------------------------------------------------------
   the size effect of Tavares and King 1998, E50 = E_inf [1 + (d0/d)^phi]: the factor
   1 + (d0/d)^phi at diameter d (1 without it)
------------------------------------------------------------------------- */

double FixKernelBreakage::size_factor(double d) const
{
  return size_d0_ > 0.0 ? 1.0 + pow(size_d0_ / d, size_phi_) : 1.0;
}

/* the breakage function: the mass fraction of a broken kernel below a tenth of its size (the
   fines), Tavares' t10 = A [1 - exp(-b' E / E50)] at the loading's mass-specific energy E and the
   median fracture energy E50 of the kernel's size */
double FixKernelBreakage::fines_fraction(double e, double median) const
{
  if (fines_max_ <= 0.0 || median <= 0.0) return 0.0;
  return fines_max_ * (1.0 - exp(-fines_rate_ * e / median));
}

/* ----------------------------------------------------------------------
   the kernels a loading of this update broke keep their largest fragment (fix abrasive/wear
   shrinks them by its own rule); of the rest the breakage function's share is fines, the other
   pieces the cup's brokens. The fragment starts undamaged (the crack that broke it has released
   the damage) at the kernel's own fracture energy raised by the size effect (its quantile in
   the distribution kept, the median that of its size). Then the kernels' last known masses.
------------------------------------------------------------------------- */

void FixKernelBreakage::break_kernels()
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double **state = fix_state_->array_atom;
  double *rmass = atom->rmass, *radius = atom->radius;
  book_departed();        // the kernels LIGGGHTS deleted since the last update
  for (int i = 0; i < nlocal; i++) {
    double *s = state[i];
    // a kernel fix abrasive/wear has just seen gets its fracture energy and is counted
    if (s[MASS0] <= 0.0 && (mask[i] & groupbit) && wear_->initial_mass(i) > 0.0) first_seen(i, s);
    if (s[MASS0] <= 0.0) continue;
    if (s[PENDING] > 0.0) {
      const double before = rmass[i], d_before = 2.0 * radius[i];
      wear_->fracture(i, fragment_);
      const double rest = before - rmass[i];
      double fines = fines_fraction(s[E_BREAK], s[MEDIAN]) * before;
      if (fines > rest) fines = rest;
      const int cup = cup_of(mask[i]);
      s[FINES] += fines;
      book(cup, R_FINES, fines);
      s[BROKENS] += rest - fines;
      book(cup, R_BROKENS, rest - fines);
      s[FRACTURES] += 1.0;
      book(cup, R_FRACTURES, 1.0);
      const double rise = size_factor(2.0 * radius[i]) / size_factor(d_before);
      s[MEDIAN] *= rise;
      s[E_OWN] *= rise;
      s[PENDING] = 0.0;
      s[E_BREAK] = 0.0;
      s[E_NOW] = s[E_OWN];
      s[DAMAGE] = 0.0;
      if (s[BROKEN] == 0.0 && rmass[i] < sieve_ * s[MASS0]) {
        s[BROKEN] = 1.0;
        book(cup, R_BROKEN, 1.0);
      }
    }
    track(i, s);
  }
  reduced_step_ = -1;
}

/* ----------------------------------------------------------------------
   the kernels that left the simulation: LIGGGHTS deletes a grain lost through a boundary
   without telling this fix. The tracked sums (booked, per cup and for all) hold every kernel's
   last known mass, bran and count; the kernels still here (on any process: a kernel that
   migrated carries its state) hold theirs. What the tracked sums have more is of the kernels
   that left: booked as "left the mill" of their cup (their bran stays bran), once, by process 0.
------------------------------------------------------------------------- */

void FixKernelBreakage::sum_present(std::vector<double> &present)
{
  const int rows = n_cups_ + 1;
  present.assign(rows * NP, 0.0);
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double **state = fix_state_->array_atom;
  for (int i = 0; i < nlocal; i++) {
    const double *s = state[i];
    if (s[MASS0] <= 0.0) continue;
    const int cup = cup_of(mask[i]);
    const bool broken = s[BROKEN] > 0.0;
    const double add[NP] = {s[LAST_MASS], s[LAST_BRAN], 1.0, broken ? 0.0 : atom->rmass[i],
                            broken ? atom->rmass[i] : 0.0, wear_->bran_removed(i)};
    for (int k = 0; k < NP; k++) {
      if (cup >= 0) present[cup * NP + k] += add[k];
      present[n_cups_ * NP + k] += add[k];
    }
  }
}

/* the kernels here and the booked totals, summed over processes in one reduction */
void FixKernelBreakage::sum_all(std::vector<double> &all)
{
  const int rows = n_cups_ + 1;
  std::vector<double> present;
  sum_present(present);
  std::vector<double> local(rows * (NP + NR));
  for (int k = 0; k < rows * NP; k++) local[k] = present[k];
  for (int k = 0; k < rows * NR; k++) local[rows * NP + k] = totals_local_[k];
  all.assign(local.size(), 0.0);
  MPI_Allreduce(&local[0], &all[0], (int)local.size(), MPI_DOUBLE, MPI_SUM, world);
}

void FixKernelBreakage::book_departed()
{
  const int rows = n_cups_ + 1;
  std::vector<double> all;
  sum_all(all);
  if (comm->me != 0) return;
  for (int row = 0; row < rows; row++) {
    const double *here = &all[row * NP], *booked = &all[rows * NP + row * NR];
    const double gone = booked[R_TRACKED_KERNELS] - here[P_KERNELS];
    if (gone < 0.5) continue;                 // none left (the mass sums differ by rounding only)
    const double mass = booked[R_TRACKED_MASS] - here[P_LAST_MASS];
    const double bran = booked[R_TRACKED_BRAN] - here[P_LAST_BRAN];
    double *t = &totals_local_[row * NR];
    t[R_LEFT] += mass;
    t[R_LEFT_KERNELS] += gone;
    t[R_BRAN_LEFT] += bran;
    t[R_TRACKED_MASS] -= mass;
    t[R_TRACKED_BRAN] -= bran;
    t[R_TRACKED_KERNELS] -= gone;
  }
}

/* ----------------------------------------------------------------------
   outputs: per cup (array rows) and for all kernels (vector): kernels, broken (count, % of
   the kernels), fines (kg, % of the initial mass), fractures, initial mass (kg)
------------------------------------------------------------------------- */

int FixKernelBreakage::cup_of(int mask_i) const
{
  return GrainState::cup_of(cup_bits_, mask_i);
}

void FixKernelBreakage::reduce()
{
  if (reduced_step_ == update->ntimestep) return;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double **state = fix_state_->array_atom;
  for (int i = 0; i < nlocal; i++)          // kernels seen by fix abrasive/wear since its update
    if ((mask[i] & groupbit) && state[i][MASS0] <= 0.0 && wear_->initial_mass(i) > 0.0)
      first_seen(i, state[i]);
  book_departed();                          // and those deleted since
  const int rows = n_cups_ + 1;
  std::vector<double> all;
  sum_all(all);
  for (int row = 0; row < rows; row++) {
    const double *here = &all[row * NP], *sum = &all[rows * NP + row * NR];
    double *out = row < n_cups_ ? &array_[row * NO] : &vector_[0];
    out[O_KERNELS] = sum[R_KERNELS];
    out[O_BROKEN] = sum[R_BROKEN];
    out[O_BROKEN_PCT] = sum[R_KERNELS] > 0.0 ? 100.0 * sum[R_BROKEN] / sum[R_KERNELS] : 0.0;
    out[O_FINES] = sum[R_FINES];
    out[O_FINES_PCT] = sum[R_MASS0] > 0.0 ? 100.0 * sum[R_FINES] / sum[R_MASS0] : 0.0;
    out[O_FRACTURES] = sum[R_FRACTURES];
    out[O_MASS0] = sum[R_MASS0];
    out[O_WHOLE] = here[P_WHOLE];
    out[O_BROKENS] = here[P_BROKEN_MASS] + sum[R_BROKENS];
    out[O_BRAN] = here[P_BRAN] + sum[R_BRAN_LEFT];
    out[O_LEFT] = sum[R_LEFT];
    out[O_LEFT_KERNELS] = sum[R_LEFT_KERNELS];
    const double booked = out[O_WHOLE] + out[O_BROKENS] + out[O_FINES] + out[O_BRAN] + out[O_LEFT];
    out[O_CLOSURE] = sum[R_MASS0] > 0.0 ? booked / sum[R_MASS0] - 1.0 : 0.0;
  }
  reduced_step_ = update->ntimestep;
}

/* ----------------------------------------------------------------------
   restart: the kernels' state is in the property/atom; the global record keeps the totals
   (they hold the kernels that have left the mill too, and the tracked sums), summed over
   processes
------------------------------------------------------------------------- */

void FixKernelBreakage::write_restart(FILE *fp)
{
  std::vector<double> all(totals_local_.size(), 0.0);
  MPI_Allreduce(&totals_local_[0], &all[0], (int)all.size(), MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0) {
    std::vector<double> list(2 + all.size());
    list[0] = RESTART_VERSION;
    list[1] = (double)n_cups_;
    for (size_t k = 0; k < all.size(); k++) list[2 + k] = all[k];
    int size = (int)list.size() * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&list[0], sizeof(double), list.size(), fp);
  }
}

void FixKernelBreakage::restart(char *buf)
{
  double *list = (double *)buf;
  if (list[0] != RESTART_VERSION)
    error->fix_error(FLERR, this, "restart file was written by another version of fix kernel/breakage");
  if ((int)list[1] != n_cups_)
    error->fix_error(FLERR, this, "another number of cups than in the restart file: the totals per cup cannot go on");
  for (size_t k = 0; k < totals_local_.size(); k++) totals_local_[k] = comm->me == 0 ? list[2 + k] : 0.0;
}

double FixKernelBreakage::compute_vector(int n)
{
  reduce();
  return vector_[n];
}

double FixKernelBreakage::compute_array(int i, int j)
{
  reduce();
  return array_[i * NO + j];
}
