/* -*- c++ -*- ----------------------------------------------------------
   The command line of fix abrasive/wear and fix kernel/breakage: the words after the fix's
   style, read with the fix's keywords (a list of values runs up to the next keyword), every
   bad word refused with an error that names the fix, the keyword and the word.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_ARGS_H
#define LMP_FIX_ARGS_H

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixArgs {
 public:
  // keywords: the fix's keywords, NULL-terminated; error and fix name the culprit
  FixArgs(class Error *error, class Fix *fix, int narg, char **arg, const char *const *keywords);

  int narg() const { return narg_; }
  const char *word(int at) const { return arg_[at]; }
  bool is_keyword(const char *word) const;
  // at the end of the line, or at a keyword
  bool at_keyword(int at) const { return at >= narg_ || is_keyword(arg_[at]); }

  // the fix's error "WHAT 'WORD'"; does not return
  void fail(const char *what, const char *word) const;
  // the fix's error MSG, as it is; does not return
  void fail(const char *msg) const;
  // arg[at] as a finite number; a missing word or one that is no number is refused
  double number(const char *keyword, int at) const;
  // the numbers from `at` up to the next keyword into values (none allowed: the caller says
  // whether that is missing), one for every atom type or one per type; returns the next index
  int per_type(const char *keyword, const char *what, int at, int ntypes, std::vector<double> &values) const;
  // group IDs from `at` up to the next keyword (at least one, each defined); the next index
  int groups(const char *keyword, int at, class Group *group, std::vector<std::string> &ids) const;
  // at run start: the bitmasks of those groups, in order (a deck may have deleted one)
  void group_bits(const char *keyword, class Group *group, const std::vector<std::string> &ids,
                  std::vector<int> &bits) const;

 private:
  class Error *error_;
  class Fix *fix_;
  int narg_;
  char **arg_;
  const char *const *keywords_;
};

}

#endif
