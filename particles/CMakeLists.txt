# The DEM engine: no deal.II in the core (contact laws, neighbour search,
# integrator, measurement), so that it stays fast to compile and to test.
find_package(OpenMP REQUIRED)
add_library(shearzone_dem_core STATIC
  source/contact.cc
  source/particles.cc
  source/neighbours.cc
  source/engine.cc
  source/balance.cc
  source/coarse_grain.cc)
target_include_directories(shearzone_dem_core PUBLIC include)
target_link_libraries(shearzone_dem_core PUBLIC OpenMP::OpenMP_CXX
  shearzone_common shearzone_geometry)
# deal.II's cached variables leave CMAKE_CXX_FLAGS_RELEASE empty for targets
# that do not use deal_ii_setup_target, so the optimisation is set here.
# -ffp-contract=off: no FMA contraction, so that the pair kernel's AVX2 and
# AVX-512 variants (engine.cc) give the generic one's bits;
# -fno-trapping-math: the kernel's branches if-convert (traps are never
# enabled, non-finite values are caught by the health check).
target_compile_options(shearzone_dem_core PRIVATE -Wall -Wextra
  -fno-math-errno -ffp-contract=off -fno-trapping-math
  $<$<CONFIG:Release>:-O3 -DNDEBUG> $<$<CONFIG:Debug>:-O0 -g>)

# LAMMPS (Debian package lammps) for the cross-check and the benchmark.
find_program(SHEARZONE_LAMMPS lmp)
# Open MPI's launcher, for LAMMPS's own 2-process speed-up beside the
# engine's 2-thread one.
find_program(SHEARZONE_MPIEXEC NAMES mpirun mpiexec)

# HDF5: the OpenMPI build that deal.II links, so that one library is loaded.
find_path(SHEARZONE_HDF5_INCLUDE hdf5.h PATHS /usr/include/hdf5/openmpi
  NO_DEFAULT_PATH)
find_library(SHEARZONE_HDF5_LIBRARY NAMES hdf5_openmpi hdf5)
# and its high-level API (H5LT: datasets and attributes in one call)
find_library(SHEARZONE_HDF5_HL_LIBRARY NAMES hdf5_openmpi_hl hdf5_hl)
if(NOT SHEARZONE_HDF5_INCLUDE OR NOT SHEARZONE_HDF5_LIBRARY OR
   NOT SHEARZONE_HDF5_HL_LIBRARY)
  message(FATAL_ERROR "shearzone needs HDF5 (Debian: libhdf5-openmpi-dev)")
endif()

# Parameters, scenes, files and commands of the particle code.
add_library(shearzone_particles STATIC
  source/parameters.cc
  source/scene.cc
  source/io.cc
  source/run.cc
  source/run_loop.cc
  source/registry.cc
  source/cylinder.cc
  source/lammps.cc
  source/bench.cc)
# (HDF5 public: the tests read the snapshots back with its C API)
target_include_directories(shearzone_particles PUBLIC include
  ${SHEARZONE_HDF5_INCLUDE})
target_link_libraries(shearzone_particles shearzone_dem_core
  shearzone_parameters ${SHEARZONE_HDF5_HL_LIBRARY} ${SHEARZONE_HDF5_LIBRARY})
set_source_files_properties(source/bench.cc PROPERTIES COMPILE_DEFINITIONS
  "SHEARZONE_LAMMPS=\"${SHEARZONE_LAMMPS}\";SHEARZONE_MPIEXEC=\"${SHEARZONE_MPIEXEC}\"")
deal_ii_setup_target(shearzone_particles)
