find_package(GTest REQUIRED)
find_program(MPIEXEC_EXECUTABLE NAMES mpirun mpiexec)

add_executable(test_geometry test_geometry.cc)
target_link_libraries(test_geometry shearzone_geometry GTest::gtest_main)
add_test(NAME unit.geometry COMMAND test_geometry)

add_executable(shearzone_tests test_main.cc test_mesh.cc test_newton.cc
  test_scene.cc)
target_link_libraries(shearzone_tests shearzone_continuum GTest::gtest)
target_compile_definitions(shearzone_tests PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(shearzone_tests)

add_test(NAME unit.mesh COMMAND shearzone_tests --gtest_filter=Scenes/MeshForScene.*)
add_test(NAME unit.newton_jacobian COMMAND shearzone_tests --gtest_filter=Newton.Jacobian*:Newton.DirectAssembly*:Newton.SerialMatrix*)
add_test(NAME unit.newton_variants COMMAND shearzone_tests --gtest_filter=Newton.PrimalAndPrimalDual*)
add_test(NAME unit.newton_dual_transfer COMMAND shearzone_tests --gtest_filter=Newton.DualVariableCarried*)
add_test(NAME verification.manufactured_solution
  COMMAND shearzone_tests --gtest_filter=Degrees/ManufacturedRates.*)
add_test(NAME regression.default_scene COMMAND shearzone_tests --gtest_filter=Regression.*)
add_test(NAME regression.refinement_study COMMAND shearzone_tests --gtest_filter=Study.*)
add_test(NAME unit.bench_time_to_go COMMAND shearzone_tests --gtest_filter=Bench.*)
add_test(NAME unit.scene_files COMMAND shearzone_tests --gtest_filter=SceneFiles.*)
add_test(NAME unit.refraction_estimate COMMAND shearzone_tests --gtest_filter=RefractionEstimate.*)
# The command line end to end: a study writes one row per cycle.
add_test(NAME regression.study_command
  COMMAND sh -c "rm -rf study-short study-short.previous && \"$0\" study refinement \"$1\" > study-short.log && test $(grep -c '^[0-9]' study-short/refinement.csv) -eq 3 && test -s study-short/refinement.png"
          $<TARGET_FILE:shearzone> ${CMAKE_CURRENT_SOURCE_DIR}/prm/study_short.prm)
add_test(NAME input.bad_parameters COMMAND shearzone_tests --gtest_filter=Cases/BadInput.*)
add_test(NAME regression.stress_cases COMMAND shearzone_tests --gtest_filter=Stress.*)
add_test(NAME input.newton_failure COMMAND shearzone_tests --gtest_filter=Failure.*)
add_test(NAME mpi.two_processes
  COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np 2
          $<TARGET_FILE:shearzone_tests> --gtest_filter=Mpi.*)
# The command line: a missing file is bad input (exit code 2).
add_test(NAME input.cli_missing_file
  COMMAND sh -c "\"$0\" run no-such-file.prm; test $? -eq 2"
          $<TARGET_FILE:shearzone>)
set_tests_properties(mpi.two_processes PROPERTIES PROCESSORS 2)

# The bench's peers (FreeFem++ and Rheolef programs, continuum/bench/) and
# their measurement script, when both peers are installed.
find_program(FREEFEM_NW FreeFem++-nw)
if(FREEFEM_NW AND TARGET rheolef_peer)
  add_test(NAME peers.pipeline
    COMMAND ${CMAKE_SOURCE_DIR}/continuum/bench/test_peers.sh
            ${CMAKE_BINARY_DIR}/peers-test)
  set_tests_properties(peers.pipeline PROPERTIES
    ENVIRONMENT "ALG2=${CMAKE_BINARY_DIR}/bin/antiplane_alg2")
endif()

# The DEM engine (issue 4).
add_executable(test_dem particles/test_physics.cc particles/test_engine.cc
  particles/test_coarse_grain.cc)
target_link_libraries(test_dem shearzone_dem_core GTest::gtest_main)
add_test(NAME verification.dem_collision_linear
  COMMAND test_dem --gtest_filter=Collision.Linear*)
add_test(NAME verification.dem_collision_hertz
  COMMAND test_dem --gtest_filter=Collision.Hertz*)
add_test(NAME verification.dem_coulomb_sliding
  COMMAND test_dem --gtest_filter=Sliding.*)
add_test(NAME verification.dem_energy_conservation
  COMMAND test_dem --gtest_filter=Conservation.Energy*)
add_test(NAME verification.dem_momentum_conservation
  COMMAND test_dem --gtest_filter=Conservation.Momentum*)
add_test(NAME unit.dem_neighbour_list COMMAND test_dem --gtest_filter=Neighbours.*)
add_test(NAME unit.dem_lees_edwards COMMAND test_dem --gtest_filter=LeesEdwards.*)
add_test(NAME unit.dem_stress COMMAND test_dem --gtest_filter=Stress.*)
add_test(NAME unit.dem_coarse_graining COMMAND test_dem --gtest_filter=CoarseGrain.*)
add_test(NAME unit.dem_thread_balance COMMAND test_dem --gtest_filter=ThreadBalance.*:Affinity.*)
add_test(NAME verification.dem_zone_measurement
  COMMAND test_dem --gtest_filter=ZoneMeasurement.*)
add_test(NAME regression.dem_reproducibility
  COMMAND test_dem --gtest_filter=Reproducibility.*)
set_tests_properties(regression.dem_reproducibility PROPERTIES PROCESSORS 2)

# Cross-check against LAMMPS, when `lmp` (Debian package lammps) is found.
if(SHEARZONE_LAMMPS)
  add_executable(test_dem_lammps particles/test_lammps.cc)
  target_link_libraries(test_dem_lammps shearzone_particles GTest::gtest_main)
  target_compile_definitions(test_dem_lammps PRIVATE
    SHEARZONE_LAMMPS="${SHEARZONE_LAMMPS}")
  deal_ii_setup_target(test_dem_lammps)
  add_test(NAME verification.dem_lammps_cross_check
    COMMAND test_dem_lammps --gtest_filter=Lammps.*)
  # `bench dem` end to end on a small box: both LAMMPS runs (1 process, and
  # 2 MPI processes launched from the benchmark, itself an MPI singleton)
  # give their figures.
  add_test(NAME regression.dem_bench_command
    COMMAND sh -c "\"$0\" bench dem --sizes 500 --steps 100 --repeat 1 > dem-bench-short.log && grep -qE '^particle-steps/s: shearzone [0-9.e+]+, LAMMPS [0-9.e+]+, ratio [0-9.]+$' dem-bench-short.log && grep -qE '^2-way speed-up: shearzone 2 threads [0-9.]+, LAMMPS 2 processes [0-9.]+$' dem-bench-short.log"
            $<TARGET_FILE:shearzone>)
  set_tests_properties(regression.dem_bench_command PROPERTIES PROCESSORS 2)
endif()

# Bad input, failure paths and the restart of `shearzone dem`.
add_executable(test_dem_input test_main.cc particles/test_input.cc)
target_link_libraries(test_dem_input shearzone_particles GTest::gtest)
target_compile_definitions(test_dem_input PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_dem_input)
add_test(NAME input.dem_bad_parameters
  COMMAND test_dem_input --gtest_filter=DemInput.*)
add_test(NAME regression.dem_checkpoint_restart
  COMMAND test_dem_input --gtest_filter=DemCheckpoint.*)
add_test(NAME unit.dem_walls_servo COMMAND test_dem_input --gtest_filter=DemWalls.*)
# The command line: a DEM scene end to end, and a missing file (exit 2).
add_test(NAME regression.dem_command
  COMMAND sh -c "rm -rf dem-short dem-short.previous && \"$0\" dem \"$1\" > dem-short.log && test $(grep -c '^[0-9]' dem-short/timeseries.csv) -ge 3 && test -s dem-short/snapshots.xdmf"
          $<TARGET_FILE:shearzone> ${CMAKE_CURRENT_SOURCE_DIR}/prm/dem_short.prm)
add_test(NAME input.dem_cli_missing_file
  COMMAND sh -c "\"$0\" dem no-such-file.prm; test $? -eq 2"
          $<TARGET_FILE:shearzone>)
# Rough walls with a servo, end to end (the wall physics: unit.dem_walls_servo).
add_test(NAME regression.dem_walls_command
  COMMAND sh -c "rm -rf dem-walls-short dem-walls-short.previous && \"$0\" dem \"$1\" > dem-walls-short.log && test $(grep -c '^[0-9]' dem-walls-short/timeseries.csv) -ge 5 && test -s dem-walls-short/snapshots.xdmf"
          $<TARGET_FILE:shearzone> ${CMAKE_CURRENT_SOURCE_DIR}/prm/dem_walls_short.prm)

# The calibration (issue 5): statistics and fits against known answers, a
# tiny plane-shear run, the resume of an interrupted campaign.
add_executable(test_calibration_core calibration/test_statistics.cc)
target_link_libraries(test_calibration_core shearzone_calibration_core
  GTest::gtest_main)
add_test(NAME unit.calibration_blocking
  COMMAND test_calibration_core --gtest_filter=Blocking.*:Autocorrelation.*:Mser.*:Drift.*)
add_test(NAME verification.calibration_fit
  COMMAND test_calibration_core --gtest_filter=Fit.*)
add_executable(test_calibration calibration/test_campaign.cc)
target_link_libraries(test_calibration shearzone_calibration GTest::gtest)
deal_ii_setup_target(test_calibration)
add_test(NAME regression.calibration_plane_shear
  COMMAND test_calibration --gtest_filter=PlaneShear.*)
add_test(NAME regression.calibration_resume
  COMMAND test_calibration --gtest_filter=Campaign.Resume*:Campaign.Mismatched*)
add_test(NAME input.calibration_bad_parameters
  COMMAND test_calibration --gtest_filter=Campaign.BadInput)
add_test(NAME input.calibration_table
  COMMAND test_calibration --gtest_filter=Table.*)

# The split cylinder (issue 6).
add_executable(test_dem_cylinder particles/test_cylinder.cc)
target_link_libraries(test_dem_cylinder shearzone_particles GTest::gtest)
target_compile_definitions(test_dem_cylinder PRIVATE
  SHEARZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(test_dem_cylinder)
add_test(NAME regression.dem_split_cylinder
  COMMAND test_dem_cylinder --gtest_filter=SplitCylinder.Tiny*)
add_test(NAME input.dem_split_cylinder
  COMMAND test_dem_cylinder --gtest_filter=SplitCylinder.BadInput)

# Every GoogleTest test above is run by some entry (a test that no filter
# names would never run in CI).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(gtest_binaries shearzone_tests test_geometry test_dem test_dem_input
  test_calibration_core test_calibration test_dem_cylinder)
if(TARGET test_dem_lammps)
  list(APPEND gtest_binaries test_dem_lammps)
endif()
set(gtest_files)
foreach(t ${gtest_binaries})
  list(APPEND gtest_files $<TARGET_FILE:${t}>)
endforeach()
add_test(NAME meta.every_gtest_registered
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_registered.py
          ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt ${gtest_files})
