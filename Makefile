# Two entry points (see README): `make run` and `make test`.
# uv lives in a project-local tool venv; no managed Python is ever downloaded.
SHELL := /bin/bash
export UV_PYTHON_DOWNLOADS := never
export UV_PYTHON := 3.12
UV := .tools/bin/uv
PY := .venv/bin/python

.PHONY: setup run test test-fast lint format test-rust test-stub test-python test-python-fast bench report clean

$(UV):
	python3.12 -m venv .tools
	.tools/bin/pip install --quiet uv

.venv/.synced: $(UV) pyproject.toml Cargo.toml $(shell find rust -name '*.rs' -o -name Cargo.toml)
	$(UV) sync --quiet --inexact
	touch $@

# The tests run the sweep on Ray too, so they install the optional extra.
.venv/.synced-ray: .venv/.synced
	$(UV) sync --quiet --inexact --extra ray
	touch $@

setup: .venv/.synced

# The main job: check the model, then walk the paper scenario in Drake with
# its drift set, open loop, naive and corrected, seeds 0-4; results in out/paper.
run: setup
	$(PY) -m harness model-check
	$(PY) -m harness compare --scenario paper --seeds 0-4 --out out/paper

test: setup .venv/.synced-ray lint test-rust test-stub test-python

# The inner loop (CONTRIBUTING.md): the core's unit tests, the stub check and
# the pytest cases that walk no whole scenario; about a minute on a built tree.
test-fast: setup lint test-stub
	cargo test -p humanoid-core --lib --release --quiet
	$(PY) -m pytest -q -n 2 -m "not walk"

# Formatting and lint, checked; `make format` rewrites.
lint: setup
	cargo fmt --all --check
	$(PY) -m ruff format --check --quiet .
	$(PY) -m ruff check --quiet .

format: setup
	cargo fmt --all
	$(PY) -m ruff format --quiet .
	$(PY) -m ruff check --quiet --fix .

# Printed figures, never asserted. The IK peers (Pink, daqp) are a bench-only group.
bench: setup .venv/.synced-ray
	$(UV) sync --quiet --inexact --extra ray --group bench
	cargo bench -p humanoid-core
	$(PY) -m harness bench ik
	$(PY) -m harness bench sim
	$(PY) -m harness bench sweep
	$(PY) -m harness bench compare

# The benches are compiled too, so an API change cannot leave them broken;
# clippy's warnings fail the tests.
test-rust: setup
	cargo clippy --workspace --all-targets --release --quiet -- -D warnings
	cargo test --workspace --release
	cargo bench -p humanoid-core --no-run --quiet

# The extension's type stub against the module itself.
test-stub: setup
	$(PY) -m mypy.stubtest harness._core

# Every README figure and the committed study, regenerated from this tree
# (about 30 minutes on 2 cores; not part of the tests, which pin its headline rows).
# The sweep bench times the Ray engine too, so bench and report need the extra.
report: setup .venv/.synced-ray
	$(UV) sync --quiet --inexact --extra ray --group bench
	$(PY) -m harness report

test-python: setup
	$(PY) -m pytest -q -n 2

clean:
	rm -rf .venv .tools target
