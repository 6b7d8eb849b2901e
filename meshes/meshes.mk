# meshes/meshes.mk -- TADD wall meshes (gmsh .geo -> ASCII STL), included by the
# top-level Makefile and run from the repository root.
#
#   make meshes                                  build/meshes/{disk,cups,plate}.stl
#   make meshes CUP_CIRCLE_RADIUS=0.09 CUP_GAP=0.001   other geometry
#
# An STL is rebuilt when its .geo changes or when one of the parameters passed
# to it changes (the -setnumber flags are recorded in build/meshes/*.flags).
# Parameters (metres; see meshes/README.md for why these values). The geometry that the deck
# needs too (disk, cups, gap) has its defaults in meshes/geometry.in; the rest is mesh only.

MESH_SRC  := meshes
# MAX_CUPS, the most cups a mill has, and CUP_PHASE_DEG_N, cup 1's angle on a mill of N cups
# (both generated from the model by make model)
include $(MESH_SRC)/limits.mk
include $(MESH_SRC)/cup_angle.mk
# a default of meshes/geometry.in: the number on its 'variable mesh_NAME equal VALUE' line
mesh_geometry = $(shell awk '$$1 == "variable" && $$2 == "mesh_$(1)" && $$3 == "equal" { print $$4 }' $(MESH_SRC)/geometry.in)

DISK_RADIUS       ?= $(call mesh_geometry,disk_radius)
# the deck's disk (speed fast): 12 sectors x 2 rings, 36 triangles, 1.06-1.15x faster a step than
# the 168 of the reference disk (disk_reference.stl, -var speed reference); the disk is flat and
# its spin is the mesh's surface velocity, so a coarse mesh is the same surface, but its fewer
# triangle edges let the bed run 8-12 % faster (bench/RESULTS.md, "Speed settings": with the
# other fast settings the flow and removal are the reference's)
DISK_SEGMENTS     ?= 12
DISK_RINGS        ?= 2
DISK_REFERENCE_SEGMENTS := 24
DISK_REFERENCE_RINGS    := 4
CUP_RADIUS        ?= $(call mesh_geometry,cup_radius)
CUP_HEIGHT        ?= $(call mesh_geometry,cup_height)
N_CUPS            ?= $(call mesh_geometry,n_cups)
CUP_CIRCLE_RADIUS ?= $(call mesh_geometry,cup_circle_radius)
CUP_GAP           ?= $(call mesh_geometry,cup_gap)
# the deck's cups (speed fast): 12 segments x 1 row, 24 triangles a cup, 1.5x faster a step
# than the 96 of the reference cups (cups_reference.stl, -var speed reference) with the same
# flow and removal (bench/RESULTS.md, "Speed settings"); fix abrasive/wear's curvature keeps
# the contact geometry that of the round cup
CUP_SEGMENTS      ?= 12
CUP_ROWS          ?= 1
CUP_REFERENCE_SEGMENTS := 24
CUP_REFERENCE_ROWS     := 2
# cup 1's angle from +x, degrees: the cups are turned so that the two-process cut of the deck,
# the plane x = 0, falls midway between two cups on both sides for an even count (6 cups: 0);
# the model's phase rule (meshes/cup_angle.mk), checked below once N_CUPS is
CUP_PHASE_DEG     ?= $(CUP_PHASE_DEG_$(strip $(N_CUPS)))
PLATE_MARGIN      ?= 0.005
PLATE_SEGMENTS    ?= 24
PLATE_RINGS       ?= 2
GMSH              ?= gmsh
MESH_GEOMETRY     := DISK_RADIUS CUP_RADIUS CUP_HEIGHT N_CUPS CUP_CIRCLE_RADIUS CUP_GAP CUP_PHASE_DEG
$(foreach v,$(filter-out CUP_PHASE_DEG,$(MESH_GEOMETRY)),$(if $(strip $($(v))),,$(error meshes/meshes.mk: $(v) is empty: \
  meshes/geometry.in must have a line 'variable mesh_NAME equal VALUE' for it)))
