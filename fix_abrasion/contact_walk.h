/* -*- c++ -*- ----------------------------------------------------------
   The contacts fix abrasive/wear reads, as LIGGGHTS computed them in the step: grain-wall
   contacts from the per-contact storage of the wall fixes' meshes (fix wall/gran
   'store_force_contact_stress yes'), grain-grain contacts from the granular pair style's stored
   contact forces. With the LIGGGHTS 3.8.0 workarounds this needs: the walls' storage switched
   on only on the wear fix's steps, the pair style's storage asked for and handed back after a
   run as it was, and the storages' per-atom restart sizes recounted before a restart is written.

   walls(visit) and pairs(visit) go over every contact that presses, with its normal, its slip
   velocity and whether it slides (the Coulomb limit, eq 18); the visitor, a template argument
   inlined into the loops, does the wear and the loads (no allocation, no lookup in the loops).
------------------------------------------------------------------------- */

#ifndef LMP_CONTACT_WALK_H
#define LMP_CONTACT_WALK_H

#include <math.h>
#include <string>
#include <vector>
#include "pointers.h"
#include "atom.h"
#include "domain.h"
#include "fix_contact_property_atom.h"
#include "fix_contact_property_atom_wall.h"

namespace LAMMPS_NS {

namespace ContactGeometry {

// LIGGGHTS clips a sliding contact's tangential force to exactly mu F_n, so only round-off
// separates the two; a sticking contact's |F_t| also holds tangential damping and may pass
// mu F_n for a step without sliding: the test is two-sided, |F_t| = mu F_n within this.
const double SLIDING_TOLERANCE = 1e-6;

inline double dot3(const double *a, const double *b) { return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }

// Tangential part of the slip velocity at a contact, projected off the unit normal n.
inline double tangential_speed(const double *vrel, const double *n)
{
  const double vn = dot3(vrel, n);
  const double t0 = vrel[0] - vn*n[0], t1 = vrel[1] - vn*n[1], t2 = vrel[2] - vn*n[2];
  return sqrt(t0*t0 + t1*t1 + t2*t2);
}

// Normal force (along unit normal n, > 0 when pressing) and magnitude of the tangential force
// of contact force f; true when the contact presses and is at the Coulomb limit (eq 18).
inline bool sliding_contact(const double *f, const double *n, double mu, double *fn, double *ft)
{
  *fn = dot3(f, n);
  if (*fn <= 0.0) return false;
  const double t0 = f[0] - *fn*n[0], t1 = f[1] - *fn*n[1], t2 = f[2] - *fn*n[2];
  *ft = sqrt(t0*t0 + t1*t1 + t2*t2);
  return fabs(*ft - mu * *fn) <= SLIDING_TOLERANCE * mu * *fn;
}

}

class ContactWalk : protected Pointers {
 public:
  // how the grain meets a curved mesh: a sphere (doubly curved) or a cylinder (the cup's side)
  enum Form { FLAT = 0, SPHERE = 1, CYLINDER = 2 };

  // one mesh of one wall fix, with what its contacts need (resolved in init)
  struct Mesh {
    class FixMeshSurface *mesh;
    class FixContactPropertyAtomWall *contacts;
    int wall_type;
    int form;
    double curvature;           // 1/R2 of the surface as the grain meets it (0 flat)
  };

  // args: the fix's command line, whose errors name the fix
  ContactWalk(class LAMMPS *lmp, const class FixArgs &args);

  // the command line: 'wall ID ...' at iarg; 'curvature MESH [sphere|cylinder] R2' at iarg
  int parse_walls(int iarg);
  int parse_curvature(int iarg);
  // grain-grain contacts: ask the granular pair style to keep its contact forces; first: the
  // walk of another wear fix that asked before this one (it knows the storage as it was), or NULL
  void request_pair_storage(const ContactWalk *first);

  // at init: the walls by ID (decks may redefine them), their meshes, curvatures and storages;
  // thin: store the walls' contacts only on the steps the caller asks for
  void init_walls(bool thin);
  // at init, after init_walls: no grain of the group (bitmask groupbit) too large for a concave mesh
  void check_concave_radii(int groupbit) const;
  // at init: the pair style's storage at interval `every` (on = false: no grain contacts)
  void init_pair(bool on, int every);
  // the interval another consumer had asked of the pair style before, 0 for none
  int pair_every_before() const { return pair_store_before_ ? pair_every_before_ : 0; }

  int n_meshes() const { return n_meshes_; }
  const std::vector<Mesh> &meshes() const { return meshes_; }
  bool reads_pairs() const { return pair_contacts_ != NULL; }

  // before the walls compute a step's contacts: store them only on the steps that are read
  void store_wall_contacts_for(bigint step, int every);
  // between runs the walls and the pair style store as they were asked to before
  void hand_back();
  // LIGGGHTS 3.8.0: the contact storages report a per-atom restart size from a stale count of
  // partners (maxtouch_, refreshed only at exchange), so read_restart overruns atom->extra;
  // their pre_exchange() recounts it (Modify writes the global records before the sizes)
  void mend_restart_sizes();

  // grain-wall contacts of the owned grains; the visitor's
  //   bool wall_grain(int i, int k, const Mesh &mesh, double *mu)   (false: skip the grain)
  //   void wall_contact(int i, int k, const double *h, double dist, const double *n,
  //                     const double *vrel, double fn, double ft, bool sliding)
  // h: force on the grain, vector from the contact point to its centre, the wall's velocity there
  template <class Visitor> void walls(Visitor &visit) const;

