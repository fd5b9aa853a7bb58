# OMPL comparison harness (Debian libompl-dev 1.5.2): `make` then `./run.sh`.
# Links libompl alone: Debian's ompl.pc names boost .so files that only the boost -dev
# packages provide, and libompl already carries its boost dependencies.
CXXFLAGS ?= -O2 -std=c++17
ompl_bench: ompl_bench.cpp
	$(CXX) $(CXXFLAGS) -o $@ $< $$(pkg-config --cflags ompl) -lompl -lpthread
clean:
	rm -f ompl_bench