# The cups must fit: side by side on their circle (neighbouring axes 2 R sin(pi/n) apart, more
# than a cup's diameter) and on the disk (R + r inside its radius).
MESH_FIT := $(shell awk -v n='$(N_CUPS)' -v R='$(CUP_CIRCLE_RADIUS)' -v r='$(CUP_RADIUS)' -v d='$(DISK_RADIUS)' \
  'BEGIN { pi = atan2(0, -1); \
    if (n !~ /^[0-9]+$$/ || n < 1 || n > $(MAX_CUPS)) { print "N_CUPS must be a whole number of cups, 1 to $(MAX_CUPS) (a TADD is built with 5 to 12), got " n; exit } \
    if (n > 1 && 2 * R * sin(pi / n) <= 2 * r) { printf "%d cups of radius %g m do not fit side by side on a circle of radius %g m (their axes %.4g m apart): make meshes CUP_CIRCLE_RADIUS=%.3f or more\n", n, r, R, 2 * R * sin(pi / n), 1.001 * r / sin(pi / n); exit } \
    if (R + r > d) { printf "cups on a circle of radius %g m reach past the disk of radius %g m\n", R, d; exit } }')
$(if $(strip $(MESH_FIT)),$(error meshes/meshes.mk: $(MESH_FIT)))
$(if $(strip $(CUP_PHASE_DEG)),,$(error meshes/meshes.mk: no cup phase for N_CUPS=$(N_CUPS): \
  meshes/cup_angle.mk has CUP_PHASE_DEG_1 .. CUP_PHASE_DEG_$(MAX_CUPS); run make model))

MESH_OUT  := $(or $(BUILD),build)/meshes
MESH_DEPS := $(if $(BUILD),$(BUILD)/.debs)
MESH_CUPGEOM := -setnumber cup_radius $(CUP_RADIUS) -setnumber cup_height $(CUP_HEIGHT) \
                -setnumber cup_circle_radius $(CUP_CIRCLE_RADIUS) -setnumber gap $(CUP_GAP)
MESH_FLAGS_disk  := -setnumber disk_radius $(DISK_RADIUS) -setnumber disk_segments $(DISK_SEGMENTS) \
                    -setnumber disk_rings $(DISK_RINGS)
MESH_FLAGS_disk_reference := -setnumber disk_radius $(DISK_RADIUS) \
                    -setnumber disk_segments $(DISK_REFERENCE_SEGMENTS) -setnumber disk_rings $(DISK_REFERENCE_RINGS)
MESH_CUP_PHASE := -setnumber cup_phase $(shell awk -v p='$(CUP_PHASE_DEG)' 'BEGIN { printf "%.17g", p * atan2(0, -1) / 180 }')
MESH_FLAGS_cups  := $(MESH_CUPGEOM) -setnumber n_cups $(N_CUPS) $(MESH_CUP_PHASE) \
                    -setnumber cup_segments $(CUP_SEGMENTS) -setnumber cup_rows $(CUP_ROWS)
MESH_FLAGS_cups_reference := $(MESH_CUPGEOM) -setnumber n_cups $(N_CUPS) $(MESH_CUP_PHASE) \
                    -setnumber cup_segments $(CUP_REFERENCE_SEGMENTS) -setnumber cup_rows $(CUP_REFERENCE_ROWS)
MESH_FLAGS_plate := $(MESH_CUPGEOM) -setnumber plate_margin $(PLATE_MARGIN) \
                    -setnumber plate_segments $(PLATE_SEGMENTS) -setnumber plate_rings $(PLATE_RINGS)
MESH_NAMES := disk cups plate disk_reference cups_reference
MESH_STLS  := $(MESH_NAMES:%=$(MESH_OUT)/%.stl)

.PHONY: meshes meshes-flags-check
meshes: $(MESH_STLS) $(MESH_OUT)/geometry.in $(MESH_OUT)/in.tadd $(MESH_OUT)/manifest.txt

