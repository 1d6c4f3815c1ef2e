# The two set-up commands of the README.  Both work on a fresh machine.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DEVSTAMP := $(VENV)/.installed-dev

.PHONY: demo test test-strict lint typecheck clean reproduce

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e .
	touch $@

# The dev set-up also installs Debian's chromium and chromedriver when missing: the
# reproduction report's page is tested in a real browser (tests/report/test_browser.py).
$(DEVSTAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e '.[dev]'
	@(command -v chromium && command -v chromedriver) >/dev/null || \
	  ( if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	    ($$SUDO apt-get update -qq && \
	     $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver) \
	    || echo "note: could not install chromium and chromium-driver (apt-get); the browser test will fail under make test" )
	touch $@ $(STAMP)

demo: $(STAMP)
	$(BIN)/armctl run pera3-circle-sim --out out/pera3-circle-sim --force
	$(BIN)/armctl draw heart --method force --out out/draw-pera3-heart --force

test: $(DEVSTAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples
	$(BIN)/mypy
	ARMCTL_REQUIRE_BROWSER=1 $(BIN)/python -m pytest -n 2 --dist worksteal -q

# The default session's strictness plus every jaxtyping annotation of armctl checked at run
# time (beartype): it slows tracing, so it runs on the modelling, control and simulation
# tests only (timings in docs/design.md, "The test session").
STRICT_SUBSET := tests/robots tests/test_hamiltonian.py tests/control tests/sim
test-strict: $(DEVSTAMP)
	ARMCTL_STRICT_TYPES=1 $(BIN)/python -m pytest -n 2 --dist worksteal -q $(STRICT_SUBSET)

reproduce: $(STAMP)
	$(BIN)/armctl reproduce --quick --out out/reproduce

lint: $(DEVSTAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples

clean:
	rm -rf $(VENV) out .pytest_cache
