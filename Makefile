# Two commands on a fresh machine: `make demo` and `make test`. Both bootstrap .venv from the
# lock (constraints.txt) when it is missing or older than pyproject.toml / constraints.txt.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.antpath-installed

.PHONY: demo test check lint bench lock openapi docs clean web-vendor system-deps

JS := bench/js
JS_STAMP := $(JS)/node_modules/.package-lock.json

# The first run costs about three minutes (pip about a minute, numba compiling its kernels about
# 90 s, both once); every step says what it does and pip and the warm-up show their progress.
$(STAMP): pyproject.toml constraints.txt
	@echo "antpath: [1/3] creating $(VENV) (first run only)"
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade "pip>=24"
	@echo "antpath: [2/3] installing antpath and its locked dependencies (about a minute on a fresh machine)"
	$(BIN)/python -m pip install --progress-bar on -c constraints.txt -e '.[dev]'
	@echo "antpath: [3/3] compiling the numba kernels once (about 90 s; cached afterwards)"
	$(BIN)/python -m antpath.service.execution.warmup
	touch $(STAMP)

# Foxglove's TypeScript MCAP reader and schemas (bench/mcap_js_check.py, pinned by the lock).
$(JS_STAMP): $(JS)/package.json $(JS)/package-lock.json
	@echo "antpath: installing the TypeScript recording check (npm ci in $(JS))"
	npm ci --no-audit --no-fund --prefix $(JS)

demo: $(STAMP)
	$(BIN)/antpath demo

# What the tests need beyond Python: Debian's Chromium (the workbench tests drive it; never a
# browser download) and Node.js with npm (the TypeScript recording check). Installed with
# apt-get when this user may (root, or sudo without a password); otherwise one line says
# exactly what to install, and the tests do not start.
SYSTEM_PKGS = $(if $(wildcard /usr/bin/chromium),,chromium) $(if $(shell command -v npm),,nodejs npm)
system-deps:
	@if [ -n "$(strip $(SYSTEM_PKGS))" ]; then \
	  if [ "$$(id -u)" -eq 0 ]; then SUDO=""; \
	  elif sudo -n true 2>/dev/null; then SUDO="sudo"; \
	  else echo "antpath: make test needs Debian packages: sudo apt-get install $(strip $(SYSTEM_PKGS))" >&2; exit 2; fi; \
	  echo "antpath: installing $(strip $(SYSTEM_PKGS)) (Debian packages, once)"; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $(SYSTEM_PKGS) >/dev/null; \
	fi

# Everything: lint, types and every test (browser, cluster, packaging and slow ones included).
test: system-deps $(STAMP) $(JS_STAMP) lint
	$(BIN)/python -m pytest -q

# The quick signal (a few minutes): lint, types and the tests not marked slow, browser,
# cluster or packaging (tests/conftest.py says which files carry which mark).
check: $(STAMP) lint
	$(BIN)/python -m pytest -q -m "not slow and not browser and not cluster and not packaging"

# mypy cannot follow a package-dir mapping, so it checks a tree of links built here (under
# .venv, never tracked) that has the installed layout: antpath/{geometry,aco,service}.
TYPECHECK := $(VENV)/typecheck
lint: $(STAMP)
	$(BIN)/ruff check geometry aco service tests bench antpath setup.py
	rm -rf $(TYPECHECK) && mkdir -p $(TYPECHECK)/antpath
	for f in antpath/*.py; do ln -s $(CURDIR)/$$f $(TYPECHECK)/$$f; done
	for d in geometry aco service; do ln -s $(CURDIR)/$$d $(TYPECHECK)/antpath/$$d; done
	cd $(TYPECHECK) && $(CURDIR)/$(BIN)/mypy --config-file $(CURDIR)/pyproject.toml

bench: $(STAMP)
	# the bench extra: the anchors some sections compare with (Pinocchio, OR-Tools, LKH, OMPL)
	$(BIN)/python -m pip install -q -c constraints.txt -e '.[dev,bench]' 'ompl==2.0.1'
	$(BIN)/python -m bench

# The robot program goldens (tests/data/programs/) and docs/programs.md's samples, from the
# demo's RS010N plan as the code plans it today (tests/service/test_programs_docs.py checks).
docs: $(STAMP)
	$(BIN)/python -m antpath.service.artifacts.docs_gen

openapi: $(STAMP)
	$(BIN)/python -m antpath.service.server.openapi_dump > openapi/openapi.json

# Refresh the vendored three.js (service/web/vendor/three) from the pinned npm package
# (service/web/package.json + package-lock.json); needs npm and the npm registry, nothing else.
# Only the files the page imports are kept, with three.js' LICENSE.
WEB_TMP := $(or $(TMPDIR),/tmp)/antpath-web-vendor
THREE_FILES := build/three.module.js build/three.core.js LICENSE \
	examples/jsm/loaders/STLLoader.js examples/jsm/loaders/OBJLoader.js \
	examples/jsm/loaders/PLYLoader.js examples/jsm/controls/OrbitControls.js
web-vendor:
	rm -rf $(WEB_TMP) && mkdir -p $(WEB_TMP)
	cp service/web/package.json service/web/package-lock.json $(WEB_TMP)/
	cd $(WEB_TMP) && npm ci --ignore-scripts --no-audit --no-fund
	rm -rf service/web/vendor/three && mkdir -p service/web/vendor/three
	for f in $(THREE_FILES); do cp $(WEB_TMP)/node_modules/three/$$f service/web/vendor/three/; done
	# the addons import 'three': point them at the file beside them (no import map needed)
	sed -i "s#from 'three';#from './three.module.js';#" service/web/vendor/three/*Loader.js \
		service/web/vendor/three/OrbitControls.js
	node -p "require('$(WEB_TMP)/node_modules/three/package.json').version" \
		> service/web/vendor/three/VERSION
	rm -rf $(WEB_TMP)

# Regenerate the lock from the current environment (run after changing dependencies).
lock: $(STAMP)
	$(BIN)/python -m pip freeze --exclude-editable | grep -v '^antpath' > constraints.txt

clean:
	rm -rf $(VENV) antpath-demo antpath-runs $(JS)/node_modules
