# Build the Rheolef ALG2 peer (Debian: librheolef-dev; rheolef-config on PATH):
#   make -C continuum/bench/rheolef                  # -> continuum/bench/rheolef/antiplane_alg2
#   make -C continuum/bench/rheolef BUILD=/some/dir  # -> /some/dir/antiplane_alg2
include $(shell rheolef-config --libdir)/rheolef/rheolef.mk
CXXFLAGS = -O2 $(INCLUDES_RHEOLEF)
LDLIBS   = $(LIBS_RHEOLEF)
BUILD   ?= .

$(BUILD)/antiplane_alg2: antiplane_alg2.cc
	$(CXX) $(CXXFLAGS) -o $@ $< $(LDLIBS)

clean:
	rm -f $(BUILD)/antiplane_alg2
.PHONY: clean
