# All set-up happens here, in a local virtual environment: a fresh clone needs
# only python3 (>= 3.11) and make.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
FMU := build/MulticopterPropulsion.fmu
SOURCES := $(wildcard fmu_src/*.py fmu_src/multicopter/*.py)

.PHONY: all validate test fmu bench interop docs clean

# $(call apt,PACKAGE): a Debian package the target needs. Installed when missing where we may (as root,
# as on CI); elsewhere the build stops with the line to run.
define apt
	@dpkg -s $(1) >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(1); \
	  else echo "this needs the Debian package $(1): run  sudo apt-get install -y $(1)" >&2; exit 1; fi; }
endef

all: validate

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $@

$(FMU): $(VENV)/.installed $(SOURCES)
	$(PY) fmu_src/build_fmu.py $@

fmu: $(FMU)

# Build the FMU, check its modelDescription, run every published configuration.
validate: $(FMU)
	$(VENV)/bin/fmpy validate $(FMU)
	$(PY) -m validation validate --fmu $(FMU) --out build

test: $(VENV)/.installed
	$(PY) -m pytest

# A one-hour mission at 0.1 s steps, timed against a trivial pythonfmu FMU in the same process.
bench: $(FMU)
	$(PY) -m validation.bench $(FMU)

# fmi-sim, an independent Rust FMI importer, built once per machine into a cache outside the clone.
FMI_SIM_VERSION := 0.7.0
TOOLS ?= $(HOME)/.cache/multicopter-fmu/fmi-sim-$(FMI_SIM_VERSION)
FMI_SIM := $(TOOLS)/bin/fmi-sim

$(FMI_SIM):
	@command -v cargo >/dev/null || { echo "make interop needs cargo (Rust) to build fmi-sim"; exit 1; }
	$(call apt,libclang-dev)
	cargo install fmi-sim --version $(FMI_SIM_VERSION) --root $(TOOLS) --quiet

# The FMU in fmi-sim (no Python in the host) against fmpy, output by output.
interop: $(FMU) $(FMI_SIM)
	FMI_SIM=$(FMI_SIM) $(PY) -m validation.interop --fmu $(FMU)

# Render every generated block of README.md from the code (make test fails when one is stale).
docs: $(FMU) $(FMI_SIM)
	$(PY) -m validation.docs --fmu $(FMU) --fmi-sim $(FMI_SIM)

clean:
	rm -rf build $(VENV)
