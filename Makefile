# Thin layer over the CMake presets (CMakePresets.json). Each target installs what is missing
# (scripts/install-deps), configures and builds first.
#   make figures   regenerate every figure of the paper (small tier; TIER=resolved for the
#                  resolved tier, TIER=resolved FROM=archive to redraw it from data-resolved/,
#                  TIER=paper for the paper tier; TIER=resolved STORE=archive stores every case
#                  in data-resolved/ as soon as it ends and keeps the cases finished by an
#                  earlier, killed call; CASES=<regex> limits the steps, e.g. CASES='hs_L20')
#                  ENGINE=lammps runs every case with LAMMPS under LAUNCH (default 'mpirun -np 2',
#                  e.g. LAUNCH='srun -n 64') in build-lammps/ (build-<tier>-lammps/ for another tier)
#   make test      the whole CTest suite on 2 cores
#   make paper     the literate reproduction document (build/paper/reproduction.html, .pdf, .md)
#   make bench     granular-sim against LAMMPS on the same decks
#   make cluster-jobs  Slurm job scripts of the tier's cases in $(BUILD)/cluster-jobs/ (README.md there;
#                  e.g. TIER=paper ENGINE=lammps LAUNCH='srun -n 64'), with its cost from make bench
TIER ?= small
# FROM=archive (resolved tier): redraw the figures and the document from data-resolved/.
FROM ?=
RESOLVED := resolved$(if $(filter archive,$(FROM)),-archive,)
PRESET := $(if $(filter paper,$(TIER)),paper,$(if $(filter resolved,$(TIER)),$(RESOLVED),release))
# ENGINE=lammps: the same preset in a build folder of its own, configured with GRANULAR_ENGINE.
ENGINE ?= granular-sim
LAUNCH ?= mpirun -np 2
BUILD_BASE := $(if $(filter paper,$(TIER)),build-paper,$(if $(filter resolved,$(TIER)),build-$(RESOLVED),build))
BUILD := $(if $(filter lammps,$(ENGINE)),$(if $(filter build,$(BUILD_BASE)),build-lammps,$(BUILD_BASE)-lammps),$(BUILD_BASE))
ENGINE_ARGS := $(if $(filter lammps,$(ENGINE)),-B $(BUILD) -DGRANULAR_ENGINE=lammps "-DGRANULAR_LAUNCH=$(LAUNCH)",)
JOBS ?= 2
# STORE=archive (resolved tier): store the finished cases in data-resolved/ (GRANULAR_STORE_ARCHIVE).
STORE ?=
CASES ?=
STORING := $(if $(filter archive,$(STORE)),$(if $(filter resolved,$(TIER)),yes,),)

.PHONY: all deps build test quick figures paper bench lammps-reference speed-error clean cluster-jobs

all: build

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake --preset $(PRESET) $(ENGINE_ARGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure --timeout 1200

quick: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure -L quick

figures: build
ifeq ($(STORING),yes)
	cmake --preset $(PRESET) -DGRANULAR_STORE_ARCHIVE=ON > /dev/null; \
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure -L figure $(if $(CASES),-R '$(CASES)'); status=$$?; \
	cmake --preset $(PRESET) -DGRANULAR_STORE_ARCHIVE=OFF > /dev/null; exit $$status
else
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure -L figure $(if $(CASES),-R '$(CASES)')
endif

# The literate document build/paper/reproduction.html (pandoc), .pdf (Chromium) and .md; runs
# whatever figures are not yet made.
paper: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure -R '^paper\.build$$'

# Refresh stored reference runs: configure with a LIVE option on, run the chain (which stores its
# outputs), then configure with it off again, whatever the chain's result.
#   $(call refresh_stored,<LIVE option>,<test regex>)
refresh_stored = cmake --preset $(PRESET) -D$(1)=ON; \
  ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure -R '$(2)'; status=$$?; \
  cmake --preset $(PRESET) -D$(1)=OFF > /dev/null; exit $$status

# The stored LAMMPS side of the validation chain (data-small/validation/lammps/): LAMMPS runs
# the deck and its analysis is stored; then the suite compares against it again.
lammps-reference: build
	$(call refresh_stored,GRANULAR_VALIDATION_LAMMPS_LIVE,^validation[.])

# The stored runs of the speed-against-error study (data-small/speed_vs_error/; TIER=resolved:
# data-resolved/speed_vs_error/): every run of figures/speed_vs_error/ live, then stored; the
# chains summarise the stored ones.
speed-error: build
	$(call refresh_stored,GRANULAR_SPEED_ERROR_LIVE,^speed_vs_error[.])

bench: build
	BUILD_DIR=$(CURDIR)/$(BUILD) scripts/bench --real-use

clean:
	rm -rf build build-resolved build-resolved-archive build-paper build-debug build-lammps build-*-lammps

cluster-jobs: build
	cmake -DBUILD=$(CURDIR)/$(BUILD) -DOUT=$(CURDIR)/$(BUILD)/cluster-jobs -DBENCH=$(CURDIR)/build/bench/bench.txt -P scripts/cluster_jobs.cmake
	@echo "job scripts and their README: $(BUILD)/cluster-jobs/"
