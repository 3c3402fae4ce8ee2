# One command surface for developers and CI (CI runs .ci/run, which does what `make ci` does).
PY ?= python3

.PHONY: install test lint ci fly

install:
	$(PY) -m pip install ".[test,rllib]"

# The README's test command, as one line.
test:
	$(PY) -m pip install ".[test,rllib]" && cargo test --workspace && $(PY) -m pytest

lint:
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m mypy.stubtest tetherfly._core

ci:
	bash .ci/run

fly:
	tetherfly fly
