# The README's two set-up commands: `make reproduce` and `make test`.
# Each creates .venv on a fresh machine and installs the package from this tree.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml | cksum | cut -d' ' -f1)

.PHONY: reproduce test bench venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test]"
	rm -f $(VENV)/.installed-*
	touch $(STAMP)

venv: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/raildamp reproduce

test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/raildamp bench

clean:
	rm -rf $(VENV) reproduction .pytest_cache .hypothesis
