#!/usr/bin/env bash
# Drop-in check: fix abrasive/wear compiled inside the upstream LIGGGHTS 3.8.0 source tree,
# built with LIGGGHTS's own build system ('make mpi' in src/), then run on a tiny deck.
#
# Usage: fix_abrasion/dropin.sh DIR        (make dropin runs it with DIR = build/dropin)
#
#   1. unpacks the upstream source into DIR/source with ../shared/tools/liggghts-source.sh
#      (reused if already unpacked; DROPIN_CLEAN=1 starts from a fresh tree)
#   2. copies fix_abrasive_wear.{h,cpp}, abrasion_law.h and require.{h,cpp} into its src/
#   3. builds src/lmp_mpi with 'make mpi' (src/MAKE/Makefile.mpi; VTK off, C++98, one
#      g++-12 fix to finish.cpp: see below)
#   4. runs one sorghum grain held on a spinning disk and checks the removed mass is > 0
#      (and, if build/liggghts-abrasion exists, that the launcher removes the same mass)
#
# Needs only what 'make debs' installs (mpic++ from libopenmpi-dev, make, g++). Everything,
# third-party source included, stays under DIR, which is in build/ and never committed.
# Environment: DROPIN_JOBS (default 2) parallel compile jobs; DROPIN_CLEAN=1 fresh tree.
set -euo pipefail

die() { echo "dropin: $*" >&2; exit 1; }

dest=${1:?usage: dropin.sh DIR}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/.." && pwd)
source_tool=$(cd "$repo/.." && pwd)/shared/tools/liggghts-source.sh
jobs=${DROPIN_JOBS:-2}
t_start=$(date +%s)

[ -f "$source_tool" ] || die "upstream-source tool not found: $source_tool (expected at ../shared/tools/liggghts-source.sh relative to the repository)"
for f in fix_abrasive_wear.h fix_abrasive_wear.cpp abrasion_law.h require.h require.cpp; do
  [ -f "$here/$f" ] || die "missing $here/$f"
done
for tool in mpic++ make g++ tar; do
  command -v "$tool" >/dev/null || die "'$tool' not found; run 'make debs' (libopenmpi-dev, build tools) first"
done

mkdir -p "$dest"
dest=$(cd "$dest" && pwd)

# --- 1. upstream source -----------------------------------------------------------------------
if [ "${DROPIN_CLEAN:-0}" = 1 ]; then rm -rf "$dest/source" "$dest/run"; fi
lroot=$(ls -d "$dest"/source/LIGGGHTS-PUBLIC-* 2>/dev/null | head -n1 || true)
if [ -z "$lroot" ] || [ ! -f "$lroot/src/MAKE/Makefile.mpi" ]; then
  rm -rf "$dest/source"
  echo "dropin: unpacking the upstream LIGGGHTS source into $dest/source"
  lroot=$(bash "$source_tool" "$dest/source" | tail -n1)
  [ -f "$lroot/src/MAKE/Makefile.mpi" ] || die "unpacked source has no src/MAKE/Makefile.mpi: $lroot"
else
  echo "dropin: reusing the unpacked source $lroot (DROPIN_CLEAN=1 for a fresh one)"
fi
lsrc=$lroot/src

# --- 2. drop the fix in -----------------------------------------------------------------------
# cp only what changed, so that a rerun recompiles no more than it must
for f in fix_abrasive_wear.h fix_abrasive_wear.cpp abrasion_law.h require.h require.cpp; do
  cmp -s "$here/$f" "$lsrc/$f" || cp "$here/$f" "$lsrc/$f"
done

# --- 3. build with LIGGGHTS's own make system ----------------------------------------------
# 'make mpi' (src/MAKE/Makefile.mpi: mpic++ -O2), adjusted from the command line for Debian 12:
# - VTK off: Makefile.mpi hard-codes VTK 6.2, and Debian 12 ships libvtk9.1 without headers.
#   dump_mesh_vtk.{h,cpp} include VTK headers unguarded (every other VTK file checks
#   LAMMPS_VTK), so those two go aside into ../disabled-without-vtk: dump mesh/vtk is all we lose.
# - -std=gnu++98: utils.h static_casts the rvalue 'std::ostringstream() << ...' to
#   std::ostringstream&, which g++ >= 11 rejects in C++11 and later (the rvalue stream
#   operator<< now returns the stream by rvalue reference); in C++98 it is fine. (Debian patches
#   utils.h instead.) It also shows the fix needs no C++11.
# - finish.cpp:722 'if (neighbor->lists[m]->numneigh > 0)' orders a pointer against 0, an error
#   for g++ 12 in every mode (-fpermissive does not lift it): patched here to '!= NULL', which
#   is what it means. This is the one change to LIGGGHTS's own sources.
# Not 'make auto': Makefile.auto writes its probe programs with $(shell echo '\#include ...'),
# GNU make >= 4.3 (Debian 12: 4.3) keeps that backslash, so the MPI probe sees no directives,
# takes Open MPI for MPICH, links -lmpich and stops ("Could not compile and link a simple MPI
# example"). Not cmake (src/CMakeLists.txt): cmake is not among the packages of 'make debs'.
disabled=$lroot/disabled-without-vtk
mkdir -p "$disabled"
for f in dump_mesh_vtk.h dump_mesh_vtk.cpp; do
  if [ -f "$lsrc/$f" ]; then mv "$lsrc/$f" "$disabled/$f"; fi
