# Abrasive dehulling of sorghum and millet in LIGGGHTS: build, test, run.
#   make          install what is missing, build build/liggghts-abrasion and the meshes
#   make test     everything CI checks (unit + integration)
#   make test-fast  the unit test and the Python alone (tests not marked liggghts)
#   make run      the default TADD experiment, to a report
# Debian packages come from apt, Python packages from PyPI (into build/venv).

SHELL        := /bin/bash
BUILD        := build
VENV         := $(BUILD)/venv
PY           := $(VENV)/bin/python
LAUNCHER     := $(BUILD)/liggghts-abrasion
DEB_PACKAGES := liggghts libliggghts-dev openmpi-bin libopenmpi-dev gmsh python3-venv
LIGGGHTS_INC := /usr/include/liggghts
CXX          := mpicxx
CXXFLAGS     ?= -O2 -g -std=c++11 -Wall -Wno-unused-parameter -Wno-unused-variable -Wno-sign-compare
FIX_SOURCES  := fix_abrasion/fix_abrasive_wear.cpp fix_abrasion/contact_loads.cpp fix_abrasion/fix_kernel_breakage.cpp fix_abrasion/require.cpp fix_abrasion/fix_args.cpp fix_abrasion/wear_materials.cpp fix_abrasion/contact_walk.cpp fix_abrasion/wear_options.cpp fix_abrasion/wear_outputs.cpp fix_abrasion/liggghts_abrasion.cpp
FIX_HEADERS  := fix_abrasion/fix_abrasive_wear.h fix_abrasion/contact_loads.h fix_abrasion/fix_kernel_breakage.h fix_abrasion/grain_state.h fix_abrasion/abrasion_law.h fix_abrasion/require.h fix_abrasion/fix_args.h fix_abrasion/wear_materials.h fix_abrasion/contact_walk.h fix_abrasion/wear_options.h fix_abrasion/wear_outputs.h fix_abrasion/loads_layout.h

.PHONY: all deps debs venv build meshes model test test-fast mutants run validate sweep bench dropin clean

all: build meshes

# --- system and Python dependencies -------------------------------------------------------
deps: debs venv

debs: $(BUILD)/.debs
$(BUILD)/.debs:
	@mkdir -p $(BUILD)
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "Installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi
	@touch $@

venv: $(BUILD)/.venv
# setuptools >= 70.1 builds wheels itself: tests/test_packaging.py builds one offline with it
$(BUILD)/.venv: postproc/pyproject.toml postproc/setup.py | $(BUILD)/.debs
	@mkdir -p $(BUILD)
	@[ -x $(PY) ] || python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip "setuptools>=70.1"
	$(VENV)/bin/pip install -q -e "./postproc[test]"
	@touch $@

# --- the launcher: Debian's LIGGGHTS plus our styles --------------------------------------
build: $(LAUNCHER)
# Debian's libliggghts-dev lacks the generated contact-model style lists that its headers
# include; our code uses none of those constants, so empty lists are enough to compile.
STYLE_STUBS := $(foreach m,surface normal tangential cohesion rolling,$(BUILD)/include/style_$(m)_model.h)
$(STYLE_STUBS):
	@mkdir -p $(BUILD)/include
	@echo "/* generated empty: Debian ships no contact-model style lists; none are used here */" > $@

$(LAUNCHER): $(FIX_SOURCES) $(FIX_HEADERS) $(STYLE_STUBS) | $(BUILD)/.debs
	$(CXX) $(CXXFLAGS) -I$(LIGGGHTS_INC) -I$(BUILD)/include -Ifix_abrasion $(FIX_SOURCES) -o $@ -lliggghts

$(BUILD)/test_abrasion_law: tests/unit/test_abrasion_law.cpp fix_abrasion/abrasion_law.h
	@mkdir -p $(BUILD)
	g++ -O1 -g -std=c++11 -Wall -Ifix_abrasion $< -o $@

include meshes/meshes.mk

# make model: the deck's generated include files (decks/lib), docs/options.md, the key table
# of decks/grains/README.md, meshes/limits.mk (the most cups), meshes/cup_angle.mk and .geo
# (the cup-angle rule) and the dehuller slice's decks/dehuller/*.in, written from
# postproc/tadd_post/model/experiment.toml (the tests fail when a committed one differs)
model: $(BUILD)/.venv
	$(PY) -m tadd_post.model --root .