  // grain-grain contacts of the owned grains, each seen from both of its grains; the visitor's
  //   bool pair_grain(int i)   (false: skip the grain)
  //   double pair_friction(int i, int j)
  //   void pair_contact(int i, int j, double dist, const double *n, double overlap,
  //                     const double *vrel, double fn, double ft, bool sliding)
  template <class Visitor> void pairs(Visitor &visit) const;

 private:
  const class FixArgs &args_;
  std::vector<std::string> wall_ids_;        // resolved anew in init(): decks may redefine walls
  int n_meshes_;                             // meshes of the walls at definition
  std::vector<std::string> curvature_mesh_;  // mesh IDs named by 'curvature'
  std::vector<double> curvature_radius_;     // their signed radii (m)
  std::vector<int> curvature_form_;          // SPHERE or CYLINDER

  // the pair style's contact storage as it was before any abrasive/wear fix asked for it
  bool pair_store_before_;
  int pair_every_before_;

  std::vector<Mesh> meshes_;
  std::vector<class FixWallGran *> thinned_walls_;  // walls told to store contacts only on our steps
  class FixContactPropertyAtom *pair_contacts_;
  class PairGran *pair_gran_;

  class FixWallGran *find_wall(const char *wall_id, bool at_init);
};

/* ----------------------------------------------------------------------
   grain-wall contacts: stored per (grain, triangle) as force on the grain,
   vector from contact point to grain centre, surface velocity of the wall there
------------------------------------------------------------------------- */

template <class Visitor>
void ContactWalk::walls(Visitor &visit) const
{
  using namespace ContactGeometry;
  const int nlocal = atom->nlocal;
  double **v = atom->v;
  double **omega = atom->omega;

  for (size_t k = 0; k < meshes_.size(); k++) {
    FixContactPropertyAtomWall *contacts = meshes_[k].contacts;
    for (int i = 0; i < nlocal; i++) {
      const int ncontacts = contacts->n_partner(i);
      double mu = 0.0;
      if (ncontacts == 0 || !visit.wall_grain(i, (int)k, meshes_[k], &mu)) continue;
      for (int p = 0; p < ncontacts; p++) {
        const double *h = contacts->contacthistory(i, p);   // fx fy fz, delta, v_wall
        const double dist = sqrt(dot3(&h[3], &h[3]));
        if (dist <= 0.0) continue;
        const double n[3] = {h[3] / dist, h[4] / dist, h[5] / dist};
        double fn, ft = 0.0;
        const bool sliding = sliding_contact(h, n, mu, &fn, &ft);
        if (fn <= 0.0) continue;                               // not pressing
        // contact point at -dist n from the centre; slip = grain surface velocity - wall velocity
        const double *w = omega[i];
        const double vrel[3] = {
          v[i][0] - dist * (w[1]*n[2] - w[2]*n[1]) - h[6],
          v[i][1] - dist * (w[2]*n[0] - w[0]*n[2]) - h[7],
          v[i][2] - dist * (w[0]*n[1] - w[1]*n[0]) - h[8]};
        visit.wall_contact(i, (int)k, h, dist, n, vrel, fn, ft, sliding);
      }
    }
  }
}

/* ----------------------------------------------------------------------
   grain-grain contacts: stored by the pair style per (grain, partner tag) as force on the grain
------------------------------------------------------------------------- */

template <class Visitor>
void ContactWalk::pairs(Visitor &visit) const
{
  using namespace ContactGeometry;
  const int nlocal = atom->nlocal;
  const double *radius = atom->radius;
  double **x = atom->x;
  double **v = atom->v;
  double **omega = atom->omega;
  FixContactPropertyAtom *contacts = pair_contacts_;

  for (int i = 0; i < nlocal; i++) {
    const int ncontacts = contacts->n_partner(i);
    if (ncontacts == 0 || !visit.pair_grain(i)) continue;
    for (int p = 0; p < ncontacts; p++) {
      int j = atom->map(contacts->partner(i, p));
      if (j < 0) continue;
      j = domain->closest_image(i, j);
      const double *f = contacts->contacthistory(i, p);   // force on i, torque on i
      const double d[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const double dist = sqrt(dot3(d, d));
      if (dist <= 0.0) continue;
      const double n[3] = {d[0] / dist, d[1] / dist, d[2] / dist};
      double fn, ft = 0.0;
      const bool sliding = sliding_contact(f, n, visit.pair_friction(i, j), &fn, &ft);
      if (fn <= 0.0) continue;                               // not pressing
      // contact point splits the overlap evenly: distance ci from i, cj from j
      const double overlap = radius[i] + radius[j] - dist;
      const double ci = radius[i] - 0.5 * overlap, cj = radius[j] - 0.5 * overlap;
      const double *wi = omega[i], *wj = omega[j];
      const double vrel[3] = {
        v[i][0] - v[j][0] - ci * (wi[1]*n[2] - wi[2]*n[1]) - cj * (wj[1]*n[2] - wj[2]*n[1]),
        v[i][1] - v[j][1] - ci * (wi[2]*n[0] - wi[0]*n[2]) - cj * (wj[2]*n[0] - wj[0]*n[2]),
        v[i][2] - v[j][2] - ci * (wi[0]*n[1] - wi[1]*n[0]) - cj * (wj[0]*n[1] - wj[1]*n[0])};
      visit.pair_contact(i, j, dist, n, overlap, vrel, fn, ft, sliding);
    }
  }
}

}

#endif
