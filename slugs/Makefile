# The gaitkeeper GR(1) synthesizer (C++17 on BuDDy). Filled in by the synthesizer issue.
.PHONY: all test clean
all:
	@echo "slugs: the synthesizer has not landed yet (issue 3); nothing to build"
test:
	@true
clean:
	rm -rf build
