# The DEM engine: no deal.II in the core (contact laws, neighbour search,
# integrator, measurement), so that it stays fast to compile and to test.
find_package(OpenMP REQUIRED)
add_library(shearzone_dem_core STATIC
  source/contact.cc
  source/particles.cc
  source/neighbours.cc
  source/engine.cc)
target_include_directories(shearzone_dem_core PUBLIC include)
target_link_libraries(shearzone_dem_core PUBLIC OpenMP::OpenMP_CXX)
target_compile_options(shearzone_dem_core PRIVATE -Wall -Wextra)
