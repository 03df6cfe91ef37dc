# What every module uses, nothing of the project's physics.
# shearzone_common (MPI, no deal.II): errors and exit codes, the revision,
# atomic files and staged directories, child processes, hashing, CSV
# tables, the log file, errors to exit codes.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(shearzone_common STATIC
  source/revision.cc
  source/files.cc
  source/process.cc
  source/csv.cc
  source/log.cc
  source/command.cc)
target_include_directories(shearzone_common PUBLIC include
  PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(shearzone_common PUBLIC MPI::MPI_CXX)
add_dependencies(shearzone_common revision_header)
target_compile_options(shearzone_common PRIVATE -Wall -Wextra
  $<$<CONFIG:Release>:-O2 -DNDEBUG> $<$<CONFIG:Debug>:-O0 -g>)
set_source_files_properties(source/files.cc PROPERTIES COMPILE_DEFINITIONS
  "SHEARZONE_PYTHON=\"${SHEARZONE_PYTHON}\"")

# shearzone_parameters: parameter files with --set overrides, read alike by
# every command (deal.II's ParameterHandler).
add_library(shearzone_parameters STATIC source/parameters.cc)
target_link_libraries(shearzone_parameters shearzone_common)
deal_ii_setup_target(shearzone_parameters)
