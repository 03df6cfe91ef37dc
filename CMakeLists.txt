cmake_minimum_required(VERSION 3.16)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
deal_ii_initialize_cached_variables()

project(shearzone LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Debug or Release" FORCE)
endif()

find_program(CCACHE ccache)
if(CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE})
endif()

if(NOT DEAL_II_WITH_PETSC OR NOT DEAL_II_WITH_P4EST OR NOT DEAL_II_WITH_GMSH)
  message(FATAL_ERROR "shearzone needs deal.II with PETSc, p4est and gmsh "
                      "(Debian: libdeal.ii-dev)")
endif()
find_package(nlohmann_json 3 REQUIRED)

# Python with matplotlib draws the PNG pictures.
find_program(SHEARZONE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SHEARZONE_PYTHON)
  find_program(SHEARZONE_PYTHON python3)
endif()

# The git revision, refreshed at every build.
add_custom_target(revision_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_BINARY_DIR}/generated/shearzone/revision.h
          -P ${CMAKE_SOURCE_DIR}/cmake/revision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/shearzone/revision.h
  COMMENT "git revision")

# The installed data (plotting scripts, the bench's peer inputs) lie in
# share/shearzone beside bin/; the build tree has the same layout, so that
# the executable finds them relative to itself in both.
set(SHEARZONE_DATA_DIR ${CMAKE_BINARY_DIR}/share/shearzone)
file(GLOB shearzone_scripts CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scripts/*.py)
file(GLOB shearzone_continuum_scenes CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/continuum/scenes/*.prm)
file(GLOB shearzone_particle_scenes CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/particles/scenes/*.prm)
set(shearzone_data_files)
# shearzone_data(FILE DESTINATION): FILE into share/shearzone/DESTINATION
# of the build tree and of the installation.
function(shearzone_data file destination)
  get_filename_component(name ${file} NAME)
  set(target ${SHEARZONE_DATA_DIR}/${destination}/${name})
  add_custom_command(OUTPUT ${target}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${target}
    DEPENDS ${file})
  set(shearzone_data_files ${shearzone_data_files} ${target} PARENT_SCOPE)
  install(FILES ${file} DESTINATION share/shearzone/${destination})
endfunction()
foreach(f ${shearzone_scripts})
  shearzone_data(${f} scripts)
endforeach()
foreach(f ${shearzone_continuum_scenes})
  shearzone_data(${f} scenes/continuum)
endforeach()
foreach(f ${shearzone_particle_scenes})
  shearzone_data(${f} scenes/particles)
endforeach()
shearzone_data(${CMAKE_SOURCE_DIR}/continuum/bench/freefem/antiplane_regularised.edp
  bench)
shearzone_data(${CMAKE_SOURCE_DIR}/continuum/bench/measure_p1.py bench)
add_custom_target(shearzone_data ALL DEPENDS ${shearzone_data_files})

# Dependencies point one way: common <- geometry, rheology <- continuum,
# particles <- calibration <- validation <- app (README.md, "Layout").
add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(rheology)
add_subdirectory(continuum)
add_subdirectory(particles)
add_subdirectory(calibration)
add_subdirectory(validation)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
