/* ----------------------------------------------------------------------
   The contacts fix abrasive/wear reads, and the LIGGGHTS workarounds they need: see
   contact_walk.h
------------------------------------------------------------------------- */

#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <string.h>
#include <string>

#include "contact_walk.h"
#include "abrasion_law.h"
#include "fix_args.h"
#include "fix_mesh_surface.h"
#include "fix_wall_gran.h"
#include "force.h"
#include "modify.h"
#include "pair_gran.h"

using namespace LAMMPS_NS;

namespace {

// Switches a wall fix's per-contact storage on and off. fix wall/gran has no
// store_force_contact_stress_every; a derived class may name the protected flag, and the
// member pointer it yields works on any FixWallGran (plain C++98, no change to LIGGGHTS).
struct WallContactStorage : public FixWallGran {
  static bool FixWallGran::*flag() { return &WallContactStorage::store_force_contact_stress_; }
};

// The same for the pair style's contact-force storage, so that it can be handed back after a
// run exactly as it was before the wear fix asked for it.
struct PairContactStorage : public PairGran {
  static bool PairGran::*flag() { return &PairContactStorage::store_contact_forces_; }
  static int PairGran::*every() { return &PairContactStorage::store_contact_forces_every_; }
};

} // namespace

ContactWalk::ContactWalk(LAMMPS *lmp, const FixArgs &args) :
  Pointers(lmp),
  args_(args),
  n_meshes_(0),
  pair_store_before_(false),
  pair_every_before_(1),
  pair_contacts_(NULL),
  pair_gran_(NULL)
{
}

/* ----------------------------------------------------------------------
   the command line
------------------------------------------------------------------------- */

int ContactWalk::parse_walls(int iarg)
{
  if (iarg >= args_.narg() || strcmp(args_.word(iarg), "wall") != 0)
    args_.fail("expected 'wall' followed by fix wall/gran IDs, got", iarg < args_.narg() ? args_.word(iarg) : "end of line");
  iarg++;
  while (!args_.at_keyword(iarg)) {
    n_meshes_ += find_wall(args_.word(iarg), false)->n_meshes();
    wall_ids_.push_back(args_.word(iarg));
    iarg++;
  }
  if (wall_ids_.empty()) args_.fail("no wall fix ID after", "wall");
  return iarg;
}

/* curvature MESH [sphere|cylinder] R2 */
int ContactWalk::parse_curvature(int iarg)
{
  if (iarg + 2 >= args_.narg() || args_.is_keyword(args_.word(iarg+1)) || args_.is_keyword(args_.word(iarg+2)))
    args_.fail("curvature needs a mesh ID, optionally sphere or cylinder, and a signed radius (m); too few values after", "curvature");
  const char *mesh_id = args_.word(iarg+1);
  int form = SPHERE;
  int at = iarg + 2;
  if (strcmp(args_.word(at), "sphere") == 0 || strcmp(args_.word(at), "cylinder") == 0) {
    form = strcmp(args_.word(at), "cylinder") == 0 ? CYLINDER : SPHERE;
    if (at + 1 >= args_.narg() || args_.is_keyword(args_.word(at+1)))
      args_.fail("curvature: a signed radius (m) must follow", args_.word(at));
    at++;
  }
  const double r2 = args_.number("curvature", at);
  if (r2 == 0.0) args_.fail("curvature radius must be non-zero (flat meshes need no curvature), got", args_.word(at));
  bool found = false;
  for (size_t w = 0; w < wall_ids_.size() && !found; w++) {
    FixWallGran *wall = find_wall(wall_ids_[w].c_str(), false);
    for (int m = 0; m < wall->n_meshes(); m++)
      if (strcmp(wall->mesh_list()[m]->id, mesh_id) == 0) found = true;
  }
  if (!found) args_.fail("curvature: mesh is not in the walls of this fix", mesh_id);
  curvature_mesh_.push_back(mesh_id);
  curvature_radius_.push_back(r2);
  curvature_form_.push_back(form);
  return at + 1;
}

/* grain-grain contacts: ask the granular pair style to keep its contact forces */
void ContactWalk::request_pair_storage(const ContactWalk *first)
{
  PairGran *pg = dynamic_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pg) args_.fail("pair yes needs a granular pair style (pair_style gran ...) defined before this fix; or use 'pair no'");
  // remember how the pair style stored before any abrasive/wear fix (one defined before this
  // one knows it: this one is not in the list of fixes yet)
  if (first) {
    pair_store_before_ = first->pair_store_before_;
    pair_every_before_ = first->pair_every_before_;
  } else {
    pair_store_before_ = pg->storeContactForces();
    pair_every_before_ = pg->storeContactForcesEvery();
  }
  // on now, so that the pair style creates its storage at init; the interval is set in init
  pg->*PairContactStorage::flag() = true;
}

/* ----------------------------------------------------------------------
   at init
------------------------------------------------------------------------- */

