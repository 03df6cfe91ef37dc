add_executable(shearzone shearzone.cc)
target_link_libraries(shearzone shearzone_continuum shearzone_particles
  shearzone_calibration)
deal_ii_setup_target(shearzone)
set_target_properties(shearzone PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${CMAKE_BINARY_DIR}/bin)