# --- tests ----------------------------------------------------------------------------------
test: build meshes $(BUILD)/test_abrasion_law $(BUILD)/.venv
	$(BUILD)/test_abrasion_law
	$(PY) -m pytest -q tests

# make test-fast: the inner loop, the unit tests and the Python alone: every test but those that
# run LIGGGHTS (marked liggghts, pytest.ini; tests/conftest.py fails one that runs it unmarked).
# How long each group takes: tests/README.md. TEST_FAST_JOBS: pytest-xdist workers (1: none)
TEST_FAST_JOBS ?= 2
test-fast: build meshes $(BUILD)/test_abrasion_law $(BUILD)/.venv
	$(BUILD)/test_abrasion_law
	$(PY) -m pytest -q -m "not liggghts"$(if $(filter-out 1,$(TEST_FAST_JOBS)), -n $(TEST_FAST_JOBS)) tests

# make mutants: the mutation check of the fix (tests/mutants/mutants.toml): each mutant built and
# run against the unit and integration tests; prints which survive. Not part of make test (~15 min).
MUTANTS_ARGS ?=
mutants: build $(BUILD)/.venv
	$(PY) tests/mutants/run_mutants.py --cxx "$(CXX) $(CXXFLAGS) -I$(LIGGGHTS_INC) -I$(BUILD)/include" $(MUTANTS_ARGS)

# --- experiments ------------------------------------------------------------------------------
# make run: the default main job, 3 cups of sorghum and 3 of millet, 1500 rpm, 60 s, then the report,
# through tadd-post run (options checked first, a fresh folder runs/tadd-DATE-TIME, progress bar).
# Options of decks/in.tadd go in RUN_VARS, e.g. make run RUN_VARS="-var retention 30";
# RUN_DIR=DIR runs into DIR instead (refused if it holds a run).
# the command of tadd_post.launch: --allow-run-as-root only as root; --bind-to none, or Open MPI
# binds every mpirun to core 0 and runs side by side share it (tests/test_makefile.py checks)
MPIRUN   ?= mpirun$(if $(filter 0,$(shell id -u)), --allow-run-as-root) --bind-to none
RUN_NP   ?= 2
RUN_DIR  ?=
RUN_VARS ?=
run: build meshes $(BUILD)/.venv
	$(VENV)/bin/tadd-post run --np $(RUN_NP)$(if $(RUN_DIR), --out $(RUN_DIR)) $(RUN_VARS)

# make validate: the paper's validation runs, sorghum and millet (the deck's 3 + 3 cups), each
# with VALIDATE_SEEDS replicate seeds: a 60 s run (covering 15, 30, 45 s) and a 240 s run; then
# validation/REPORT.md (tadd-post validate-report): every observable against the experiment
# and the paper's model, fitted or predicted as decks/calibration.in says, the t-tests, the
# targets, a plot per grain, and how long it took. Long: not part of make test.
# VALIDATE_SPEEDUP (default 4) runs the 240 s one with the wear that much faster for that much
# less time (-var wear_speedup; at 4 within 0.03 percentage points of the unaccelerated run:
# bench/RESULTS.md, "Wear acceleration"; VALIDATE_SPEEDUP=1 runs it in full).
# VALIDATE_SHORT and VALIDATE_LONG shorten the runs for a quick check of the machinery
# (a run that ends before 240 s of the experiment counts as a 60 s run).
VALIDATE_DIR     ?= runs/validate
VALIDATE_SHORT   ?= 60
VALIDATE_LONG    ?= 240
VALIDATE_SPEEDUP ?= 4
VALIDATE_SEEDS   ?= 1 2 3
VALIDATE_REPORT  ?= validation/REPORT.md
VALIDATE_NOTE    ?=
VALIDATE_LONG_RUN = $(shell awk -v s='$(VALIDATE_SPEEDUP)' -v t='$(VALIDATE_LONG)' \
  'BEGIN { if (s ~ /^[0-9]+([.][0-9]*)?$$/ && s >= 1) print t / s }' 2>/dev/null)
