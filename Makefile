# The two commands of the README:
#   make reproduce   set up (Debian packages, Python package) and run the main job
#   make test        set up, then run every test: ctest and pytest
PYTHON ?= python3
JOBS ?= 2
CTEST_BUILD ?= build/ctest

.PHONY: setup system-deps python-package reproduce test ctest pytest bench clean

setup: system-deps python-package

system-deps:
	bash scripts/install-debian-deps.sh

python-package:
	$(PYTHON) -m pip install --quiet ".[test,ray]"

reproduce: setup
	$(PYTHON) -m marl_ik_cpp reproduce --out results

ctest:
	cmake -S . -B $(CTEST_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DMARL_IK_BUILD_TESTS=ON
	cmake --build $(CTEST_BUILD) -j $(JOBS)
	ctest --test-dir $(CTEST_BUILD) --output-on-failure -j $(JOBS)

pytest:
	$(PYTHON) -m pytest -q

test: setup ctest pytest

clean:
	rm -rf build
