/* -*- c++ -*- ----------------------------------------------------------
   require: stop an input deck with a clear message when a condition on its
   variables fails. LIGGGHTS 3.8's 'quit' exits with status 0 and its 'if'
   cannot compare strings, so decks had no clean way to refuse bad -var values.

     require "BOOLEAN" "MESSAGE"          error MESSAGE unless BOOLEAN holds
     require file PATH "MESSAGE"          error MESSAGE unless PATH can be read
     require one_of VALUE A B C ... "MESSAGE"   error MESSAGE unless VALUE is one of A B C ...

   BOOLEAN uses the syntax of the 'if' command; a word in it that is not a number (a -var
   given a word where a number belongs) fails the requirement too. MESSAGE should name the
   variable.
------------------------------------------------------------------------- */

#ifdef COMMAND_CLASS

CommandStyle(require,Require)

#else

#ifndef LMP_REQUIRE_H
#define LMP_REQUIRE_H

#include "pointers.h"

namespace LAMMPS_NS {

class Require : protected Pointers {
 public:
  Require(class LAMMPS *);
  void command(int, char **);
};

}

#endif
#endif