define newline


endef
VALIDATE_TADD = $(MPIRUN) -np $(RUN_NP) $(LAUNCHER) -in decks/in.tadd -log none -echo none -var overwrite 1
validate: build meshes $(BUILD)/.venv
	$(if $(VALIDATE_LONG_RUN),,$(error make validate: VALIDATE_SPEEDUP must be a number >= 1, got '$(VALIDATE_SPEEDUP)'))
	$(if $(strip $(VALIDATE_SEEDS)),,$(error make validate: VALIDATE_SEEDS is empty: give replicate numbers 1..20))
	mkdir -p $(VALIDATE_DIR) && date +%s > $(VALIDATE_DIR)/started_at
	$(foreach s,$(VALIDATE_SEEDS),$(VALIDATE_TADD) -var out $(VALIDATE_DIR)/short_s$(s) -var seed $(s) -var retention $(VALIDATE_SHORT) $(RUN_VARS)$(newline))
	$(foreach s,$(VALIDATE_SEEDS),$(VALIDATE_TADD) -var out $(VALIDATE_DIR)/long_s$(s) -var seed $(s) -var retention $(VALIDATE_LONG_RUN) -var wear_speedup $(VALIDATE_SPEEDUP) $(RUN_VARS)$(newline))
	$(VENV)/bin/tadd-post validate-report $(foreach s,$(VALIDATE_SEEDS),$(VALIDATE_DIR)/short_s$(s)) $(foreach s,$(VALIDATE_SEEDS),$(VALIDATE_DIR)/long_s$(s)) --output $(VALIDATE_REPORT) --started-at $$(cat $(VALIDATE_DIR)/started_at) --findings validation/FINDINGS.md$(if $(VALIDATE_NOTE), --note "$(VALIDATE_NOTE)")

# make sweep: the default study of sweeps/default.toml (modulus of rigidity, disk speed, disk
# friction; sorghum and millet; 2 s retention, coarse grid), then its report. Resumes if interrupted.
SWEEP_FILE ?= sweeps/default.toml
SWEEP_DIR  ?= runs/sweeps/default
SWEEP_ARGS ?=
sweep: build meshes $(BUILD)/.venv
	$(VENV)/bin/tadd-post sweep run $(SWEEP_FILE) --out $(SWEEP_DIR) $(SWEEP_ARGS)
	$(VENV)/bin/tadd-post sweep report $(SWEEP_DIR)
	@echo "Report: $(SWEEP_DIR)/sweep_report.md"

# make bench: benchmarks (not tests), written to bench/RESULTS.md; BENCH_ARGS for bench.py options
BENCH_ARGS ?=
# (the profile study needs perf: Debian's linux-perf, installed here if missing)
bench: build meshes $(BUILD)/.venv $(BUILD)/.bench-debs
	$(PY) bench/bench.py $(BENCH_ARGS)

$(BUILD)/.bench-debs: | $(BUILD)/.debs
	@dpkg-query -W -f='$${Status}' linux-perf 2>/dev/null | grep -q "install ok installed" || { \
	  echo "Installing Debian packages: linux-perf"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq linux-perf; }
	@touch $@

# --- drop-in check: our fix compiled inside the upstream LIGGGHTS source tree ---------------
# LIGGGHTS_SRC: an unpacked LIGGGHTS source tree (or its tarball), e.g. the LIGGGHTS-PUBLIC
# 3.8.0 release of CFDEMproject or its master; unset, Debian's source package liggghts (apt-get source, which
# needs a deb-src line in apt's sources); else it stops saying where to get the source.
LIGGGHTS_SRC ?=
# what make dropin copies into LIGGGHTS's src/: the launcher's units less its main()
DROPIN_UNITS := $(filter-out fix_abrasion/liggghts_abrasion.cpp,$(FIX_SOURCES)) $(FIX_HEADERS)
dropin: $(BUILD)/.debs
	bash fix_abrasion/dropin.sh $(BUILD)/dropin $(if $(LIGGGHTS_SRC),'$(LIGGGHTS_SRC)')

clean:
	rm -rf $(BUILD)
