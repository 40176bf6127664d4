# All set-up happens here, in a local virtual environment: a fresh clone needs
# only python3 (>= 3.11) and make.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
FMU := build/MulticopterPropulsion.fmu
NATIVE := build/native/MulticopterPropulsion.fmu
FMI3 := build/fmi3/MulticopterPropulsion.fmu
ROTORS := build/native/MulticopterRotors.fmu
ROTORS3 := build/fmi3/MulticopterRotors.fmu
QUAD := validation/systems/quadrotor.ssp
SSP := validation/systems/altitude_hold.ssp
BUILDERS := $(wildcard fmu_src/fmu_build/*.py)
SOURCES := $(wildcard fmu_src/*.py fmu_src/multicopter/*.py) $(BUILDERS)
# Each native FMU: the glue, the folders it is built from (fmu_src/<folder>/), the model package and the builders.
CHAIN_SOURCES := $(wildcard fmu_src/glue/* fmu_src/model/* fmu_src/chain/* fmu_src/multicopter/*.py) $(BUILDERS)
NATIVE_SOURCES := $(CHAIN_SOURCES) $(wildcard fmu_src/MulticopterPropulsion/*)
EXAMPLE_SOURCES := $(wildcard fmu_src/glue/* fmu_src/fmu_examples/*) fmu_src/fmu_build/system.py

.PHONY: all validate validate-stages mingw test test-oldest kernels lock fuzz fmu native fmi3 rotors ssp bench interop docs clean

# $(call apt,PACKAGE): a Debian package the target needs. Installed when missing where we may (as root,
# as on CI); elsewhere the build stops with the line to run.
define apt
	@dpkg -s $(1) >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(1); \
	  else echo "this needs the Debian package $(1): run  sudo apt-get install -y $(1)" >&2; exit 1; fi; }
endef

# $(call apt_if_root,PACKAGE): a Debian package that adds to a target (the win64 DLL, the valgrind test):
# installed when missing where we may; elsewhere the target goes on without it and says so.
define apt_if_root
	@dpkg -s $(1) >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(1); \
	  else echo "note: without the Debian package $(1) (sudo apt-get install -y $(1)) part of this is left out" >&2; fi; }
endef

all: validate

# Every dependency at the version, and with the hashes, of requirements.lock (the stack this commit was tested with);
# the project itself from this checkout, built by the setuptools of the lock.
LOCK := requirements.lock
OLDEST := requirements-oldest.lock
$(VENV)/.installed: pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

# Renew the locks from pyproject.toml's ranges (and tools/lock.in): the newest versions in requirements.lock, the
# lowest each range allows in requirements-oldest.lock; one set of versions for every Python from 3.11 on. Then run
# `make test` and `make test-oldest`: pyproject's ranges are the ones the suite has passed with.
UV_VERSION := 0.13.15
LOCK_TOOLS := build/lock-tools
UV_COMPILE = $(LOCK_TOOLS)/bin/uv pip compile pyproject.toml tools/lock.in --extra test --universal \
  --fork-strategy fewest --python-version 3.11 --generate-hashes --quiet
lock:
	$(PYTHON) -m venv $(LOCK_TOOLS)
	$(LOCK_TOOLS)/bin/pip install --quiet uv==$(UV_VERSION)
	$(UV_COMPILE) --upgrade -o $(LOCK)
	$(UV_COMPILE) --upgrade --resolution lowest-direct -o $(OLDEST)

# The suite with the lowest version of every dependency that pyproject.toml allows, in a venv of its own.
OLD_VENV := .venv-oldest
$(OLD_VENV)/.installed: pyproject.toml $(OLDEST)
	$(PYTHON) -m venv $(OLD_VENV)
	$(OLD_VENV)/bin/python -m pip install --quiet --require-hashes --no-deps -r $(OLDEST)
	$(OLD_VENV)/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

test-oldest: $(OLD_VENV)/.installed
	$(OLD_VENV)/bin/python -m pytest -p no:cacheprovider $(PARALLEL)

$(FMU): $(VENV)/.installed $(SOURCES)
	$(PY) -m fmu_build.slave $@

fmu: $(FMU)

# The win64 cross-compiler, installed where we may, once before the native builds (which make -j runs at once): an
# order-only prerequisite of each, so that it rebuilds none.
mingw:
	$(call apt_if_root,gcc-mingw-w64-x86-64)

# The native FMU: linux64, win64 where the cross-compiler is (installed as root), and the sources.
$(NATIVE): $(VENV)/.installed $(NATIVE_SOURCES) | mingw
	$(PY) -m fmu_build.native $@

native: $(NATIVE)

# The same model as an FMI 3.0 FMU (Co-Simulation and Model Exchange): fmi3.c in place of fmi2.c.
$(FMI3): $(VENV)/.installed $(NATIVE_SOURCES) | mingw
	$(PY) -m fmu_build.native $@ --fmi3

fmi3: $(FMI3)

# The rotor-level FMU (a command per rotor, rotor dynamics, one battery) from the same C model: FMI 2.0 and FMI 3.0,
# Co-Simulation and Model Exchange.
ROTOR_SOURCES := $(CHAIN_SOURCES) $(wildcard fmu_src/MulticopterRotors/*)
$(ROTORS): $(VENV)/.installed $(ROTOR_SOURCES) | mingw
	$(PY) -m fmu_build.rotors $@

$(ROTORS3): $(VENV)/.installed $(ROTOR_SOURCES) | mingw
	$(PY) -m fmu_build.rotors $@ --fmi3

rotors: $(ROTORS) $(ROTORS3)

# The closed-loop example: the native FMU, a vertical-dynamics and an altitude-controller FMU (C sources in
# fmu_src/fmu_examples) in an SSP 1.0 package.
CLOSED_LOOP := $(wildcard validation/closed_loop/*.py validation/ssp/*.py)
$(SSP): $(NATIVE) $(EXAMPLE_SOURCES) $(CLOSED_LOOP)
	$(PY) -m validation.closed_loop altitude_hold $(NATIVE) $@

# The 6-DOF example: the rotor-level FMU, a rigid-body and a flight-controller FMU (C sources in fmu_src/fmu_examples) in an
# SSP 1.0 package.
$(QUAD): $(ROTORS) $(EXAMPLE_SOURCES) $(CLOSED_LOOP)
	$(PY) -m validation.closed_loop quadrotor $(ROTORS) $@

ssp: $(SSP) $(QUAD)

# Beside each FMU, as the Reference FMUs ship theirs: <model>_README.md, a reference run <model>_ref.csv with its inputs
# <model>_in.csv and options <model>_ref.opt, from its folder's README.md and reference.toml (validation/delivery.py);
# make interop replays them.
REFS := $(FMU:.fmu=_ref.csv) $(NATIVE:.fmu=_ref.csv) $(FMI3:.fmu=_ref.csv) $(ROTORS:.fmu=_ref.csv) $(ROTORS3:.fmu=_ref.csv)
%_ref.csv: %.fmu validation/delivery.py $(wildcard fmu_src/*/reference.toml fmu_src/*/README.md)
	$(PY) -m validation.delivery $<

# Build the FMUs (pythonfmu: FMI 2 CS; native: FMI 2 CS + ME, FMI 3 CS + ME) and what ships beside each, check their
# modelDescriptions, run every published configuration through both FMI 2 ones, run the closed-loop example (plot in build/);
# cross-validate the propeller calibration and check that it reproduces the shipped one; replay the CMU Matrice 100
# recordings with the vehicle from its specifications and the calibrated one (parity plots in build/), refit the
# calibrated one, check that it reproduces the shipped file, and cross-validate it.
M100 := validation/data/cmu-m100
# Each stage a target of its own, run on every core (make -j) with each stage's output kept together: the builds as
# they come free, then the checks, the longest (the vehicle fit) first; the same commands, and the same results, as
# one after the other.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
STAGES := fit-vehicle calibrate fmus altitude-hold quadrotor problems-pythonfmu problems-native flights-specs flights-calibrated
validate:
	$(MAKE) --no-print-directory -j$(JOBS) --output-sync=target validate-stages

validate-stages: $(addprefix validate-,$(STAGES))

validate-fmus: $(FMU) $(NATIVE) $(FMI3) $(ROTORS) $(ROTORS3) $(REFS)
	$(VENV)/bin/fmpy validate $(FMU)
	$(VENV)/bin/fmpy validate $(NATIVE)
	$(VENV)/bin/fmpy validate $(FMI3)
	$(VENV)/bin/fmpy validate $(ROTORS)
	$(VENV)/bin/fmpy validate $(ROTORS3)
validate-altitude-hold: $(SSP)
	$(PY) -m validation system $(SSP) --plot build/altitude_hold.png
validate-quadrotor: $(QUAD) $(NATIVE)
	$(PY) -m validation system $(QUAD) --plot build/quadrotor.png --propulsion-fmu $(NATIVE)
validate-problems-pythonfmu: $(FMU)
	$(PY) -m validation validate --fmu $(FMU) --out build
validate-problems-native: $(NATIVE)
	$(PY) -m validation validate --fmu $(NATIVE) --out build/native
validate-calibrate: $(VENV)/.installed
	$(PY) -m validation calibrate --out build
validate-flights-specs: $(NATIVE)
	$(PY) -m validation flights $(M100) --vehicle matrice100 --fmu $(NATIVE) --plot build/flights_matrice100.png \
	  --out build/flights_matrice100.csv
validate-flights-calibrated: $(NATIVE)
	$(PY) -m validation flights $(M100) --vehicle matrice100_calibrated --fmu $(NATIVE) \
	  --plot build/flights_matrice100_calibrated.png --out build/flights_matrice100_calibrated.csv
validate-fit-vehicle: $(VENV)/.installed
	$(PY) -m validation fit-vehicle matrice100 --logs $(M100) --out build/matrice100_calibrated.toml \
	  --check validation/vehicles/matrice100_calibrated.toml --cross-validate
.PHONY: $(addprefix validate-,$(STAGES))

# The suite on every core (pytest-xdist), a test file per worker at a time: a file's module fixtures (a campaign read,
# a fit) are made once. The same tests, and the same results, on any number of cores.
PARALLEL := -n auto --dist loadfile
test: $(VENV)/.installed
	$(call apt_if_root,gcc-mingw-w64-x86-64)
	$(call apt_if_root,valgrind)
	$(call apt_if_root,wine64)
	$(PY) -m pytest $(PARALLEL)

# The fits, their reproduction checks, the goldens and the native batch against the Python model (pytest -m kernels)
# as other CPUs compute them: OpenBLAS's
# Prescott (SSE3) and Sandybridge (AVX) kernels in place of this CPU's, and numpy's loops with every dispatched
# target (AVX2, AVX-512 ...) turned off, down to its baseline.
NPY_DISPATCH = $(shell $(PY) -c "from numpy._core._multiarray_umath import __cpu_dispatch__; print(' '.join(__cpu_dispatch__))" 2>/dev/null)
kernels: $(VENV)/.installed
	OPENBLAS_CORETYPE=Prescott $(PY) -m pytest -q -m kernels -p no:cacheprovider
	OPENBLAS_CORETYPE=Sandybridge $(PY) -m pytest -q -m kernels -p no:cacheprovider
	NPY_DISABLE_CPU_FEATURES="$(NPY_DISPATCH)" $(PY) -m pytest -q -m kernels -p no:cacheprovider

# The property tests with fresh random cases (make test draws a fixed set, the same on every run).
fuzz: $(VENV)/.installed
	HYPOTHESIS_PROFILE=fuzz $(PY) -m pytest tests/test_properties.py tests/test_native.py -k "random or never or more or charge or speed_rises or any_parameters"

# Per-step cost of both FMUs (and the rotor-level one) in a C host and in fmpy, and a one-hour mission, against a
# trivial FMU.
bench: $(FMU) $(NATIVE) $(ROTORS)
	$(PY) -m validation.dev.bench --fmu $(FMU) --native $(NATIVE) --rotors $(ROTORS)

# fmi-sim, an independent Rust FMI importer, built once per machine into a cache outside the clone.
FMI_SIM_VERSION := 0.7.0
TOOLS ?= $(HOME)/.cache/multicopter-fmu/fmi-sim-$(FMI_SIM_VERSION)
FMI_SIM := $(TOOLS)/bin/fmi-sim

$(FMI_SIM):
	@command -v cargo >/dev/null || { echo "make interop needs cargo (Rust) to build fmi-sim"; exit 1; }
	$(call apt,libclang-dev)
	cargo install fmi-sim --version $(FMI_SIM_VERSION) --root $(TOOLS) --quiet

# The FMU in fmi-sim (no Python in the host) against fmpy, output by output; the closed-loop SSP package in
# OMSimulator ($OMSIMULATOR or on PATH: skipped, saying so, without it) against `validation system`.
interop: $(FMU) $(NATIVE) $(FMI3) $(ROTORS) $(ROTORS3) $(SSP) $(QUAD) $(REFS) $(FMI_SIM)
	FMI_SIM=$(FMI_SIM) $(PY) -m validation.dev.interop --fmu $(FMU) --native $(NATIVE) --fmi3 $(FMI3) --ssp $(SSP) \
	  --rotors $(ROTORS) --rotors3 $(ROTORS3) --quadrotor $(QUAD)

# Render every generated block of README.md from the code (make test fails when one is stale).
docs: $(FMU) $(NATIVE) $(FMI3) $(FMI_SIM)
	$(PY) -m validation.dev.docs --fmu $(FMU) --native $(NATIVE) --fmi3 $(FMI3) --fmi-sim $(FMI_SIM)

clean:
	rm -rf build $(VENV) $(OLD_VENV) $(SSP) $(QUAD)
