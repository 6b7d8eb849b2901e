/* ----------------------------------------------------------------------
   fix abrasive/wear: bran removal from spherical grains in a TADD.

   On each of its steps it reads the contact forces LIGGGHTS itself computed in that step
   (walls: the per-contact storage of fix wall/gran 'store_force_contact_stress yes'; grains:
   the pair style's stored contact forces), keeps only contacts at the Coulomb limit (eq 18:
   sliding), evaluates the wear law of abrasion_law.h on each, and shrinks the grains at
   constant density. Doc page: fix_abrasion/doc/fix_abrasive_wear.txt
------------------------------------------------------------------------- */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fix_abrasive_wear.h"
#include "atom.h"
#include "error.h"
#include "fix_property_atom.h"
#include "grain_state.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;
using namespace ContactGeometry;
using namespace WearColumns;

namespace {

int gcd(int a, int b) { while (b) { const int t = a % b; a = b; b = t; } return a; }

} // namespace

/* ---------------------------------------------------------------------- */

FixAbrasiveWear::FixAbrasiveWear(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  args_(error, this, narg, arg, WearOptions::KEYWORDS),
  walk_(lmp, args_),
  n_meshes_(0),
  fix_state_(NULL),
  state_id_(NULL),
  materials_(lmp),
  dv_pair_(NULL),
  nmax_scratch_(0),
  pair_done_(false),
  loads_(NULL),
  outputs_(lmp, this)
{
  if (!atom->radius_flag || !atom->rmass_flag)
    error->fix_error(FLERR, this, "needs per-grain radius and mass (atom_style granular or sphere)");

  int iarg = walk_.parse_walls(3);
  n_meshes_ = walk_.n_meshes();
  opt_.parse(args_, walk_, iarg, atom->ntypes, group);
  if (opt_.pair_on) request_pair_storage();
  rad_mass_vary_flag = 1;   // ghosts must see the shrinking radius and mass
  restart_global = 1;
  nevery = opt_.every;      // end_of_step only on the steps that remove material
  dv_mesh_.assign(n_meshes_, (double *)NULL);
  const int n_cups = opt_.cup_groups.empty() ? 1 : (int)opt_.cup_groups.size();
  loads_ = new ContactLoads(LOADS0, SLOT0, n_meshes_, n_cups);
  outputs_.declare(n_meshes_, n_cups, loads_);

  state_id_ = new char[strlen(id) + 20];
  sprintf(state_id_, "abrasive_wear_%s", id);
}

/* ---------------------------------------------------------------------- */

FixAbrasiveWear::~FixAbrasiveWear()
{
  for (size_t k = 0; k < dv_mesh_.size(); k++) memory->destroy(dv_mesh_[k]);
  memory->destroy(dv_pair_);
  delete loads_;
  delete [] state_id_;
  delete [] extlist;
}

/* grain-grain contacts: the pair style's storage, asked for by the first wear fix that reads it */
void FixAbrasiveWear::request_pair_storage()
{
  // a wear fix defined before this one knows how the pair style stored before (this one is
  // not in the list of fixes yet)
  FixAbrasiveWear *other = NULL;
  for (int f = 0; f < modify->nfix && !other; f++)
    if (strcmp(modify->fix[f]->style, style) == 0) other = static_cast<FixAbrasiveWear *>(modify->fix[f]);
  walk_.request_pair_storage(other && other->opt_.pair_on ? &other->walk_ : NULL);
}

/* ----------------------------------------------------------------------
   per-grain state in a fix property/atom: it migrates with the grain and goes into restarts
------------------------------------------------------------------------- */

void FixAbrasiveWear::post_create()
{
  fix_state_ = GrainState::find_or_create(modify, state_id_, NSTATE, style);
  array_atom = fix_state_->array_atom;
}

/* ---------------------------------------------------------------------- */

int FixAbrasiveWear::setmask()
{
  return END_OF_STEP | PRE_FORCE | POST_FORCE | PRE_NEIGHBOR;
}

/* ---------------------------------------------------------------------- */

void FixAbrasiveWear::init()
{
  fix_state_ = static_cast<FixPropertyAtom *>(
      modify->find_fix_property(state_id_, "property/atom", "vector", NSTATE, 0, style));
  array_atom = fix_state_->array_atom;
  materials_.init(this, groupbit, opt_.shear_modulus, opt_.law, opt_.tau, opt_.hull_fraction, opt_.pair_on);
  loads_->init(materials_.restitution(), update->dt);
  // with every N the walls need to store their contacts only on this fix's steps, unless
  // another fix abrasive/wear reads them too
  int n_wear_fixes = 0;
  for (int f = 0; f < modify->nfix; f++)
    if (strcmp(modify->fix[f]->style, style) == 0) n_wear_fixes++;
  walk_.init_walls(opt_.every > 1 && n_wear_fixes == 1);
  // the pair style's storage, at an interval that serves every abrasive/wear fix and whoever
  // asked for it before them
  walk_.init_pair(opt_.pair_on, opt_.pair_on ? pair_every_needed() : 1);
  walk_.check_concave_radii(groupbit);
  outputs_.check_sampling(materials_, walk_, opt_.every);
  args_.group_bits("cup_groups", group, opt_.cup_groups, cup_bits_);
}

/* the partners' moduli on the ghosts, after each re-neighbouring has made the ghosts anew */
void FixAbrasiveWear::setup_pre_neighbor()
{
  pre_neighbor();
}

void FixAbrasiveWear::pre_neighbor()
{
  if (materials_.kernel_modulus_fix() && opt_.pair_on) materials_.kernel_modulus_fix()->do_forward_comm();
}

/* greatest common divisor of the intervals of all abrasive/wear fixes reading the pair style,
   and of the interval another consumer had asked for before them */
int FixAbrasiveWear::pair_every_needed()
{
  int every = walk_.pair_every_before();
  for (int f = 0; f < modify->nfix; f++) {
    if (strcmp(modify->fix[f]->style, style) != 0) continue;
    FixAbrasiveWear *w = static_cast<FixAbrasiveWear *>(modify->fix[f]);
    if (w->opt_.pair_on) every = gcd(every, w->opt_.every);
  }
  return every > 0 ? every : 1;
}

/* ---------------------------------------------------------------------- */

void FixAbrasiveWear::setup(int)
{
  array_atom = fix_state_->array_atom;
  seen_grains(fix_state_->array_atom);
  outputs_.vector_changed();
  pair_done_ = false;
}

/* ----------------------------------------------------------------------
   before the walls compute this step's contacts: do they need to store them?
------------------------------------------------------------------------- */

void FixAbrasiveWear::pre_force(int)
{
  // LIGGGHTS grows per-atom arrays (this state too) when grains arrive or migrate, before
  // this point of the step; outputs read array_atom on any step, not only on the fix's
  array_atom = fix_state_->array_atom;
  walk_.store_wall_contacts_for(update->ntimestep, opt_.every);
}

/* ----------------------------------------------------------------------
   between runs the walls and the pair style store as they were asked to before this fix
------------------------------------------------------------------------- */

void FixAbrasiveWear::post_run()
{
  walk_.hand_back();
}

/* ----------------------------------------------------------------------
   grain-grain contacts right after the forces: owned grains and ghosts then have velocities
   of the same half step (at end_of_step the ghosts would be half a step behind, and the slip
   of a pair split between processes would depend on the decomposition)
------------------------------------------------------------------------- */

void FixAbrasiveWear::post_force(int)
{
  pair_done_ = false;
  if (update->ntimestep % opt_.every != 0) return;
  // grains inserted since the last update are first seen before their grain contacts are read
  // (only this fix changes radius and mass, at end_of_step: their initial state is the same)
  seen_grains(fix_state_->array_atom);
  grow_scratch();
  loads_->begin_update(update->get_cur_time());
  if (walk_.reads_pairs()) abrade_on_grains(update->dt * opt_.every, true);
  pair_done_ = true;
}

/* ---------------------------------------------------------------------- */

void FixAbrasiveWear::end_of_step()
{
  // called every 'every' steps; a grain inserted in between is first seen here, before any
  // removal (only this fix changes radius and mass), so its initial state is exact
  double **state = fix_state_->array_atom;
  array_atom = state;
  seen_grains(state);
  loads_->begin_update(update->get_cur_time());

  if (!pair_done_) {                 // no post_force this step (e.g. the fix was just defined)
    grow_scratch();
    if (walk_.reads_pairs()) abrade_on_grains(update->dt * opt_.every, false);
  }
  abrade_on_walls(update->dt * opt_.every);
  loads_->close(state, atom->nlocal, atom->mask, groupbit, atom->tag, cup_bits_, update->ntimestep);
  shrink_grains(state);
  pair_done_ = false;
  outputs_.changed();
}

/* scratch for this update, zeroed; grown (outside the contact loops) when grains arrived */
void FixAbrasiveWear::grow_scratch()
{
  const int nlocal = atom->nlocal;
  if (nlocal > nmax_scratch_) {
    nmax_scratch_ = atom->nmax;
    for (size_t k = 0; k < dv_mesh_.size(); k++) {
      memory->destroy(dv_mesh_[k]);
      memory->create(dv_mesh_[k], nmax_scratch_, "abrasive/wear:dv_mesh");
    }
    memory->destroy(dv_pair_);
    memory->create(dv_pair_, nmax_scratch_, "abrasive/wear:dv_pair");
  }
  for (size_t k = 0; k < dv_mesh_.size(); k++)
    for (int i = 0; i < nlocal; i++) dv_mesh_[k][i] = 0.0;
  for (int i = 0; i < nlocal; i++) dv_pair_[i] = 0.0;
  outputs_.sliding_local = outputs_.tau_sum_local = 0.0;
}

/* ----------------------------------------------------------------------
   a grain is "first seen" when its initial radius is still 0: inserted, created or read
------------------------------------------------------------------------- */

void FixAbrasiveWear::seen_grains(double **state)
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || state[i][RADIUS0] > 0.0) continue;
    state[i][RADIUS0] = atom->radius[i];
    state[i][MASS0] = atom->rmass[i];
    // its own hull fraction if it has one (kernelHullFraction), else its type's
    const double hull = materials_.hull_of(i, type[i]);
    state[i][HULL_LEFT] = hull * atom->rmass[i];
    state[i][REMOVED] = 0.0;
    state[i][REMOVED_PAIR] = 0.0;
    state[i][PCT_REMOVED] = 0.0;
    state[i][DEMAND] = 0.0;
    loads_->clear_grain(state[i], update->get_cur_time());
  }
}

