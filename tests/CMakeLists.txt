# The test suite, laid out per module like the code. Every GoogleTest test
# is registered by gtest_discover_tests, under the prefix of its module
# ("continuum.Regression.DefaultSceneAnglesAndOutputDirectory"); the tests
# of the command line (tests/app) are registered by name below.
find_package(GTest REQUIRED)
include(GoogleTest)
find_program(MPIEXEC_EXECUTABLE NAMES mpirun mpiexec)

# gtest_discover_tests with the project's settings: the module's prefix, a
# skipped test shown as skipped, and time for MPI's start-up while listing.
function(shearzone_discover target prefix)
  gtest_discover_tests(${target}
    TEST_PREFIX ${prefix}.
    DISCOVERY_TIMEOUT 120
    PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" ${ARGN})
endfunction()

# common: files, CSV, logs, processes, hashing, parameter overrides.
add_executable(test_common common/test_common.cc support/mpi_main.cc)
target_link_libraries(test_common shearzone_parameters GTest::gtest)
deal_ii_setup_target(test_common)
shearzone_discover(test_common common)

# geometry: the exact reference and zone profiles (no deal.II).
add_executable(test_geometry geometry/test_geometry.cc geometry/test_zone_width.cc)
target_link_libraries(test_geometry shearzone_geometry GTest::gtest_main)
shearzone_discover(test_geometry geometry)

# rheology: friction laws, the dissipation potential, the calibration table.
add_executable(test_rheology rheology/test_rheology.cc support/mpi_main.cc)
target_link_libraries(test_rheology shearzone_rheology GTest::gtest)
target_include_directories(test_rheology PRIVATE
  ${CMAKE_SOURCE_DIR}/rheology/include)
deal_ii_setup_target(test_rheology)
shearzone_discover(test_rheology rheology)

# continuum: meshes, Newton, manufactured solutions, regression scenes, bad
# input and failures, the calibrated materials.
add_executable(test_continuum support/mpi_main.cc continuum/test_mesh.cc
  continuum/test_newton.cc continuum/test_scene.cc
  continuum/test_manufactured.cc continuum/test_grid.cc
  continuum/test_nonlocal.cc continuum/test_nonlocal_run.cc)
target_link_libraries(test_continuum shearzone_continuum GTest::gtest)
target_compile_definitions(test_continuum PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_continuum)
shearzone_discover(test_continuum continuum)
# The MPI tests on two processes (skipped in the serial run above).
add_test(NAME continuum.Mpi.two_processes
  COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np 2
          $<TARGET_FILE:test_continuum> --gtest_filter=Mpi.*)
set_tests_properties(continuum.Mpi.two_processes PROPERTIES PROCESSORS 2)

# particles: the DEM engine (no deal.II, no MPI in the core).
add_executable(test_dem particles/test_physics.cc particles/test_engine.cc particles/test_contact.cc
  particles/test_coarse_grain.cc)
target_link_libraries(test_dem shearzone_dem_core GTest::gtest_main)
shearzone_discover(test_dem particles)

# particles: bad input, failure paths, restarts, the split cylinder.
add_executable(test_dem_input support/mpi_main.cc particles/test_input.cc
  particles/test_cylinder.cc particles/test_run_loop.cc)
target_link_libraries(test_dem_input shearzone_particles GTest::gtest)
target_compile_definitions(test_dem_input PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_dem_input)
shearzone_discover(test_dem_input particles)

# particles: the split cylinder with LAMMPS as its engine, on 2 MPI
# processes (skipped where lmp or mpirun is not on the PATH).
add_executable(test_dem_cylinder_lammps support/mpi_main.cc
  particles/test_cylinder_lammps.cc)
target_link_libraries(test_dem_cylinder_lammps shearzone_particles GTest::gtest)
target_compile_definitions(test_dem_cylinder_lammps PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_dem_cylinder_lammps)
shearzone_discover(test_dem_cylinder_lammps particles PROCESSORS 2)

# particles: the cross-check against LAMMPS (Debian package lammps). Built
# always: where `lmp` is missing the test fails and says so.
find_program(SHEARZONE_LAMMPS lmp)
add_executable(test_dem_lammps particles/test_lammps.cc)
target_link_libraries(test_dem_lammps shearzone_particles GTest::gtest_main)
target_compile_definitions(test_dem_lammps PRIVATE
  SHEARZONE_LAMMPS="${SHEARZONE_LAMMPS}")
deal_ii_setup_target(test_dem_lammps)
shearzone_discover(test_dem_lammps particles)

# calibration: statistics and fits against known answers (no deal.II).
add_executable(test_calibration_core calibration/test_statistics.cc)
target_link_libraries(test_calibration_core shearzone_calibration_core
  GTest::gtest_main)
shearzone_discover(test_calibration_core calibration)

# calibration: a tiny plane-shear point (natively and with its shear in
# LAMMPS), the resume of an interrupted campaign, the report of synthetic
# points.
add_executable(test_calibration support/mpi_main.cc
  calibration/test_campaign.cc)
target_link_libraries(test_calibration shearzone_calibration GTest::gtest)
target_compile_definitions(test_calibration PRIVATE
  SHEARZONE_LAMMPS="${SHEARZONE_LAMMPS}")
deal_ii_setup_target(test_calibration)
shearzone_discover(test_calibration calibration)

# The whole chain, across modules (the only test binary that links them
# all, as the executable does): synthetic calibration points through the
# report into the table, read back by the continuum.
add_executable(test_chain support/mpi_main.cc app/test_chain.cc)
target_link_libraries(test_chain shearzone_continuum shearzone_calibration
  GTest::gtest)
target_compile_definitions(test_chain PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_chain)
shearzone_discover(test_chain app)

# The command line end to end (exit codes, messages, --set, the outputs).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME app.command_line
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/app/test_command_line.py
          $<TARGET_FILE:shearzone> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/command-line)
