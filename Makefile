# Soap films with creeping surface Plateau borders: one target per experiment.
# `make help` lists them. Outputs are files; only verbs are .PHONY.

.DEFAULT_GOAL := help
.DELETE_ON_ERROR:
SHELL := /bin/bash

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
EVOLVER_BIN := evolver/bin/evolver
CODE := $(wildcard orchestrate/*.py orchestrate/*/*.py) $(wildcard templates/*.j2) $(wildcard evolver/*.cmd)
ANALYSIS := $(wildcard analysis/*.py) $(wildcard analysis/*/*.py) $(wildcard analysis/figures/*.mplstyle)
FIG := runs/figures
FIGQ := runs/figures-quick
RUN = $(PY) -m orchestrate run $< --out $(@D) --force --quiet && touch $@

# The published scenes and their coarse twins.
PAPER := hemicatenoid_n23_s5 hemicatenoid_n12_s5 hemicatenoid_n1_s5 hemicatenoid_n23_s72
FIG8 := hemicatenoid_n1_s5 hemicatenoid_n23_s5 hemicatenoid_n12_s5
# Beyond the hemicatenoid: films on fixed frames (Fig 5) and an SPB climbing a rod.
FRAMES := frame_n23_51ms frame_n23_16ms frame_n23_6ms
RODS := rod_n23 rod_n12 rod_n1 rod_n23_offset
TABLE1 := hemicatenoid_n12_s5 hemicatenoid_n23_s5 hemicatenoid_n1_s5 hemicatenoid_n43_s5

.PHONY: help setup venv evolver demo test test-fast physics stress check render run \
        figures figures-quick fig5 fig6 fig7 fig8 table1 movie rod-figure stl gallery gallery-all \
        critical bench-relax bench-cost bench-naive accuracy separation bench rod-convergence \
        tube-catenoid mobius \
        sweep fit vtk clean clobber need-%

help: ## list the targets
	@grep -hE '^[a-zA-Z0-9_.-]+:.*## ' $(MAKEFILE_LIST) | \
	  awk 'BEGIN {FS = ":.*## "}; {printf "  %-16s %s\n", $$1, $$2}'
	@echo "  variables: SCENE=runs/<scene>.toml for check/render/run; EVOLVER=/path, EVOLVER_SRC=/path"

# -- set-up ------------------------------------------------------------------------
$(STAMP): pyproject.toml
	@if ! $(PYTHON) -m venv --help >/dev/null 2>&1 || ! $(PYTHON) -c 'import ensurepip' 2>/dev/null; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing python3-venv"; apt-get update -q >/dev/null; \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -q python3-venv >/dev/null; \
	  else echo "error: $(PYTHON) cannot make a virtual environment; install python3-venv" >&2; exit 1; fi; \
	fi
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,cluster]'
	@touch $@

venv: $(STAMP) ## Python environment with the project installed (.venv)

evolver: ## build Surface Evolver 2.70 from Debian's source into evolver/bin (idempotent)
	@bash evolver/build.sh

setup: venv evolver ## everything a fresh Debian machine needs

# -- the two README commands ---------------------------------------------------------
demo: setup ## run the default scene end to end and draw its summary figure
	@$(MAKE) --no-print-directory runs/hemicatenoid_n23_s5/.complete
	$(PY) -m analysis sheet --runs runs/hemicatenoid_n23_s5 --out $(FIG)/hemicatenoid_n23_s5_sheet.png
	@echo "figure: $(FIG)/hemicatenoid_n23_s5_sheet.png"

test: setup ## run the test suite (unit + Evolver integration; ~7 min on 2 cores after set-up)
	$(PY) -m pytest

test-fast: venv ## only the tests that need no Evolver
	$(PY) -m pytest -m "not evolver"

physics: setup ## long physics runs checked against exact results (pytest -m physics)
	$(PY) -m pytest -m physics

stress: setup ## the stress suite of hard cases, with its table (pytest -m stress; ~3 min)
	STRESS_TABLE=runs/stress/stress_table.md $(PY) -m pytest -m stress -s

# -- scenes --------------------------------------------------------------------------
# need-X: a one-line error when a target is called without the variable it needs
need-%:
	@test -n "$($*)" || { echo "error: make $(MAKECMDGOALS) needs $*=..., e.g. $*=$(if $(filter SWEEP,$*),runs/studies/accuracy/euler_dt.toml,runs/hemicatenoid_n23_s5_quick.toml)" >&2; exit 2; }

check: need-SCENE venv ## print a scene resolved, every default filled in, and what a run uses (SCENE=...)
	$(PY) -m orchestrate check $(SCENE)

render: need-SCENE venv ## write a scene's .fe for hand editing (SCENE=..., to runs/<name>.fe)
	$(PY) -m orchestrate render $(SCENE) -o $(basename $(SCENE)).fe

run: need-SCENE setup ## run one scene (SCENE=...) into runs/<name>/
	$(PY) -m orchestrate run $(SCENE)

runs/%/.complete: runs/%.toml $(CODE) | setup
	$(RUN)

# A frame is made from a run's SPB: the run comes first.
$(foreach f,$(FRAMES),runs/$(f)/.complete): runs/hemicatenoid_n23_s5/.complete
$(foreach f,$(FRAMES),runs/$(f)_quick/.complete): runs/hemicatenoid_n23_s5_quick/.complete

# -- figures -------------------------------------------------------------------------
$(FIG)/fig6.png: runs/hemicatenoid_n23_s5/.complete $(ANALYSIS)
	$(PY) -m analysis fig6 --runs runs/hemicatenoid_n23_s5 --out $@
$(FIG)/fig7.png: runs/hemicatenoid_n23_s5/.complete $(ANALYSIS)
	$(PY) -m analysis fig7 --runs runs/hemicatenoid_n23_s5 --out $@
$(FIG)/fig8.png: $(foreach s,$(FIG8),runs/$(s)/.complete) $(ANALYSIS)
	$(PY) -m analysis fig8 --runs $(foreach s,$(FIG8),runs/$(s)) --out $@
$(FIG)/table1.csv: $(foreach s,$(TABLE1),runs/$(s)/.complete) $(ANALYSIS)
	$(PY) -m analysis table1 --runs $(foreach s,$(TABLE1),runs/$(s)) --out $@
$(FIG)/%_sheet.png: runs/%/.complete $(ANALYSIS)
	$(PY) -m analysis sheet --runs runs/$* --out $@
$(FIG)/fig5.png: $(foreach f,$(FRAMES),runs/$(f)/.complete) $(ANALYSIS)
	$(PY) -m analysis fig5 --runs $(foreach f,$(FRAMES),runs/$(f)) --out $@
$(FIG)/rod.png: $(foreach r,$(RODS),runs/$(r)/.complete) $(ANALYSIS)
	$(PY) -m analysis rod --runs $(foreach r,$(RODS),runs/$(r)) --out $@
$(FIG)/movie.gif: runs/hemicatenoid_n23_s5/.complete $(ANALYSIS)
	$(PY) -m analysis movie --runs runs/hemicatenoid_n23_s5 --out $@

$(FIGQ)/fig6.png: runs/hemicatenoid_n23_s5_quick/.complete $(ANALYSIS)
	$(PY) -m analysis fig6 --runs runs/hemicatenoid_n23_s5_quick --out $@
$(FIGQ)/fig7.png: runs/hemicatenoid_n23_s5_quick/.complete $(ANALYSIS)
	$(PY) -m analysis fig7 --runs runs/hemicatenoid_n23_s5_quick --out $@
$(FIGQ)/fig8.png: $(foreach s,$(FIG8),runs/$(s)_quick/.complete) $(ANALYSIS)
	$(PY) -m analysis fig8 --runs $(foreach s,$(FIG8),runs/$(s)_quick) --out $@
$(FIGQ)/table1.csv: $(foreach s,$(TABLE1),runs/$(s)_quick/.complete) $(ANALYSIS)
	$(PY) -m analysis table1 --runs $(foreach s,$(TABLE1),runs/$(s)_quick) --out $@
$(FIGQ)/fig5.png: $(foreach f,$(FRAMES),runs/$(f)_quick/.complete) $(ANALYSIS)
	$(PY) -m analysis fig5 --runs $(foreach f,$(FRAMES),runs/$(f)_quick) --out $@
$(FIGQ)/rod.png: $(foreach r,$(RODS),runs/$(r)_quick/.complete) $(ANALYSIS)
	$(PY) -m analysis rod --runs $(foreach r,$(RODS),runs/$(r)_quick) --out $@

fig6: $(FIG)/fig6.png ## Fig 6: the collapse as an image sequence (n = 2/3, 5%)
fig7: $(FIG)/fig7.png ## Fig 7: cross-sections in the plane z = 0 before the pinch
fig8: $(FIG)/fig8.png ## Fig 8: area, neck radius, neck speed for n = 1, 2/3, 1/2
table1: $(FIG)/table1.csv ## Table 1: the Martini-glass angle for n = 1/2, 2/3, 1, 4/3
fig5: $(FIG)/fig5.png ## Fig 5: films on frames made from the SPB at -51, -16, -6 ms, Psi along them
rod-figure: $(FIG)/rod.png ## an SPB climbing a rod (n = 1/2, 2/3, 1, off-axis) against the exact climb
stl: runs/frame_n23_16ms/.complete ## the -16 ms frame as a printable tube: runs/frame_n23_16ms/frame.stl
	@echo "runs/frame_n23_16ms/frame.stl (lengths in R; scale by R in mm to print)"
movie: $(FIG)/movie.gif ## the collapse as an animated GIF and an MP4
figures: fig5 fig6 fig7 fig8 table1 movie rod-figure $(foreach s,$(PAPER),$(FIG)/$(s)_sheet.png) ## every figure, from the full scenes (~2 min, ~1 min with -j2)
figures-quick: $(FIGQ)/fig5.png $(FIGQ)/fig6.png $(FIGQ)/fig7.png $(FIGQ)/fig8.png $(FIGQ)/table1.csv $(FIGQ)/rod.png ## every figure from the quick scenes, into runs/figures-quick/ (~1.5 min)

# The gallery of docs/reproducing.md: small copies (analysis/figures/thumbnail.py) of the current figures.
GALLERY := analysis/gallery
THUMB = $(PY) -m analysis.figures.thumbnail $< $@
$(GALLERY)/fig6.png: $(FIG)/fig6.png ; $(THUMB)
$(GALLERY)/fig7.png: $(FIG)/fig7.png ; $(THUMB)
$(GALLERY)/fig8.png: $(FIG)/fig8.png ; $(THUMB)
$(GALLERY)/sheet_n23_s5.png: $(FIG)/hemicatenoid_n23_s5_sheet.png ; $(THUMB)
$(GALLERY)/fig5.png: $(FIG)/fig5.png ; $(THUMB)
$(GALLERY)/rod.png: $(FIG)/rod.png ; $(THUMB)
$(GALLERY)/frontier.png: runs/accuracy/report.md ; $(PY) -m analysis.figures.thumbnail runs/accuracy/frontier.png $@
$(GALLERY)/relax.png: runs/bench/relax.csv ; $(PY) -m analysis.figures.thumbnail runs/bench/relax.png $@
$(GALLERY)/cost.png: runs/bench/cost.csv ; $(PY) -m analysis.figures.thumbnail runs/bench/cost.png $@

gallery: $(foreach f,fig5 fig6 fig7 fig8 sheet_n23_s5 rod,$(GALLERY)/$(f).png) ## the figure gallery of docs/reproducing.md from the current code (runs 10 scenes, ~5 min)
gallery-all: gallery $(foreach f,frontier relax cost,$(GALLERY)/$(f).png) ## also the accuracy and benchmark plots (~40 min)

# -- an experiment, and exports ---------------------------------------------------------
# make fit: the experiment FIT_DATA against the runs n = 1, 2/3, 1/2 (QUICK=1: their draft
# twins, into runs/fit-quick/); prints the table. make vtk: a run's snapshots for ParaView.
FIT_DATA ?= runs/data/example_experiment.csv
FIT_TWIN := $(if $(QUICK),_quick,)
FIT_OUT := runs/fit$(if $(QUICK),-quick,)
FIT_RUNS := $(foreach s,$(FIG8),runs/$(s)$(FIT_TWIN))
VTK_SCENE ?= hemicatenoid_n23_s5

$(FIT_OUT)/fit.json: $(FIT_DATA) $(foreach r,$(FIT_RUNS),$(r)/.complete) $(ANALYSIS)
	$(PY) -m analysis fit $(FIT_DATA) $(FIT_RUNS) --out $(@D) >/dev/null
fit: $(FIT_OUT)/fit.json ## fit v0, time shift and n to FIT_DATA (default the example); QUICK=1: draft twins
	@cat $(FIT_OUT)/fit.md
	@echo "files: $(FIT_OUT)/fit.json fit.csv fit.md fit.png fit.pdf"

runs/vtk/%/film.pvd: runs/%/.complete $(ANALYSIS)
	$(PY) -m analysis export runs/$* --vtk --out $(@D) >/dev/null
vtk: runs/vtk/$(VTK_SCENE)/film.pvd ## a run's snapshots as .vtu + .pvd for ParaView (VTK_SCENE=..., default n = 2/3)
	@echo "open runs/vtk/$(VTK_SCENE)/film.pvd in ParaView"

# -- studies and benchmarks ---------------------------------------------------------------
sweep: need-SWEEP setup ## run a parameter sweep (SWEEP=file.toml; WORKERS=n) into runs/<name>/
	$(PY) -m orchestrate sweep $(SWEEP) $(if $(WORKERS),--workers $(WORKERS))

critical: runs/critical/summary.json ## critical half-separation d_c by bisection on the Hessian (~15 s)
runs/critical/summary.json: $(CODE) | setup
	$(PY) -m orchestrate.studies.critical --out $(@D)

tube-catenoid: runs/tube_catenoid/summary.json ## the film between tubes (rings of wire of finite thickness) against the exact film: convergence and d_c(w) (~15 CPU s)
runs/tube_catenoid/summary.json: $(CODE) | setup
	$(PY) -m orchestrate.studies.tube_catenoid --out $(@D)

mobius: runs/mobius_static/summary.json ## the Moebius film on its tube: w -> 0, continuation in the band's half-width, where its branch ends (~20 CPU min)
runs/mobius_static/summary.json: $(CODE) | setup
	$(PY) -m orchestrate.studies.mobius_static --out $(@D)

bench-relax: runs/bench/relax.csv ## relaxation strategies: CPU seconds against vertex count (~5 min)
runs/bench/relax.csv: $(CODE) | setup
	$(PY) -m orchestrate.studies.bench_relax --out $(@D)

bench-cost: runs/bench/cost.csv ## CPU per step against vertex count, share of time outside Evolver (~6 min, alone on the machine)
runs/bench/cost.csv: $(CODE) | setup
	$(PY) -m orchestrate.studies.bench_cost --out $(@D)

bench-naive: runs/bench/naive_vs_standard.json ## standard preset against a naive gradient-step loop (~14 min)
runs/bench/naive_vs_standard.json: $(CODE) | setup
	$(PY) -m orchestrate.studies.bench_naive --out $(@D)

bench: bench-relax bench-cost bench-naive ## every benchmark

rod-convergence: runs/rod_convergence/convergence.md ## the rod's climb against the exact ODE at three meshes, n = 1/2, 2/3, 1 (~2.5 CPU min)
runs/rod_convergence/convergence.md: $(CODE) runs/rod_n12.toml runs/rod_n23.toml runs/rod_n1.toml | setup
	$(PY) -m orchestrate.studies.rod_convergence --out $(@D)

STUDIES := euler_dt heun_dt adaptive relax mesh ab2 max_move
accuracy: runs/accuracy/report.md ## what accuracy costs: sweeps of dt, integrator, tolerances, mesh (~8 min on 2 cores, 15 CPU min)
# A study's case that fails (a health check stops it, named in sweep.csv) is one of its
# results, and the report shows it: exit 1 ("some cases failed") passes, bad input (2) not.
STUDY_SWEEP = $(PY) -m orchestrate sweep $< --out $(@D) || [ $$? -eq 1 ]
runs/accuracy_%/sweep.csv: runs/studies/accuracy/%.toml $(CODE) | setup
	$(STUDY_SWEEP)
runs/accuracy/report.md: $(foreach s,$(STUDIES),runs/accuracy_$(s)/sweep.csv) $(ANALYSIS)
	$(PY) -m analysis.accuracy --sweeps $(foreach s,$(STUDIES),runs/accuracy_$(s)) \
	    --reference runs/accuracy_heun_dt --out $(@D)

SEPARATION := variants exponents exponents_rules
separation: runs/separation/separation.md ## theta* under each way of modelling the separation after the pinch (~3 CPU min)
runs/separation_%/sweep.csv: runs/studies/separation/%.toml $(CODE) | setup
	$(STUDY_SWEEP)
runs/separation/separation.md: $(foreach s,$(SEPARATION),runs/separation_$(s)/sweep.csv) $(ANALYSIS)
	$(PY) -m analysis.separation_study --sweeps $(foreach s,$(SEPARATION),runs/separation_$(s)) \
	    --out $(@D) >/dev/null
	@cat $@

# -- housekeeping ---------------------------------------------------------------------
# Both delete only what the project marked as its own, never a file git tracks
# (orchestrate/clean.py; standard library only, so no .venv is needed).
clean: ## remove run outputs: the directories under runs/ that runs, sweeps, figures made
	@$(PYTHON) -m orchestrate.clean

clobber: ## clean, and remove the builds: .venv/, evolver/bin/, evolver/build/
	@$(PYTHON) -m orchestrate.clean --clobber
