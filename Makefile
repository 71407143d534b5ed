# cadtoy: every target sets itself up first (a .venv in this checkout).
# Debian's /usr/bin/python3.11 (statically linked; its changelog enables LTO/PGO builds) ran the
# search 11% faster than pyenv's plain shared build here, so it is preferred where installed.
PY      ?= $(firstword $(wildcard /usr/bin/python3.11) python3.11)
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
EXAMPLES := $(notdir $(patsubst %/toy.yaml,%,$(wildcard examples/*/toy.yaml)))

.PHONY: help install test test-fast test-slow demo lint bench examples clean $(EXAMPLES)

help:  ## list the targets
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/' | column -t -s "$$(printf '\t')"

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PY) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	@touch $(STAMP)

install: $(STAMP)  ## create .venv and install cadtoy with its test tools (quick when done)

test: install  ## run the whole test suite (slow CAD tests included)
	$(BIN)/python -m pytest

test-fast: install  ## the tests without the slow CAD ones
	$(BIN)/python -m pytest -m "not slow"

test-slow: install  ## only the slow CAD tests
	$(BIN)/python -m pytest -m slow

demo: install  ## synthesize the bundled crocodile-feeding toy into out/
	$(BIN)/cadtoy analyze examples/crocodile-feeding/toy.yaml
	$(BIN)/cadtoy synth examples/crocodile-feeding/toy.yaml --out out/crocodile-feeding

lint: install  ## ruff
	$(BIN)/ruff check cadtoy part_templates tests bench

bench: install  ## print the benchmark tables
	$(BIN)/python -m bench

examples: $(EXAMPLES)  ## synthesize every bundled example toy into out/<toy>/

$(EXAMPLES): install
	$(BIN)/cadtoy synth examples/$@/toy.yaml --out out/$@

clean:  ## remove outputs (keeps .venv)
	rm -rf out build *.egg-info
