# Shortcuts for developers; the README's two commands are scripts/run and
# scripts/test, which need no make on a fresh machine.
.PHONY: run test setup bench clean

run:
	scripts/run

test:
	scripts/test

setup:
	scripts/setup.sh

bench: setup
	.venv/bin/python benchmarks/planner_blocks.py

clean:
	rm -rf .venv .swipl .pytest_cache