/* the walls by ID (they may have been redefined), their meshes, curvatures and storages */
void ContactWalk::init_walls(bool thin)
{
  meshes_.clear();
  thinned_walls_.clear();
  for (size_t w = 0; w < wall_ids_.size(); w++) {
    FixWallGran *wall = find_wall(wall_ids_[w].c_str(), true);
    if (thin) thinned_walls_.push_back(wall);
    for (int m = 0; m < wall->n_meshes(); m++) {
      Mesh am;
      am.mesh = wall->mesh_list()[m];
      am.contacts = am.mesh->meshforceContactStress();
      if (!am.contacts)
        args_.fail("mesh has no stored contacts; use store_force_contact_stress yes in its wall fix:", am.mesh->id);
      am.wall_type = am.mesh->atomTypeWall();
      am.curvature = 0.0;
      am.form = FLAT;
      for (size_t c = 0; c < curvature_mesh_.size(); c++)
        if (strcmp(curvature_mesh_[c].c_str(), am.mesh->id) == 0) {
          am.curvature = 1.0 / curvature_radius_[c];
          am.form = curvature_form_[c];
        }
      meshes_.push_back(am);
    }
  }
  if ((int)meshes_.size() != n_meshes_) {
    char msg[200];
    snprintf(msg, sizeof(msg), "the walls now have %d meshes, %d when the fix was defined: the removal per mesh "
             "(f_ID[8] on) needs the same meshes; define the fix anew", (int)meshes_.size(), n_meshes_);
    args_.fail(msg);
  }
  for (size_t c = 0; c < curvature_mesh_.size(); c++) {
    bool found = false;
    for (size_t k = 0; k < meshes_.size(); k++)
      if (strcmp(curvature_mesh_[c].c_str(), meshes_[k].mesh->id) == 0) found = true;
    if (!found) args_.fail("curvature: mesh is no longer in the walls of this fix", curvature_mesh_[c].c_str());
  }
}

/* a grain of the group (bitmask groupbit) larger than a concave wall cannot touch it at one
   point: say so before running */
void ContactWalk::check_concave_radii(int groupbit) const
{
  for (size_t k = 0; k < meshes_.size(); k++) {
    if (meshes_[k].curvature >= 0.0) continue;
    double rmax = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & groupbit) && atom->radius[i] > rmax) rmax = atom->radius[i];
    double rmax_all = 0.0;
    MPI_Allreduce(&rmax, &rmax_all, 1, MPI_DOUBLE, MPI_MAX, world);
    if (Abrasion::effective_radius(rmax_all, meshes_[k].curvature) <= 0.0) {
      char msg[300];
      snprintf(msg, sizeof(msg), "curvature of mesh %s: radius %g m is smaller than a grain (radius %g m)",
               meshes_[k].mesh->id, -1.0 / meshes_[k].curvature, rmax_all);
      args_.fail(msg);
    }
  }
}

/* the pair style's storage, at an interval that serves every abrasive/wear fix and whoever
   asked for it before them */
void ContactWalk::init_pair(bool on, int every)
{
  pair_contacts_ = NULL;
  pair_gran_ = NULL;
  if (!on) return;
  PairGran *pg = dynamic_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pg || !pg->fix_contact_forces())
    args_.fail("pair yes: the granular pair style keeps no contact forces (was the pair style replaced after this fix?)");
  if (force->newton_pair)
    args_.fail("pair yes needs 'newton off' (each grain's contacts must be stored on its own process)");
  // contacts are stored by partner ID: without an atom map every partner would be unknown
  if (atom->map_style == 0)
    args_.fail("pair yes needs an atom map to find contact partners: add 'atom_modify map array' (or hash) before the box is created");
  pair_gran_ = pg;
  pair_contacts_ = pg->fix_contact_forces();
  pg->*PairContactStorage::flag() = true;
  pg->*PairContactStorage::every() = every;
}

/* ----------------------------------------------------------------------
   the storages during and between runs
------------------------------------------------------------------------- */

void ContactWalk::store_wall_contacts_for(bigint step, int every)
{
  if (thinned_walls_.empty()) return;
  const bool on = (step % every == 0);
  for (size_t w = 0; w < thinned_walls_.size(); w++) thinned_walls_[w]->*WallContactStorage::flag() = on;
}

void ContactWalk::hand_back()
{
  for (size_t w = 0; w < thinned_walls_.size(); w++) thinned_walls_[w]->*WallContactStorage::flag() = true;
  if (pair_gran_) {
    pair_gran_->*PairContactStorage::flag() = pair_store_before_;
    pair_gran_->*PairContactStorage::every() = pair_every_before_;
  }
}

void ContactWalk::mend_restart_sizes()
{
  for (size_t k = 0; k < meshes_.size(); k++) meshes_[k].contacts->pre_exchange();
  if (pair_contacts_) pair_contacts_->pre_exchange();
}

/* a wall is looked up by ID at parse time and again at each init: decks may unfix and
   redefine a wall (to change the disk speed) and the fix follows the new one */
FixWallGran *ContactWalk::find_wall(const char *wall_id, bool at_init)
{
  const char *when = at_init ? " (at run start)" : "";
  const int ifix = modify->find_fix(wall_id);
  if (ifix < 0) {
    std::string what = std::string("unknown wall fix ID") + when;
    args_.fail(what.c_str(), wall_id);
  }
  FixWallGran *wall = dynamic_cast<FixWallGran *>(modify->fix[ifix]);
  if (!wall || strncmp(modify->fix[ifix]->style, "wall/gran", 9) != 0)
    args_.fail("not a fix wall/gran", wall_id);
  if (!wall->is_mesh_wall())
    args_.fail("wall is not a mesh wall (need 'mesh n_meshes ... meshes ...')", wall_id);
  if (!wall->store_force_contact_stress())
    args_.fail("wall fix does not store its contacts: add 'store_force_contact_stress yes' to", wall_id);
  return wall;
}
