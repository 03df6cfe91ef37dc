# Build the Rheolef ALG2 peer:  make -C continuum/bench/rheolef
# (needs Debian's librheolef-dev, rheolef, gmsh; rheolef-config on PATH)
include $(shell rheolef-config --libdir)/rheolef/rheolef.mk
CXXFLAGS = -O2 $(INCLUDES_RHEOLEF)
LDLIBS   = $(LIBS_RHEOLEF)

antiplane_alg2: antiplane_alg2.cc
	$(CXX) $(CXXFLAGS) -o $@ $< $(LDLIBS)

clean:
	rm -f antiplane_alg2
.PHONY: clean
