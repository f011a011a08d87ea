# SkillKG-Gym: the two quick-start targets and a few helpers.
#
# `make venv` builds this clone's `.venv` (.ci/make_venv.py): the dependencies live once per
# set of pins in $(SKILLKG_CACHE)/deps/<key> and are shared by every clone (the first clone
# with new pins installs them, minutes; the next one starts in seconds), while each clone's
# `.venv` has its own interpreter, console scripts and editable install, so it always runs
# that clone's code, even beside another clone or CI.

PYTHON ?= python3
SKILLKG_CACHE ?= $(HOME)/.cache/skillkg-gym
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl
export SKILLKG_DATA ?= $(if $(wildcard ../shared/datasets/skillkg/SkillKG-meta),$(abspath ../shared/datasets/skillkg))
export PYOPENGL_PLATFORM ?= egl

.PHONY: venv leaderboard test lint format clean-venv

venv:
	@bash .ci/system_deps.sh
	@$(PYTHON) .ci/make_venv.py --cache "$(SKILLKG_CACHE)" --venv $(VENV)

# The full leaderboard, written into the committed reference results (results/); a quick
# or partial run (skillkg leaderboard --quick / --stages) writes a run directory under runs/.
leaderboard: venv
	$(BIN)/skillkg leaderboard --update-results

# The tests marked `neo4j` / `sparql` need the Neo4j and SPARQL test servers: `make test`
# starts each when none is running (and stops it again afterwards); .ci/run starts and stops
# them itself. WordNet comes from Debian's wordnet-base (`make venv` installs it when missing).
test: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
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

# This clone's environment only; the shared dependencies stay in $(SKILLKG_CACHE)/deps.
clean-venv:
	rm -rf $(VENV)
