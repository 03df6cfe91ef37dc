# The deal.II solver.
add_library(shearzone_continuum STATIC
  source/parameters.cc
  source/mesh.cc
  source/solver.cc
  source/nonlocal.cc
  source/field.cc
  source/nonlocal_run.cc
  source/driver.cc
  source/zone.cc
  source/output.cc
  source/run.cc
  source/study.cc
  source/bench.cc)
target_include_directories(shearzone_continuum PUBLIC include)
target_link_libraries(shearzone_continuum shearzone_parameters
  shearzone_geometry shearzone_rheology nlohmann_json::nlohmann_json)
deal_ii_setup_target(shearzone_continuum)

# The Rheolef ALG2 peer of `shearzone bench continuum` (continuum/bench/),
# built into bin/ when Rheolef is installed (Debian: librheolef-dev).
find_program(RHEOLEF_CONFIG rheolef-config)
if(RHEOLEF_CONFIG)
  set(alg2 ${CMAKE_BINARY_DIR}/bin/antiplane_alg2)
  add_custom_command(OUTPUT ${alg2}
    COMMAND make -s -C ${CMAKE_CURRENT_SOURCE_DIR}/bench/rheolef
            BUILD=${CMAKE_BINARY_DIR}/bin
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/rheolef/antiplane_alg2.cc
    COMMENT "Building the Rheolef peer antiplane_alg2")
  add_custom_target(rheolef_peer ALL DEPENDS ${alg2})
  install(PROGRAMS ${alg2} DESTINATION bin)
else()
  message(STATUS "Rheolef not found: the bench's ALG2 peer is not built")
endif()
