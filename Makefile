# The two set-up commands of README: `make demo` (the main job) and `make test`.
# Each one bootstraps what it needs on a fresh machine (system GL library, venv, packages).
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: demo test venv clean

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml scripts/bootstrap.sh scripts/constraints.txt
	bash scripts/bootstrap.sh $(VENV)
	touch $@

demo: venv
	$(PY) -m softarm_env.cli demo

test: venv
	$(PY) -m pytest -n 2
	bash scripts/test_mujoco3.sh

clean:
	rm -rf $(VENV) build *.egg-info
