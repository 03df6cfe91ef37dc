# The validation campaigns: DEM runs beside continuum models and Snell's
# law, the report. Runs the DEM and the continuum as child processes of the
# same executable; draws on the calibration for the laws and for missing
# points.
add_library(shearzone_validation STATIC
  source/campaign.cc
  source/report.cc
  source/validate.cc)
target_include_directories(shearzone_validation PUBLIC include)
target_link_libraries(shearzone_validation shearzone_calibration
  shearzone_rheology shearzone_geometry shearzone_parameters)
deal_ii_setup_target(shearzone_validation)