/* ----------------------------------------------------------------------
   one sliding contact: the volume the law asks for, and the diagnostics
------------------------------------------------------------------------- */

inline void FixAbrasiveWear::abrade_contact(double *dv, int itype, double fn, double ft, double c_own,
                                            double c_sum, double r1, double r_eff, double slip)
{
  double a = 0.0;
  *dv += Abrasion::volume_removed(materials_.law(itype), fn, c_own, c_sum, r1, r_eff, slip, opt_.every,
                                  opt_.every * update->dt, &a);
  outputs_.sliding_local += 1.0;
  if (a > 0.0) outputs_.tau_sum_local += ft / (Abrasion::PI * a * a);
}

/* the cup of a grain: its first cup group, -1 for none; 0 when there are no cup groups */
inline int FixAbrasiveWear::cup_of(int mask_i) const
{
  return GrainState::cup_of(cup_bits_, mask_i);
}

/* ----------------------------------------------------------------------
   grain-wall contacts (walk_.walls): each sliding contact wears the grain by the law; every
   pressing contact feeds the loads
------------------------------------------------------------------------- */

struct FixAbrasiveWear::OnWalls {
  FixAbrasiveWear &fix;
  const double dt_slip;
  const int *mask, *type;
  const double *radius, *rmass;
  double **state;
  const double *g_kernel;
  // the grain at hand on the mesh at hand
  double *dv, c_own, r_eff, e_soft, e_true, *s;
  int pair, cup;
  bool seen;

