// shearzone: one executable with sub-commands.
#include <deal.II/base/mpi.h>

#include <shearzone/calibration/campaign.h>
#include <shearzone/continuum/run.h>
#include <shearzone/particles/run.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

namespace
{
  void usage()
  {
    std::cout
      << "shearzone " << shearzone::continuum::revision() << "\n"
      << "usage: shearzone COMMAND [ARGS]\n\n"
      << "commands:\n"
      << "  run FILE.prm    continuum solve of a split-cylinder scene\n"
      << "  run --help      every parameter of `run`, with documentation\n"
      << "  study refinement FILE.prm\n"
      << "                  refinement study: errors and observed rates per\n"
      << "                  refinement cycle (refinement.csv, .png)\n"
      << "  bench continuum [SCENE.prm] [--output DIR] [--quick]\n"
      << "                  error against run time and peak memory of the\n"
      << "                  solver's strategies and the peers (bench.csv, .png)\n"
      << "  dem FILE.prm    particle (DEM) run of a scene\n"
      << "  dem --help      every parameter of `dem`, with documentation\n"
      << "  bench dem [--sizes N1,N2] [--steps S]\n"
      << "                  DEM speed in particle-steps/s, against LAMMPS\n"
      << "  calibrate FILE.prm [--report] [--time-limit S]\n"
      << "                  plane-shear calibration campaign: mu_eff(mu) and\n"
      << "                  the mu(I) laws (points.csv, mu_eff.csv, plots)\n"
      << "  calibrate --help\n"
      << "                  every parameter of `calibrate`, with documentation\n"
      << "  version         the git revision of this build\n";
  }

  /**
   * A run started without mpirun is a single process: Open MPI's default
   * point-to-point layer would still initialise UCX and its network
   * transports, measured at about 0.25 s of the start-up, and MPI_Init
   * would start a supporting daemon (orted) that only MPI_Comm_spawn
   * needs, measured at about 0.4 s (`shearzone version`: 0.90-0.94 s wall
   * with it, 0.48-0.53 s without). Choose the plain ob1 layer and an
   * isolated singleton then, unless the user set them.
   */
  void configure_singleton_mpi()
  {
    for (const char *launched : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
      if (std::getenv(launched))
        return;
    setenv("OMPI_MCA_pml", "ob1", 0);
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
  }
} // namespace

int main(int argc, char **argv)
{
  configure_singleton_mpi();
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))
    {
      if (root)
        usage();
      return argc < 2 ? 2 : 0;
    }
  const std::string command = argv[1];
  try
    {
      if (command == "run")
        return shearzone::continuum::run_command(argc - 2, argv + 2,
                                                 MPI_COMM_WORLD);
      if (command == "study")
        return shearzone::continuum::study_command(argc - 2, argv + 2,
                                                   MPI_COMM_WORLD);
      if (command == "dem")
        return shearzone::particles::dem_command(argc - 2, argv + 2);
      if (command == "calibrate")
        return shearzone::calibration::calibrate_command(argc - 2, argv + 2);
      if (command == "bench" && argc > 2 && !std::strcmp(argv[2], "dem"))
        return shearzone::particles::bench_command(argc - 3, argv + 3);
      if (command == "bench")
        return shearzone::continuum::bench_command(argc - 2, argv + 2,
                                                   MPI_COMM_WORLD);
      if (command == "version")
        {
          if (root)
            std::cout << shearzone::continuum::revision() << std::endl;
          return 0;
        }
      if (root)
        {
          std::cerr << "shearzone: unknown command '" << command << "'\n";
          usage();
        }
      return 2;
    }
  catch (const std::exception &e)
    {
      std::cerr << "shearzone " << command << ": error: " << e.what()
                << std::endl;
      // Other processes may be waiting in a collective call.
      if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
        MPI_Abort(MPI_COMM_WORLD, 1);
      return 1;
    }
}
