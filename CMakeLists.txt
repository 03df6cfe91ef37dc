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

add_subdirectory(continuum)
add_subdirectory(particles)
add_subdirectory(calibration)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