  OnWalls(FixAbrasiveWear &f, double dt) :
    fix(f), dt_slip(dt), mask(f.atom->mask), type(f.atom->type), radius(f.atom->radius),
    rmass(f.atom->rmass), state(f.fix_state_->array_atom), g_kernel(f.materials_.kernel_moduli()),
    dv(NULL), c_own(0.0), r_eff(0.0), e_soft(0.0), e_true(0.0), s(NULL), pair(0), cup(0), seen(false) {}

  bool wall_grain(int i, int k, const ContactWalk::Mesh &mesh, double *mu)
  {
    if (!(mask[i] & fix.groupbit)) return false;
    const int jtype = mesh.wall_type;
    *mu = fix.materials_.friction(fix.materials_.pair(type[i], jtype));
    c_own = fix.materials_.compliance_of(i, type[i], g_kernel);
    const bool cylinder = mesh.form == ContactWalk::CYLINDER;
    r_eff = cylinder ? Abrasion::effective_radius_cylinder(radius[i], mesh.curvature)
                     : Abrasion::effective_radius(radius[i], mesh.curvature);
    if (r_eff <= 0.0) return false;
    pair = fix.materials_.pair(type[i], jtype);
    e_soft = fix.materials_.soft_modulus(pair);
    e_true = 2.0 / c_own;        // walls are rigid: all the deformation is the grain's
    s = state[i];
    seen = s[RADIUS0] > 0.0;
    cup = fix.cup_of(mask[i]);
    dv = fix.dv_mesh_[k];
    return true;
  }