# The flat deck of the mill of these meshes, beside them (postproc/tadd_post/model/flat.py; for
# the default mill it is decks/in.tadd), with the mill's manifest.txt, whose rows the deck writes
# into each run folder's: build/liggghts-abrasion -in $(MESH_OUT)/in.tadd runs it
# with -var mesh_dir $(MESH_OUT) when that is not build/meshes. The system's python3 (3.11, the
# standard library's TOML reader) reads the model; rewritten only when its text changes.
MESH_MODEL := $(wildcard postproc/tadd_post/model/*.py postproc/tadd_post/model/*/*.py postproc/tadd_post/model/experiment.toml postproc/tadd_post/seeds.py)
$(MESH_OUT)/in.tadd $(MESH_OUT)/manifest.txt &: $(MESH_OUT)/geometry.in $(MESH_MODEL)
	@mkdir -p $(@D)
	PYTHONPATH=postproc python3 -m tadd_post.model --mill-deck $(N_CUPS) --output $(MESH_OUT)/in.tadd

# The geometry the meshes were built with, for the deck (decks/in.tadd includes it from its
# mesh_dir); rewritten only when a value changes.
$(MESH_OUT)/geometry.in: $(MESH_SRC)/geometry.in meshes-flags-check
	@mkdir -p $(@D)
	@{ echo "# written by meshes/meshes.mk: the geometry of the meshes in this folder, m (defaults: meshes/geometry.in)"; \
	  $(foreach v,$(MESH_GEOMETRY),echo "variable mesh_$(shell echo $(v) | tr A-Z a-z) equal $($(v))";) } > $@.tmp
	@if cmp -s $@.tmp $@; then rm $@.tmp; else mv $@.tmp $@; fi

# The .flags file is rewritten only when its content changes, so the STL is
# rebuilt only then (make re-reads its time stamp after the recipe).
$(MESH_OUT)/%.flags: meshes-flags-check
	@mkdir -p $(@D)
	@echo '$(MESH_FLAGS_$*)' | cmp -s - $@ || echo '$(MESH_FLAGS_$*)' > $@

# The reference disk and cups: the same .geo, finer.
$(MESH_OUT)/%_reference.stl: $(MESH_SRC)/%.geo $(MESH_OUT)/%_reference.flags | $(MESH_DEPS)
	@mkdir -p $(@D)
	$(GMSH) -2 -format stl -v 2 $(MESH_FLAGS_$*_reference) $< -o $@.tmp
	@mv $@.tmp $@

# Write to a temporary file first: gmsh leaves an empty STL behind on error.
$(MESH_OUT)/%.stl: $(MESH_SRC)/%.geo $(MESH_OUT)/%.flags | $(MESH_DEPS)
	@mkdir -p $(@D)
	$(GMSH) -2 -format stl -v 2 $(MESH_FLAGS_$*) $< -o $@.tmp
	@mv $@.tmp $@

.SECONDARY: $(MESH_NAMES:%=$(MESH_OUT)/%.flags)
# the cups' angles are the model's rule (meshes/cup_angle.geo, generated)
$(MESH_OUT)/cups.stl $(MESH_OUT)/cups_reference.stl: $(MESH_SRC)/cup_angle.geo

