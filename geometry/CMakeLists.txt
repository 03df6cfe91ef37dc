# The split cylinder's geometry, the exact zero-width reference (Fermat's
# path) and zone profiles: no deal.II, used by the continuum and the DEM.
add_library(shearzone_geometry STATIC source/split_cylinder.cc
  source/zone_profile.cc source/zone_width.cc)
target_include_directories(shearzone_geometry PUBLIC include)
