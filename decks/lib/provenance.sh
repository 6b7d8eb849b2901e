#!/bin/sh
# What a run ran, into OUT/provenance.txt: the commit of the deck folder's checkout (and
# whether the checkout has changes not committed), and the sha256 of the deck, the files it
# includes and the generator of its samples (lib/sample.py), the calibration, the grain presets
# its cups use (from OUT/run_info.txt), the meshes, the run's own copy of its deck
# (OUT/deck/in.tadd, lib/run_deck.py) with its mill's manifest.txt, and the sample it read
# (OUT/deck/sample_cupK.in, the placements of the first wave). The deck runs it once its
# grains are generated (LIGGGHTS's shell, on process 0):
#   provenance.sh OUT DECK_DIR DECK_FILE MESH_DIR MESH_FILE...
# Each file line is 'sha256 HASH NAME', NAME relative to the deck folder (deck/...), to the
# mesh folder (meshes/...) or to the run folder (run/...).
out=$1; deck=$2; deck_file=$3; meshes=$4
shift 4
file="$out/provenance.txt"
commit=$(git -C "$deck" rev-parse HEAD 2>/dev/null)
if [ -n "$commit" ]; then
  echo "commit $commit" > "$file"
  if [ -n "$(git -C "$deck" status --porcelain --untracked-files=no 2>/dev/null)" ]; then
    echo "dirty yes" >> "$file"
  else
    echo "dirty no" >> "$file"
  fi
else
  echo "commit not a git checkout" > "$file"
  echo "dirty unknown" >> "$file"
fi
hash() {  # NAME PATH
  if [ -f "$2" ]; then
    echo "sha256 $(sha256sum "$2" | cut -d' ' -f1) $1" >> "$file"
  else
    echo "sha256 missing $1" >> "$file"
  fi
}
hash deck/in.tadd "$deck_file"
hash deck/calibration.in "$deck/calibration.in"
for f in checks.in grain_defaults.in sample.py run_deck.py; do
  hash "deck/lib/$f" "$deck/lib/$f"
done
for g in $(sed -n 's/^cup[0-9][0-9]* //p' "$out/run_info.txt" | sort -u); do
  hash "deck/grains/$g.in" "$deck/grains/$g.in"
done
hash meshes/geometry.in "$meshes/geometry.in"
for m in "$@"; do
  hash "meshes/$m" "$meshes/$m"
done
hash run/deck/in.tadd "$out/deck/in.tadd"
hash run/deck/manifest.txt "$out/deck/manifest.txt"
for s in "$out"/deck/sample_cup*.in; do
  [ -f "$s" ] && hash "run/deck/$(basename "$s")" "$s"
done