  void wall_contact(int i, int k, const double *h, double dist, const double *n, const double *vrel,
                    double fn, double ft, bool sliding)
  {
    if (seen) fix.loads_->sample(s, k, cup, true, (double)(k + 1), pair, fn, radius[i] - dist, -dot3(vrel, n),
                                 tangential_speed(vrel, n), rmass[i], radius[i], e_soft, r_eff, e_true, 1.0);
    if (!sliding) return;                                      // sticking: no abrasion
    const double slip = tangential_speed(vrel, n) * dt_slip;
    fix.abrade_contact(&dv[i], type[i], fn, ft, c_own, c_own, radius[i], r_eff, slip);
    if (seen) fix.loads_->friction(s, k, cup, true, fn, ft * slip);
  }
};

void FixAbrasiveWear::abrade_on_walls(double dt_slip)
{
  OnWalls visit(*this, dt_slip);
  walk_.walls(visit);
}

/* ----------------------------------------------------------------------
   grain-grain contacts (walk_.pairs): each grain loses its own compliance share of the
   deformation; each pair counts once in the loads
------------------------------------------------------------------------- */

struct FixAbrasiveWear::OnGrains {
  FixAbrasiveWear &fix;
  const double dt_slip;
  const bool half_step;
  const int kind;                          // grain-grain: after the meshes of the walls
  const int *mask, *type;
  const double *radius, *rmass;
  const tagint *tag;
  double **state;
  const double *g_kernel;                  // ghosts too (pre_neighbor)
  // the grain at hand
  double c_own, *s;
  int cup;
  bool seen;

  OnGrains(FixAbrasiveWear &f, double dt, bool half) :
    fix(f), dt_slip(dt), half_step(half), kind(f.n_meshes_), mask(f.atom->mask), type(f.atom->type),
    radius(f.atom->radius), rmass(f.atom->rmass), tag(f.atom->tag), state(f.fix_state_->array_atom),
    g_kernel(f.materials_.kernel_moduli()), c_own(0.0), s(NULL), cup(0), seen(false) {}

  bool pair_grain(int i)
  {
    if (!(mask[i] & fix.groupbit)) return false;
    c_own = fix.materials_.compliance_of(i, type[i], g_kernel);
    s = state[i];
    seen = s[RADIUS0] > 0.0;
    cup = fix.cup_of(mask[i]);
    return true;
  }

  double pair_friction(int i, int j) const
  {
    return fix.materials_.friction(fix.materials_.pair(type[i], type[j]));
  }

  void pair_contact(int i, int j, double dist, const double *n, double overlap, const double *vrel,
                    double fn, double ft, bool sliding)
  {
    const double r_eff = radius[i] * radius[j] / (radius[i] + radius[j]);
    const bool counted = tag[i] < tag[j];                 // each pair once in the histograms
    const double c_partner = fix.materials_.compliance_of(j, type[j], g_kernel);
    const double m_eff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
    // after the forces the velocities are half a step behind the positions: this step's
    // contact force moves the pair's normal speed on by F_n / m* over the last half step
    const double v_app = -dot3(vrel, n) - (half_step ? 0.5 * fix.update->dt * fn / m_eff : 0.0);
    const int pair = fix.materials_.pair(type[i], type[j]);
    if (seen) fix.loads_->sample(s, kind, cup, counted, (double)(fix.n_meshes_ + tag[j]), pair, fn, overlap, v_app,
                                 tangential_speed(vrel, n), m_eff, r_eff, fix.materials_.soft_modulus(pair), r_eff,
                                 2.0 / (c_own + c_partner), c_own / (c_own + c_partner));
    if (!sliding) return;                                    // sticking: no abrasion
    const double slip = tangential_speed(vrel, n) * dt_slip;
    fix.abrade_contact(&fix.dv_pair_[i], type[i], fn, ft, c_own, c_own + c_partner, radius[i], r_eff,
                       slip);
    if (seen) fix.loads_->friction(s, kind, cup, counted, fn, ft * slip);
  }
};

