# The README's two commands: `make demo` (the main job) and `make test`.
# Each sets up a virtual environment on first use, so a fresh machine with Python 3.11 needs nothing else.
PYTHON ?= python3.11
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed



.PHONY: setup demo test lint bench figures clean

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "Python 3.11 is needed (drake 1.51.1 has wheels for 3.11)"; exit 2; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev,dask,bench]"
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/gnosys-drake demo --out out/demo

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder tests

# The benchmarks' anchors (minigng) come with the bench extra, installed with the rest; Drake's IK
# and the chapter's numbers need nothing.
bench: $(STAMP)
	$(BIN)/gnosys-drake bench --json out/bench.json

# The chapter's figures, from a learnt memory (learnt into out/memory first if there is none).
figures: $(STAMP)
	$(BIN)/gnosys-drake figures --out docs/figures --memory out/memory

clean:
	rm -rf out build dist *.egg-info
