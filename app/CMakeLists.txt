# The one executable: the command-line front-end (CLI11, header-only) over
# every module. The only target that links them all.
find_path(SHEARZONE_CLI11_INCLUDE CLI/CLI.hpp)
if(NOT SHEARZONE_CLI11_INCLUDE)
  message(FATAL_ERROR "shearzone needs CLI11 (Debian: libcli11-dev)")
endif()
add_executable(shearzone shearzone.cc)
target_include_directories(shearzone PRIVATE ${SHEARZONE_CLI11_INCLUDE})
target_link_libraries(shearzone shearzone_continuum shearzone_particles
  shearzone_calibration shearzone_validation)
deal_ii_setup_target(shearzone)
set_target_properties(shearzone PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${CMAKE_BINARY_DIR}/bin)
add_dependencies(shearzone shearzone_data)
install(TARGETS shearzone RUNTIME DESTINATION bin)