void FixAbrasiveWear::abrade_on_grains(double dt_slip, bool half_step)
{
  OnGrains visit(*this, dt_slip, half_step);
  walk_.pairs(visit);
}

/* ----------------------------------------------------------------------
   remove the mass, hull first, and shrink each grain at its own constant density
------------------------------------------------------------------------- */

void FixAbrasiveWear::shrink_grains(double **state)
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  const double min_mass_fraction = opt_.min_radius * opt_.min_radius * opt_.min_radius;
  const int nmesh = (int)dv_mesh_.size();

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double dv_walls = 0.0;
    for (int k = 0; k < nmesh; k++) dv_walls += dv_mesh_[k][i];
    const double dv = dv_walls + dv_pair_[i];
    if (dv <= 0.0) continue;
    double *s = state[i];
    const double r0 = s[RADIUS0], m0 = s[MASS0];
    const double density = m0 / (4.0 / 3.0 * Abrasion::PI * r0 * r0 * r0);
    const double wanted = opt_.scale * density * dv;
    s[DEMAND] += density * dv / m0;   // asked for, whether or not the hull rule grants it
    const double dm = Abrasion::mass_removed(wanted, opt_.endosperm, rmass[i], min_mass_fraction * m0, &s[HULL_LEFT]);
    if (dm <= 0.0) continue;
    s[REMOVED] += dm;
    s[REMOVED_PAIR] += dm * dv_pair_[i] / dv;
    s[PCT_REMOVED] = 100.0 * s[REMOVED] / m0;
    for (int k = 0; k < nmesh; k++) outputs_.removed_mesh_local[k] += dm * dv_mesh_[k][i] / dv;
    rmass[i] -= dm;
    radius[i] = r0 * cbrt(rmass[i] / m0);
  }
}

double FixAbrasiveWear::initial_mass(int i) const
{
  return fix_state_->array_atom[i][MASS0];
}

double FixAbrasiveWear::bran_removed(int i) const
{
  return fix_state_->array_atom[i][REMOVED];
}

/* a fracture (fix kernel/breakage): grain i keeps `fraction` of its mass, and its hull too */
void FixAbrasiveWear::fracture(int i, double fraction)
{
  double *s = fix_state_->array_atom[i];
  atom->rmass[i] *= fraction;
  atom->radius[i] = s[RADIUS0] * cbrt(atom->rmass[i] / s[MASS0]);
  s[HULL_LEFT] *= fraction;
}

/* ----------------------------------------------------------------------
   the global outputs (wear_outputs.h), reduced when asked for
------------------------------------------------------------------------- */

double FixAbrasiveWear::compute_scalar()
{
  return outputs_.vector(WearOutputs::V_PCT, fix_state_->array_atom);
}

double FixAbrasiveWear::compute_vector(int n)
{
  return outputs_.vector(n, fix_state_->array_atom);
}

double FixAbrasiveWear::compute_array(int i, int j)
{
  return outputs_.array(i, j);
}

/* ----------------------------------------------------------------------
   restart: the grains' state is in the property/atom; the global record (wear_outputs.h)
   keeps the settings and the removal per mesh and the loads so far. Before it is written the
   walk mends the contact storages' per-atom restart sizes (a LIGGGHTS 3.8.0 bug, contact_walk.h)
------------------------------------------------------------------------- */

void FixAbrasiveWear::write_restart(FILE *fp)
{
  walk_.mend_restart_sizes();
  outputs_.write_restart(fp, opt_.law, opt_.scale);
}

void FixAbrasiveWear::restart(char *buf)
{
  outputs_.restart(buf, opt_.law, opt_.scale);
}
