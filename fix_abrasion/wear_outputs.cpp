/* ----------------------------------------------------------------------
   The outputs of fix abrasive/wear: see wear_outputs.h
------------------------------------------------------------------------- */

#include <mpi.h>
#include <stdio.h>

#include "wear_outputs.h"
#include "contact_walk.h"
#include "wear_materials.h"
#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace WearColumns;

namespace {

// Version of the global restart record of this fix (7: removal per mesh, the number of cups and
// the loads' histograms per cup of 7 quantities a kind, 101 state columns with the open
// loadings, their shares, onsets and regimes).
const double RESTART_VERSION = 7.0;

} // namespace

WearOutputs::WearOutputs(LAMMPS *lmp, Fix *fix) :
  Pointers(lmp),
  sliding_local(0.0),
  tau_sum_local(0.0),
  fix_(fix),
  n_meshes_(0),
  n_cups_(1),
  loads_(NULL),
  vector_step_(-1),
  array_step_(-1),
  sampling_warned_(false)
{
}

void WearOutputs::declare(int n_meshes, int n_cups, ContactLoads *loads)
{
  n_meshes_ = n_meshes;
  n_cups_ = n_cups;
  loads_ = loads;
  fix_->scalar_flag = 1;
  fix_->vector_flag = 1;
  fix_->size_vector = V_FIXED + n_meshes_;
  fix_->global_freq = 1;
  fix_->extscalar = 0;
  fix_->extvector = -1;     // masses and the contact count add up over grains; the rest do not
  fix_->extlist = new int[fix_->size_vector];
  const int extensive[V_FIXED] = {1, 0, 1, 1, 1, 0, 0};
  for (int k = 0; k < fix_->size_vector; k++) fix_->extlist[k] = k < V_FIXED ? extensive[k] : 1;
  vector_.assign(fix_->size_vector, 0.0);
  removed_mesh_local.assign(n_meshes_, 0.0);
  fix_->peratom_flag = 1;
  fix_->size_peratom_cols = NOUT;
  fix_->peratom_freq = 1;
  // the loads' histograms: counts per bin and the frictional work, per cup and kind of contact
  fix_->array_flag = 1;
  fix_->size_array_rows = loads_->array_rows();
  fix_->size_array_cols = loads_->array_cols();
  fix_->extarray = 0;
  array_.assign(fix_->size_array_rows * fix_->size_array_cols, 0.0);
}

/* ----------------------------------------------------------------------
   the global vector and array, reduced once a step when asked for
------------------------------------------------------------------------- */

double WearOutputs::vector(int n, double **state)
{
  reduce_vector(state);
  return vector_[n];
}

double WearOutputs::array(int i, int j)
{
  reduce_array();
  return array_[i * fix_->size_array_cols + j];
}

void WearOutputs::reduce_vector(double **state)
{
  if (vector_step_ == update->ntimestep) return;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int groupbit = fix_->groupbit;
  // the sums over grains and processes, then the removal on each mesh
  enum { S_REMOVED, S_MASS0, S_PAIR, S_SLIDING, S_TAU, S_GRAINS, S_NO_HULL, S_FIXED };
  const int n = S_FIXED + n_meshes_;
  std::vector<double> local(n, 0.0), all(n, 0.0);
  local[S_SLIDING] = sliding_local;
  local[S_TAU] = tau_sum_local;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || state[i][RADIUS0] <= 0.0) continue;
    local[S_REMOVED] += state[i][REMOVED];
    local[S_MASS0] += state[i][MASS0];
    local[S_PAIR] += state[i][REMOVED_PAIR];
    local[S_GRAINS] += 1.0;
    if (state[i][HULL_LEFT] <= 0.0) local[S_NO_HULL] += 1.0;
  }
  for (int k = 0; k < n_meshes_; k++) local[S_FIXED + k] = removed_mesh_local[k];
  MPI_Allreduce(&local[0], &all[0], n, MPI_DOUBLE, MPI_SUM, world);
  vector_[V_REMOVED] = all[S_REMOVED];
  vector_[V_PCT] = all[S_MASS0] > 0.0 ? 100.0 * all[S_REMOVED] / all[S_MASS0] : 0.0;
  vector_[V_WALLS] = all[S_REMOVED] - all[S_PAIR];
  vector_[V_PAIR] = all[S_PAIR];
  vector_[V_SLIDING] = all[S_SLIDING];
  vector_[V_TAU] = all[S_SLIDING] > 0.0 ? all[S_TAU] / all[S_SLIDING] : 0.0;
  vector_[V_NO_HULL] = all[S_GRAINS] > 0.0 ? 100.0 * all[S_NO_HULL] / all[S_GRAINS] : 0.0;
  for (int k = 0; k < n_meshes_; k++) vector_[V_FIXED + k] = all[S_FIXED + k];
  vector_step_ = update->ntimestep;
}

/* the loads' histograms summed over processes, with the bins' lower edges */
void WearOutputs::reduce_array()
{
  if (array_step_ == update->ntimestep) return;
  loads_->reduce_array(world, &array_[0]);
  array_step_ = update->ntimestep;
}

