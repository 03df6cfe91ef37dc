# Zone geometry, exact reference and the mu(I) law: no deal.II, shared with
# the particle code.
add_library(shearzone_geometry STATIC source/split_cylinder.cc)
target_include_directories(shearzone_geometry PUBLIC include)

# The deal.II solver.
add_library(shearzone_continuum STATIC
  source/parameters.cc
  source/mesh.cc
  source/solver.cc
  source/zone.cc
  source/output.cc
  source/run.cc
  source/study.cc
  source/bench.cc
  source/process.cc)
target_include_directories(shearzone_continuum PUBLIC include
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(shearzone_continuum shearzone_geometry
  nlohmann_json::nlohmann_json)
add_dependencies(shearzone_continuum revision_header)
set_source_files_properties(source/study.cc source/output.cc source/bench.cc
  PROPERTIES COMPILE_DEFINITIONS
  "SHEARZONE_PYTHON=\"${SHEARZONE_PYTHON}\";SHEARZONE_SCRIPT_DIR=\"${CMAKE_SOURCE_DIR}/scripts\";SHEARZONE_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
set_property(SOURCE source/run.cc APPEND PROPERTY COMPILE_OPTIONS
  -include shearzone/revision.h)
deal_ii_setup_target(shearzone_continuum)
