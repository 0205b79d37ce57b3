# The two commands of the README.  Each first sets up whatever is missing
# (scripts/setup.sh: Debian packages, SWI-Prolog >= 9.1.12, .venv/).
.PHONY: run test setup bench clean

run: setup
	.venv/bin/midca run

test: setup
	.venv/bin/python -m pytest -q

setup:
	@scripts/setup.sh

bench: setup
	.venv/bin/python benchmarks/planner_blocks.py

clean:
	rm -rf .venv .swipl .pytest_cache