set_tests_properties(app.command_line PROPERTIES PROCESSORS 2)
# The modules' dependencies point one way (includes and links).
add_test(NAME app.layout
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/app/test_layout.py
          ${CMAKE_SOURCE_DIR})
# The installation: `cmake --install` into a temporary prefix gives a binary
# that finds its scripts relative to itself (its default run writes the PNG).
add_test(NAME app.install
  COMMAND sh -c "rm -rf install-test && \"$0\" --install \"$1\" --prefix install-test/prefix > install-test.log && mkdir -p install-test/run && cd install-test/run && ../prefix/bin/shearzone run ../prefix/share/shearzone/scenes/continuum/default.prm > run.log && test \"$(head -c 4 output/default/shear_rate.png | od -An -c | tr -d ' ')\" = '211PNG'"
          ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR})
# Rough walls with a servo, end to end (the wall physics: particles.DemWalls).
add_test(NAME app.dem_walls_command
  COMMAND sh -c "rm -rf dem-walls-short dem-walls-short.previous && \"$0\" dem \"$1\" > dem-walls-short.log && test $(grep -c '^[0-9]' dem-walls-short/timeseries.csv) -ge 5 && test -s dem-walls-short/snapshots.xdmf"
          $<TARGET_FILE:shearzone> ${CMAKE_CURRENT_SOURCE_DIR}/prm/dem_walls_short.prm)
# `bench dem` on a small box: both LAMMPS runs (1 process, and 2 MPI
# processes launched from the benchmark, itself an MPI singleton) give
# their figures; fails where `lmp` is missing.
add_test(NAME app.dem_bench_command
  COMMAND sh -c "\"$0\" bench dem --sizes 500 --steps 100 --repeat 1 > dem-bench-short.log && grep -qE '^particle-steps/s: shearzone [0-9.e+]+, LAMMPS [0-9.e+]+, ratio [0-9.]+$' dem-bench-short.log && grep -qE '^2-way speed-up: shearzone 2 threads [0-9.]+, LAMMPS 2 processes [0-9.]+$' dem-bench-short.log"
          $<TARGET_FILE:shearzone>)
set_tests_properties(app.dem_bench_command PROPERTIES PROCESSORS 2)

# `bench continuum --quick` on a nonlocal scene: every case runs (MUMPS and
# GMRES with the field-split AMG, one on two processes through mpirun) and
# is measured against the reference case.
add_test(NAME app.continuum_bench_nonlocal
  COMMAND sh -c "rm -rf bench-nonlocal && \"$0\" bench continuum \"$1\" --quick --output bench-nonlocal > bench-nonlocal.log && grep -q '^differences from the reference' bench-nonlocal.log && test $(grep -c ',ok$' bench-nonlocal/bench.csv) -eq 11"
          $<TARGET_FILE:shearzone> ${CMAKE_CURRENT_SOURCE_DIR}/prm/nonlocal_bench.prm)
set_tests_properties(app.continuum_bench_nonlocal PROPERTIES PROCESSORS 2)

# The bench's peers (FreeFem++ and Rheolef programs, continuum/bench/) and
# their measurement script, when both peers are installed.
find_program(FREEFEM_NW FreeFem++-nw)
if(FREEFEM_NW AND TARGET rheolef_peer)
  add_test(NAME continuum.peers_pipeline
    COMMAND ${CMAKE_SOURCE_DIR}/continuum/bench/test_peers.sh
            ${CMAKE_BINARY_DIR}/peers-test)
  set_tests_properties(continuum.peers_pipeline PROPERTIES
    ENVIRONMENT "ALG2=${CMAKE_BINARY_DIR}/bin/antiplane_alg2")
endif()

# validation: the campaign file, the interface fit, the profiles.
add_executable(test_validation support/mpi_main.cc validation/test_validation.cc)
target_link_libraries(test_validation shearzone_validation GTest::gtest)
target_compile_definitions(test_validation PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_validation)
shearzone_discover(test_validation validation)
# validation: `shearzone validate` on results/validation/tiny.prm end to
# end: bad campaign files, the campaign from nothing (run again: nothing
# repeated), its page in a headless browser (Debian's chromium; skipped
# where it is missing), and the campaign interrupted during a DEM run and
# started again (the same report.json as the uninterrupted one).
set(validation_work ${CMAKE_CURRENT_BINARY_DIR}/validation-campaign)
foreach(step bad-input full interruption)
  add_test(NAME validation.campaign_${step}
    COMMAND ${SHEARZONE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/test_campaign.py
            $<TARGET_FILE:shearzone> ${CMAKE_SOURCE_DIR} ${validation_work} ${step})
endforeach()
set_tests_properties(validation.campaign_full PROPERTIES
  FIXTURES_SETUP validation_tiny PROCESSORS 2)
set_tests_properties(validation.campaign_interruption PROPERTIES
  FIXTURES_REQUIRED validation_tiny)
add_test(NAME validation.page
  COMMAND ${SHEARZONE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/check_page.py
          ${validation_work}/full/report)
set_tests_properties(validation.page PROPERTIES
  FIXTURES_REQUIRED validation_tiny SKIP_RETURN_CODE 77)
