# Shortcuts for the scripts in scripts/; the README's two commands are
#   bash scripts/reproduce.sh     set up, then run the paper's reproduction
#   bash scripts/test.sh          check the size limits, set up, then run ctest and pytest
PYTHON ?= python3

.PHONY: setup reproduce test bench clean

setup:
	PYTHON=$(PYTHON) bash scripts/setup.sh

reproduce:
	PYTHON=$(PYTHON) bash scripts/reproduce.sh

test:
	PYTHON=$(PYTHON) bash scripts/test.sh

bench:
	cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DMARL_IK_BUILD_BENCH=ON -DMARL_IK_BUILD_TESTS=OFF
	cmake --build build/bench -j 2
	$(PYTHON) bench/compare.py --build build/bench --precision

clean:
	rm -rf build