# ---- The abrasive disc dehuller (meshes/dehuller/, its README) ----------------------------
# Its geometry's defaults are in meshes/dehuller/geometry.in (a make variable DH_NAME overrides
# each); the STLs go to build/meshes/dehuller/: the batch slice of two discs (barrel_slice,
# disc_1, disc_2, shaft_slice, end_lo, end_hi: decks/dehuller/in.slice) and the whole mill
# (barrel, discs, shaft, inlet, outlet).
DH_SRC := $(MESH_SRC)/dehuller
dh_geometry = $(shell awk '$$1 == "variable" && $$2 == "mesh_dh_$(1)" && $$3 == "equal" { print $$4 }' $(DH_SRC)/geometry.in)
DH_BARREL_RADIUS  ?= $(call dh_geometry,barrel_radius)
DH_DISC_RADIUS    ?= $(call dh_geometry,disc_radius)
DH_DISC_THICKNESS ?= $(call dh_geometry,disc_thickness)
DH_DISC_SPACING   ?= $(call dh_geometry,disc_spacing)
DH_SHAFT_RADIUS   ?= $(call dh_geometry,shaft_radius)
DH_N_DISCS        ?= $(call dh_geometry,n_discs)
DH_OUTLET_RADIUS  ?= $(call dh_geometry,outlet_radius)
DH_GEOMETRY := DH_BARREL_RADIUS DH_DISC_RADIUS DH_DISC_THICKNESS DH_DISC_SPACING DH_SHAFT_RADIUS DH_N_DISCS DH_OUTLET_RADIUS
$(foreach v,$(DH_GEOMETRY),$(if $(strip $($(v))),,$(error meshes/meshes.mk: $(v) is empty: \
  meshes/dehuller/geometry.in must have a line 'variable mesh_dh_NAME equal VALUE' for it)))
DH_FIT := $(shell awk -v R='$(DH_BARREL_RADIUS)' -v d='$(DH_DISC_RADIUS)' -v t='$(DH_DISC_THICKNESS)' \
  -v s='$(DH_DISC_SPACING)' -v a='$(DH_SHAFT_RADIUS)' -v n='$(DH_N_DISCS)' -v o='$(DH_OUTLET_RADIUS)' \
  'BEGIN { if (!(a > 0 && a < d && d < R)) { print "need 0 < DH_SHAFT_RADIUS < DH_DISC_RADIUS < DH_BARREL_RADIUS, got " a ", " d ", " R; exit } \
    if (!(t > 0 && s > t)) { print "need 0 < DH_DISC_THICKNESS < DH_DISC_SPACING, got " t ", " s; exit } \
    if (n !~ /^[0-9]+$$/ || n < 2) { print "DH_N_DISCS must be a whole number >= 2, got " n; exit } \
    if (o < 0 || (o > 0 && 2 * o > R - a)) { printf "DH_OUTLET_RADIUS must be 0 or up to half the annulus between shaft and barrel (%g m), got %s\n", (R - a) / 2, o; exit } }')
$(if $(strip $(DH_FIT)),$(error meshes/meshes.mk: $(DH_FIT)))
DH_OUT := $(MESH_OUT)/dehuller
# x of the slice: discs at -/+ spacing/2, its ends midway to the next discs, at -/+ spacing
DH_X := $(shell awk -v s='$(DH_DISC_SPACING)' -v n='$(DH_N_DISCS)' -v R='$(DH_BARREL_RADIUS)' -v a='$(DH_SHAFT_RADIUS)' \
  'BEGIN { printf "%.10g %.10g %.10g %.10g %.10g", s / 2, s, n * s, -s / 2, -(a + R) / 2 }')
DH_HALF     := $(word 1,$(DH_X))
DH_SLICE    := $(word 2,$(DH_X))
DH_LENGTH   := $(word 3,$(DH_X))
DH_FIRST    := $(word 4,$(DH_X))
DH_OPENING_Z := $(word 5,$(DH_X))
DH_DISC := -setnumber disc_radius $(DH_DISC_RADIUS) -setnumber disc_thickness $(DH_DISC_THICKNESS) \
           -setnumber shaft_radius $(DH_SHAFT_RADIUS) -setnumber disc_spacing $(DH_DISC_SPACING)