done
# dependency files of an earlier build may still name the header that went aside
rm -f "$lsrc/Obj_mpi/dump_mesh_vtk.o" $(grep -l dump_mesh_vtk "$lsrc"/Obj_mpi/*.d 2>/dev/null || true)
if grep -q 'neighbor->lists\[m\]->numneigh > 0' "$lsrc/finish.cpp"; then
  sed -i 's/neighbor->lists\[m\]->numneigh > 0/neighbor->lists[m]->numneigh != NULL/' "$lsrc/finish.cpp"
fi
grep -q 'neighbor->lists\[m\]->numneigh != NULL' "$lsrc/finish.cpp" || die "could not patch finish.cpp (pointer > 0)"
make_vars=(
  "CCFLAGS=-O2 -funroll-loops -fstrict-aliasing -Wall -Wno-unused-result -fPIC -std=gnu++98"
  "LMP_INC=-DLAMMPS_GZIP" "VTK_INC=" "VTK_PATH=" "VTK_LIB="
)
build_log=$dest/build.log
echo "dropin: building LIGGGHTS with 'make -j$jobs mpi' (VTK off, -std=gnu++98) in $lsrc (log: $build_log)"
t_build=$(date +%s)
if ! (cd "$lsrc" && make -j"$jobs" mpi "${make_vars[@]}") >"$build_log" 2>&1; then
  grep -n -B2 -A6 -m5 "error:\|Error [0-9]\|No rule" "$build_log" >&2 || tail -n 40 "$build_log" >&2
  die "LIGGGHTS build failed; see $build_log"
fi
exe=$lsrc/lmp_mpi
[ -x "$exe" ] || die "build finished but $exe is missing; see $build_log"
grep -q '"fix_abrasive_wear.h"' "$lsrc/style_fix.h" || die "fix_abrasive_wear.h is not in the generated style_fix.h"
t_built=$(date +%s)
echo "dropin: built $exe in $((t_built - t_build)) s"

# --- 4. a tiny deck: one sorghum grain held on a disk spinning at 1500 rpm ------------------
# (held_grain_deck of tests/integration/test_fix_abrasive_wear.py)
run=$dest/run
rm -rf "$run"
mkdir -p "$run"
cat > "$run/plate.stl" <<'EOF'
solid plate
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0.05 -0.05 0
vertex 0.05 0.05 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0.05 0.05 0
vertex -0.05 0.05 0
endloop
endfacet
endsolid plate
EOF
cat > "$run/in.held_grain" <<'EOF'
# one sorghum grain (R 1.79 mm, 1265 kg/m3) pressed 10 um into a disk spinning at 157 rad/s
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.05 0.05 -0.05 0.05 -0.01 0.02 units box
create_box 2 box
fix m1 all property/global youngsModulus peratomtype 5e7 5e7
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 2 0.4 0.65 0.65 0.65
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
neighbor 0.0005 bin
neigh_modify delay 0
fix disk all mesh/surface/stress file plate.stl type 2 surface_ang_vel origin 0 0 0 axis 0 0 1 omega 157
fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes disk store_force_contact_stress yes
create_atoms 1 single 0.02 0 0.00178 units box
set atom 1 diameter 0.00358 density 1265
fix wear all abrasive/wear wall walls shear_modulus 1e9 1e9
thermo_style custom step f_wear[1] f_wear[2] f_wear[5] f_wear[6]
thermo_modify format float %.10g
thermo 50
run 300
EOF
echo "dropin: running the held-grain deck with $exe"
# not '-screen none': LIGGGHTS 3.8 then crashes printing while it reads an STL
if ! (cd "$run" && "$exe" -in in.held_grain -log log.liggghts -echo none) >"$run/screen.txt" 2>&1; then
  tail -n 30 "$run/screen.txt" >&2
  die "the deck failed; see $run/log.liggghts"
fi
last_removed() {
  awk '
    /^ *Step / { inblock = 1; next }
    /^Loop time/ { inblock = 0 }
    inblock && NF == 5 && $1 ~ /^[0-9]+$/ { last = $2 }
    END { print last }' "$1"
}
removed=$(last_removed "$run/log.liggghts")
[ -n "$removed" ] || die "no thermo output in $run/log.liggghts"
# cross-check, when 'make build' has made it: the launcher on Debian's libliggghts, same deck
launcher=$repo/build/liggghts-abrasion
if [ -x "$launcher" ]; then
  mkdir -p "$run/launcher"
  cp "$run/plate.stl" "$run/in.held_grain" "$run/launcher/"
  if (cd "$run/launcher" && "$launcher" -in in.held_grain -log log.liggghts -echo none) >"$run/launcher/screen.txt" 2>&1; then
    ref=$(last_removed "$run/launcher/log.liggghts")
    if awk -v a="$removed" -v b="$ref" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b > 0 && d <= 1e-8 * b) }'; then
      echo "dropin: same removed mass as build/liggghts-abrasion (Debian's libliggghts): $ref kg"
    else
      echo "dropin: WARNING: build/liggghts-abrasion removed $ref kg on the same deck, the drop-in build $removed kg" >&2
    fi
  else
    echo "dropin: WARNING: build/liggghts-abrasion failed on the deck (see $run/launcher); no cross-check" >&2
  fi
fi
t_end=$(date +%s)
if awk -v m="$removed" 'BEGIN { exit !(m + 0 > 0) }'; then
  echo "dropin: OK: fix abrasive/wear built inside LIGGGHTS's src/ and removed $removed kg in 300 steps"
  echo "dropin: total $((t_end - t_start)) s (build $((t_built - t_build)) s)"
else
  die "removed mass is '$removed', expected > 0; see $run/log.liggghts"
fi
