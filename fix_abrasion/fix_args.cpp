/* ----------------------------------------------------------------------
   The command line of the abrasion fixes: see fix_args.h
------------------------------------------------------------------------- */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fix_args.h"
#include "error.h"
#include "fix.h"
#include "group.h"

using namespace LAMMPS_NS;

FixArgs::FixArgs(Error *error, Fix *fix, int narg, char **arg, const char *const *keywords) :
  error_(error), fix_(fix), narg_(narg), arg_(arg), keywords_(keywords)
{
}

bool FixArgs::is_keyword(const char *word) const
{
  for (int k = 0; keywords_[k]; k++)
    if (strcmp(word, keywords_[k]) == 0) return true;
  return false;
}

void FixArgs::fail(const char *what, const char *word) const
{
  std::string msg = std::string(what) + " '" + word + "'";
  error_->fix_error(FLERR, fix_, msg.c_str());
}

void FixArgs::fail(const char *msg) const
{
  error_->fix_error(FLERR, fix_, msg);
}

double FixArgs::number(const char *keyword, int at) const
{
  if (at >= narg_) fail("missing value after", keyword);
  const char *word = arg_[at];
  char *end = NULL;
  const double value = strtod(word, &end);
  if (end == word || *end != '\0') {
    std::string what = std::string(keyword) + " expects a number, got";
    fail(what.c_str(), word);
  }
  if (!isfinite(value)) {
    std::string what = std::string(keyword) + " expects a finite number, got";
    fail(what.c_str(), word);
  }
  return value;
}

int FixArgs::per_type(const char *keyword, const char *what, int at, int ntypes,
                      std::vector<double> &values) const
{
  values.clear();
  while (!at_keyword(at)) {
    values.push_back(number(keyword, at));
    at++;
  }
  if (values.size() > 1 && (int)values.size() != ntypes) {
    char msg[200];
    snprintf(msg, sizeof(msg), "%s needs one %s, or one per atom type (%d); got %d",
             keyword, what, ntypes, (int)values.size());
    error_->fix_error(FLERR, fix_, msg);
  }
  return at;
}

int FixArgs::groups(const char *keyword, int at, Group *group, std::vector<std::string> &ids) const
{
  while (!at_keyword(at)) {
    if (group->find(arg_[at]) < 0) {
      std::string what = std::string(keyword) + ": unknown group";
      fail(what.c_str(), arg_[at]);
    }
    ids.push_back(arg_[at]);
    at++;
  }
  if (ids.empty()) fail("no group ID after", keyword);
  return at;
}

void FixArgs::group_bits(const char *keyword, Group *group, const std::vector<std::string> &ids,
                         std::vector<int> &bits) const
{
  bits.clear();
  for (size_t c = 0; c < ids.size(); c++) {
    const int g = group->find(ids[c].c_str());
    if (g < 0) {
      std::string what = std::string(keyword) + ": group no longer defined (at run start)";
      fail(what.c_str(), ids[c].c_str());
    }
    bits.push_back(group->bitmask[g]);
  }
}
