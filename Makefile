# `make demo` runs the main job on the small CPU default; `make test` runs the tests.
# Both create .venv (Python 3.12, see .python-version) and install what is missing first.
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-$(shell cksum pyproject.toml | cut -d' ' -f1)
PYTHON ?= python

.PHONY: setup system demo test bench clean

setup: $(STAMP) system

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info[:2] == (3, 12), sys.version' 2>/dev/null || \
	  { echo "error: lerobot 0.6.1 needs Python 3.12; '$(PYTHON)' is $$($(PYTHON) --version 2>&1). Install it (pyenv install 3.12.1) or run make PYTHON=/path/to/python3.12"; exit 1; }
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	$(PY) -m pip check
	rm -f $(VENV)/.installed-*; touch $@

# System libraries: EGL/Mesa for headless MuJoCo rendering (required), FFmpeg for
# torchcodec's fast video decoding (optional: lerobot falls back to PyAV without it).
system:
	@missing=""; \
	ldconfig -p | grep -q 'libEGL.so.1' || missing="$$missing libegl1 libgl1-mesa-dri"; \
	ldconfig -p | grep -q 'libavutil.so' || missing="$$missing ffmpeg"; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  if command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	  else echo "warning: cannot install$$missing here (needs root and apt-get)"; fi; \
	fi

demo: setup
	$(PY) -m pipeline demo

test: setup
	$(PY) -m pytest -q

bench: setup
	$(PY) bench/collect.py

clean:
	rm -rf artifacts
