# Friction laws, the dissipation potential, and the one reader and writer
# of the calibration table. No deal.II.
add_library(shearzone_rheology STATIC source/calibration_table.cc)
target_include_directories(shearzone_rheology PUBLIC include)
target_link_libraries(shearzone_rheology PUBLIC shearzone_common)