/* ----------------------------------------------------------------------
   the loads see an impact only if an update falls inside it: warn when the fix's interval is
   above half the soft Hertz contact time of the smallest grain at 3 m/s, on a wall or on its
   like (the shortest contacts of the run)
------------------------------------------------------------------------- */

void WearOutputs::check_sampling(const WearMaterials &materials, const ContactWalk &walk, int every)
{
  const int nlocal = atom->nlocal;
  const int groupbit = fix_->groupbit;
  double r_local = 1e300, r = 0.0;
  for (int i = 0; i < nlocal; i++)
    if ((atom->mask[i] & groupbit) && atom->radius[i] < r_local) r_local = atom->radius[i];
  MPI_Allreduce(&r_local, &r, 1, MPI_DOUBLE, MPI_MIN, world);
  if (r == 1e300) return;                      // no grain yet
  double mine[2] = {0.0, 0.0}, found[2] = {0.0, 0.0};   // the smallest grain's mass and type
  for (int i = 0; i < nlocal && mine[0] == 0.0; i++)
    if ((atom->mask[i] & groupbit) && atom->radius[i] == r) {
      mine[0] = atom->rmass[i];
      mine[1] = atom->type[i];
    }
  MPI_Allreduce(mine, found, 2, MPI_DOUBLE, MPI_MAX, world);
  const double m = found[0];
  const int itype = (int)found[1];
  const double v = 3.0;
  double t_c = loads_->contact_time(materials.pair(itype, itype), 0.5 * m, 0.5 * r, materials.soft_modulus(materials.pair(itype, itype)), v);
  for (size_t k = 0; k < walk.meshes().size(); k++) {
    const int pair = materials.pair(itype, walk.meshes()[k].wall_type);
    const double t_wall = loads_->contact_time(pair, m, r, materials.soft_modulus(pair), v);
    if (t_wall < t_c) t_c = t_wall;
  }
  if (every * update->dt > 0.5 * t_c && !sampling_warned_) {
    sampling_warned_ = true;                    // once: a deck's later runs need not repeat it
    if (comm->me != 0) return;
    char msg[300];
    snprintf(msg, sizeof(msg), "fix abrasive/wear: every %d times dt %g s = %g s exceeds half the soft Hertz "
             "contact time %g s of the smallest grain at 3 m/s: short impacts may be missed by the loads",
             every, update->dt, every * update->dt, t_c);
    error->warning(FLERR, msg);
  }
}

/* ----------------------------------------------------------------------
   restart: the grains' state is in the property/atom; the global record keeps the settings
   and the removal per mesh and the histograms so far
------------------------------------------------------------------------- */

void WearOutputs::write_restart(FILE *fp, const Abrasion::Law &law, double scale)
{
  std::vector<double> mesh_all(n_meshes_ > 0 ? n_meshes_ : 1, 0.0);
  if (n_meshes_ > 0)
    MPI_Allreduce(&removed_mesh_local[0], &mesh_all[0], n_meshes_, MPI_DOUBLE, MPI_SUM, world);
  std::vector<double> &hist_local = loads_->histograms();
  std::vector<double> hist_all(hist_local.size(), 0.0);
  MPI_Allreduce(&hist_local[0], &hist_all[0], (int)hist_all.size(), MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0) {
    std::vector<double> list(6 + n_meshes_ + hist_all.size());
    list[0] = RESTART_VERSION;
    list[1] = (double)law.model;
    list[2] = (double)law.per;
    list[3] = scale;
    list[4] = (double)n_meshes_;
    list[5] = (double)n_cups_;
    for (int k = 0; k < n_meshes_; k++) list[6 + k] = mesh_all[k];
    for (size_t b = 0; b < hist_all.size(); b++) list[6 + n_meshes_ + b] = hist_all[b];
    int size = (int)list.size() * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&list[0], sizeof(double), list.size(), fp);
  }
}

void WearOutputs::restart(const char *buf, const Abrasion::Law &law, double scale)
{
  const double *list = (const double *)buf;
  if (list[0] != RESTART_VERSION)
    error->fix_error(FLERR, fix_, "restart file was written by another version of fix abrasive/wear");
  if ((int)list[1] != (int)law.model || (int)list[2] != (int)law.per || list[3] != scale)
    error->warning(FLERR, "fix abrasive/wear: model, per or scale differ from the restart file; removal goes on with the new settings");
  if ((int)list[4] != n_meshes_) {
    error->warning(FLERR, "fix abrasive/wear: the walls have another number of meshes than in the restart file; the removal per mesh starts from 0");
    return;
  }
  // the totals so far, held by one process (they are sums over processes)
  for (int k = 0; k < n_meshes_; k++) removed_mesh_local[k] = comm->me == 0 ? list[6 + k] : 0.0;
  if ((int)list[5] != n_cups_) {
    error->warning(FLERR, "fix abrasive/wear: another number of cups than in the restart file; the loads' histograms start from 0");
    return;
  }
  std::vector<double> &hist_local = loads_->histograms();
  for (size_t b = 0; b < hist_local.size(); b++)
    hist_local[b] = comm->me == 0 ? list[6 + n_meshes_ + b] : 0.0;
}
