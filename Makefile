# Two entry points (see README): `make run` and `make test`.
# uv lives in a project-local tool venv; no managed Python is ever downloaded.
SHELL := /bin/bash
export UV_PYTHON_DOWNLOADS := never
export UV_PYTHON := 3.12
UV := .tools/bin/uv
PY := .venv/bin/python

.PHONY: setup run test test-rust test-python bench clean

$(UV):
	python3.12 -m venv .tools
	.tools/bin/pip install --quiet uv

.venv/.synced: $(UV) pyproject.toml Cargo.toml $(shell find rust -name '*.rs' -o -name Cargo.toml)
	$(UV) sync --quiet --inexact
	touch $@

setup: .venv/.synced

# The main job: check the model, then walk the paper scenario open loop in
# Drake with its drift set; results in out/paper/open-loop.
run: setup
	$(PY) -m harness model-check
	$(PY) -m harness run --scenario paper --mode open-loop --out out/paper/open-loop

test: setup test-rust test-python

# Printed figures, never asserted. The IK peers (Pink, daqp) are a bench-only group.
bench: setup
	$(UV) sync --quiet --inexact --group bench
	cargo bench -p humanoid-core
	$(PY) -m harness bench ik

test-rust: setup
	cargo test --workspace --release

test-python: setup
	$(PY) -m pytest -q -n 2

clean:
	rm -rf .venv .tools target
