# The gaitkeeper GR(1) synthesizer (C++17 on BuDDy): see docs/slugs.md.
#   make            -> build/slugs
#   make asan       -> build/slugs-asan (AddressSanitizer + UBSan)
#   make test       -> build and run the C++-level checks (tests/run_checks.sh)
#   make clean

CXX      ?= g++
CXXFLAGS ?= -O3 -DNDEBUG
WARN     := -std=c++17 -Wall -Wextra -Wno-unused-parameter
LDLIBS   := -lbdd

SRC      := $(wildcard src/*.cpp)
HDR      := $(wildcard src/*.hpp)
OBJ      := $(patsubst src/%.cpp,build/obj/%.o,$(SRC))
AOBJ     := $(patsubst src/%.cpp,build/asan-obj/%.o,$(SRC))
# -O0: the sanitized build only runs the small cases of tests/slugs_golden, and compiles in half
# the CPU time of -O1 (62 s against 130 s on the 2-core machine, 2026-12-18).
ASANFL   := -O0 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined

.PHONY: all asan test clean

all: build/slugs

build/slugs: $(OBJ)
	$(CXX) $(CXXFLAGS) -o $@ $(OBJ) $(LDLIBS)

build/obj/%.o: src/%.cpp $(HDR)
	@mkdir -p build/obj
	$(CXX) $(WARN) $(CXXFLAGS) -c -o $@ $<

asan: build/slugs-asan

build/slugs-asan: $(AOBJ)
	$(CXX) $(ASANFL) -o $@ $(AOBJ) $(LDLIBS)

build/asan-obj/%.o: src/%.cpp $(HDR)
	@mkdir -p build/asan-obj
	$(CXX) $(WARN) $(ASANFL) -c -o $@ $<

test: build/slugs
	@sh tests/run_checks.sh build/slugs

clean:
	rm -rf build
