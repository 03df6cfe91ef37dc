# The calibration: statistics and fits (no deal.II), the plane-shear point
# and the campaign (on the DEM engine and the project's parameter files).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(shearzone_calibration_core STATIC
  source/statistics.cc
  source/fit.cc)
target_include_directories(shearzone_calibration_core PUBLIC include)
target_link_libraries(shearzone_calibration_core PUBLIC Eigen3::Eigen
  shearzone_rheology)
target_compile_options(shearzone_calibration_core PRIVATE -Wall -Wextra
  $<$<CONFIG:Release>:-O2 -DNDEBUG> $<$<CONFIG:Debug>:-O0 -g>)

add_library(shearzone_calibration STATIC
  source/plane_shear.cc
  source/campaign.cc)
target_include_directories(shearzone_calibration PUBLIC include)
target_link_libraries(shearzone_calibration shearzone_calibration_core
  shearzone_particles)
deal_ii_setup_target(shearzone_calibration)
