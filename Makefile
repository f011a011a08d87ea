# SkillKG-Gym: the two quick-start targets and a few helpers.
#
# `.venv` is a link to a virtual environment kept outside the clone, in
# $(SKILLKG_CACHE)/venvs/<hash of constraints.txt>, so a fresh clone (as in CI) reuses an
# environment already built for the same pins; only the editable install of this clone is
# redone, which also adds any dependency pyproject.toml gained since (a few seconds).

PYTHON ?= python3
SKILLKG_CACHE ?= $(HOME)/.cache/skillkg-gym
PIN_HASH := $(shell sha256sum constraints.txt | cut -c1-16)
VENV_DIR := $(SKILLKG_CACHE)/venvs/$(PIN_HASH)
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl
export SKILLKG_DATA ?= $(if $(wildcard ../shared/datasets/skillkg/SkillKG-meta),$(abspath ../shared/datasets/skillkg))
export PYOPENGL_PLATFORM ?= egl

.PHONY: venv leaderboard test lint format clean-venv

venv:
	@if [ ! -f "$(VENV_DIR)/.complete" ]; then \
		echo "==> creating the environment in $(VENV_DIR) (first time for these pins)"; \
		rm -rf "$(VENV_DIR)" && mkdir -p "$(dir $(VENV_DIR))" && \
		$(PYTHON) -m venv "$(VENV_DIR)" && \
		"$(VENV_DIR)/bin/pip" install --quiet --upgrade pip wheel setuptools && \
		"$(VENV_DIR)/bin/pip" install --quiet -c constraints.txt -e ".[dev]" && \
		touch "$(VENV_DIR)/.complete"; \
	fi
	@if [ "$$(readlink $(VENV) 2>/dev/null)" != "$(VENV_DIR)" ]; then \
		rm -rf $(VENV) && ln -s "$(VENV_DIR)" $(VENV); \
	fi
	@$(BIN)/pip install --quiet --no-build-isolation -c constraints.txt -e ".[dev]" \
		>"$(VENV_DIR)/editable.log" 2>&1 || { cat "$(VENV_DIR)/editable.log"; exit 1; }

leaderboard: venv
	$(BIN)/skillkg leaderboard

# The tests marked `neo4j` / `sparql` need the Neo4j and SPARQL test servers: `make test`
# starts each when none is running (and stops it again afterwards); .ci/run starts and stops
# them itself. WordNet comes from Debian's wordnet-base (.ci/run installs it).
test: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	@[ -f /usr/share/wordnet/data.noun ] || { echo "WordNet missing: apt-get install wordnet-base"; exit 1; }
	@started=0; sparql=0; \
	if ! $(BIN)/python -m kg.neo4j_server status >/dev/null 2>&1; then \
		$(BIN)/python -m kg.neo4j_server start >/dev/null && started=1 || exit 1; \
	fi; \
	if ! $(BIN)/python -m kg.sparql_server status >/dev/null 2>&1; then \
		$(BIN)/python -m kg.sparql_server start >/dev/null && sparql=1 || exit 1; \
	fi; \
	$(BIN)/pytest $(PYTEST_ARGS); code=$$?; \
	if [ $$started = 1 ]; then $(BIN)/python -m kg.neo4j_server stop >/dev/null; fi; \
	if [ $$sparql = 1 ]; then $(BIN)/python -m kg.sparql_server stop >/dev/null; fi; \
	exit $$code

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: venv
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean-venv:
	rm -rf $(VENV) "$(VENV_DIR)"
