#pragma once
/**
 * @file run.h
 * `shearzone run FILE.prm`: read and check the parameters, solve, measure,
 * compare with the exact reference and write the output directory.
 */

#include <deal.II/base/mpi.h>

#include <shearzone/continuum/solver.h>

#include <nlohmann/json.hpp>
#include <string>

namespace shearzone::continuum
{
  /// Exit codes of `shearzone run`.
  enum ExitCode : int
  {
    success = 0,
    bad_input = 2,
    numerical_failure = 3,
    output_failure = 4
  };

  /**
   * The summary of a finished run (the content of summary.json): measured
   * and exact angles, refraction points, dissipation, sizes and timings.
   */
  nlohmann::json make_summary(const AntiplaneSolver &solver,
                              const std::vector<CycleRecord> &cycles,
                              double wall_seconds);

  /**
   * Run the scene of a parameter file (or parameter text, if @p is_text) on
   * @p comm. Writes the output directory unless @p write_output is false.
   * Returns the summary; throws InputError or NumericalFailure.
   */
  nlohmann::json run_scene(const std::string &file_or_text,
                           MPI_Comm comm,
                           bool is_text = false,
                           bool write_output = true);

  /// The command-line entry: returns an ExitCode.
  int run_command(int argc, char **argv, MPI_Comm comm);

  /// The git revision the executable was built from.
  std::string revision();
} // namespace shearzone::continuum