DH_PLATE := -setnumber barrel_radius $(DH_BARREL_RADIUS) -setnumber shaft_radius $(DH_SHAFT_RADIUS)
DH_FLAGS_barrel_slice := barrel.geo -setnumber barrel_radius $(DH_BARREL_RADIUS) -setnumber barrel_x0 -$(DH_SLICE) -setnumber barrel_x1 $(DH_SLICE)
DH_FLAGS_disc_1       := discs.geo $(DH_DISC) -setnumber n_discs 1 -setnumber disc_first_x -$(DH_HALF)
DH_FLAGS_disc_2       := discs.geo $(DH_DISC) -setnumber n_discs 1 -setnumber disc_first_x $(DH_HALF)
DH_FLAGS_shaft_slice  := shaft.geo -setnumber shaft_radius $(DH_SHAFT_RADIUS) -setnumber shaft_x0 -$(DH_SLICE) -setnumber shaft_x1 $(DH_SLICE)
DH_FLAGS_end_lo       := endplate.geo $(DH_PLATE) -setnumber plate_x -$(DH_SLICE) -setnumber opening_radius 0
DH_FLAGS_end_hi       := endplate.geo $(DH_PLATE) -setnumber plate_x $(DH_SLICE) -setnumber opening_radius 0
# the whole mill: the barrel from x = 0 (inlet, opening at the top) to n_discs x spacing (outlet,
# opening at the bottom), the discs at spacing/2, 3 spacing/2, ...
DH_FLAGS_barrel := barrel.geo -setnumber barrel_radius $(DH_BARREL_RADIUS) -setnumber barrel_x0 0 -setnumber barrel_x1 $(DH_LENGTH) -setnumber barrel_rows $(DH_N_DISCS)
DH_FLAGS_discs  := discs.geo $(DH_DISC) -setnumber n_discs $(DH_N_DISCS) -setnumber disc_first_x $(DH_HALF)
DH_FLAGS_shaft  := shaft.geo -setnumber shaft_radius $(DH_SHAFT_RADIUS) -setnumber shaft_x0 0 -setnumber shaft_x1 $(DH_LENGTH)
DH_FLAGS_inlet  := endplate.geo $(DH_PLATE) -setnumber plate_x 0 -setnumber opening_radius $(DH_OUTLET_RADIUS) -setnumber opening_z $(subst --,,-$(DH_OPENING_Z))
DH_FLAGS_outlet := endplate.geo $(DH_PLATE) -setnumber plate_x $(DH_LENGTH) -setnumber opening_radius $(DH_OUTLET_RADIUS) -setnumber opening_z $(DH_OPENING_Z)
DH_NAMES := barrel_slice disc_1 disc_2 shaft_slice end_lo end_hi barrel discs shaft inlet outlet
DH_STLS  := $(DH_NAMES:%=$(DH_OUT)/%.stl)

.PHONY: meshes-dehuller
meshes: meshes-dehuller
meshes-dehuller: $(DH_STLS) $(DH_OUT)/geometry.in

$(DH_OUT)/geometry.in: $(DH_SRC)/geometry.in meshes-flags-check
	@mkdir -p $(@D)
	@{ echo "# written by meshes/meshes.mk: the dehuller geometry of the meshes in this folder, m (defaults: meshes/dehuller/geometry.in)"; \
	  $(foreach v,$(DH_GEOMETRY),echo "variable mesh_$(shell echo $(v) | tr A-Z a-z) equal $($(v))";) } > $@.tmp
	@if cmp -s $@.tmp $@; then rm $@.tmp; else mv $@.tmp $@; fi

$(DH_OUT)/%.flags: meshes-flags-check
	@mkdir -p $(@D)
	@echo '$(DH_FLAGS_$*)' | cmp -s - $@ || echo '$(DH_FLAGS_$*)' > $@

# one rule a STL: its .geo is the first word of its flags
define DH_STL_RULE
$(DH_OUT)/$(1).stl: $(DH_SRC)/$(firstword $(DH_FLAGS_$(1))) $(DH_OUT)/$(1).flags | $(MESH_DEPS)
	@mkdir -p $$(@D)
	$(GMSH) -2 -format stl -v 2 $(wordlist 2,1000,$(DH_FLAGS_$(1))) $$< -o $$@.tmp
	@mv $$@.tmp $$@
endef
$(foreach n,$(DH_NAMES),$(eval $(call DH_STL_RULE,$(n))))

.SECONDARY: $(DH_NAMES:%=$(DH_OUT)/%.flags)
