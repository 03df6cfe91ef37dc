#pragma once
/**
 * @file run.h
 * `shearzone run FILE.prm`: read and check the parameters, solve, measure,
 * compare with the exact reference and write the output directory.
 */

#include <deal.II/base/mpi.h>

#include <shearzone/common/command.h>
#include <shearzone/common/revision.h>
#include <shearzone/common/files.h>
#include <shearzone/continuum/field.h>
#include <shearzone/continuum/solver.h>

#include <nlohmann/json.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace shearzone::continuum
{
  /// Key of the differences from the exact reference in summary.json:
  /// "errors" for the quasi-static model, of which the reference is the
  /// exact limit, else "deviation_from_quasi_static_limit".
  std::string errors_key(bool quasi_static);

  /**
   * The summary of a finished run (the content of summary.json): measured
   * and exact angles, refraction points, dissipation, sizes and timings.
   */
  nlohmann::json make_summary(const AntiplaneSolver &solver,
                              const std::vector<CycleRecord> &cycles,
                              double wall_seconds);

  /// Writes further files into the staged output directory (first
  /// process only), given the directory and the summary.
  /**
   * The summary of a run from its parameters, disk, exact zero-width
   * reference and cycles (both models; the local solver's overload above
   * takes them from the solver).
   */
  nlohmann::json make_summary(const RunParameters &p,
                              const geometry::SplitCylinder &geometry,
                              const geometry::ExactPath &exact,
                              const std::vector<CycleRecord> &cycles,
                              double wall_seconds,
                              unsigned int processes);

  using ExtraOutput =
    std::function<void(const std::string &, const nlohmann::json &)>;

  /**
   * A run's output directory, staged and committed: @p fields (collective:
   * the fields, tables and grid a model writes into the staging
   * directory), then on the first process parameters.prm, revision.txt,
   * summary.json, the image and @p extra. Returns the directory, whose
   * log.txt takes what the terminal shows until it is destroyed.
   */
  std::unique_ptr<StagedDirectory>
  write_run_directory(const OutputParameters &out,
                      const dealii::ParameterHandler &prm,
                      MPI_Comm comm,
                      const nlohmann::json &summary,
                      const std::function<void(const std::string &)> &fields,
                      const ExtraOutput &extra,
                      const dealii::ConditionalOStream &pcout);

  /// grid.csv of @p u when Output/Sample grid points asks for it, with a
  /// line on the time it took (Verbosity >= 1).
  void write_grid_reporting(const ScalarField &u,
                            double wall_speed,
                            const OutputParameters &out,
                            const std::string &dir,
                            const dealii::ConditionalOStream &pcout);

  /// The closing lines of a run: the angles, the exact reference, the
  /// dissipation and the wall time.
  void print_result(const nlohmann::json &summary,
                    bool rate_dependent,
                    const dealii::ConditionalOStream &pcout);

  /**
   * A run of Rheology/Model = nonlocal (nonlocal_run.cc): the continuation
   * in the nonlocal amplitude on the initial mesh, the adaptive cycles,
   * the summary with the zone widths, and the output directory.
   */
  nlohmann::json run_nonlocal_scene(const RunParameters &params,
                                    const dealii::ParameterHandler &prm,
                                    MPI_Comm comm,
                                    bool write_output,
                                    const ExtraOutput &extra);

  /**
   * Run the scene of a parameter file (or parameter text, if @p is_text) on
   * @p comm, with the `--set` @p overrides applied after it. Writes the
   * output directory unless @p write_output is false, with @p extra adding
   * its files before the directory is committed. Returns the summary;
   * throws InputError, NumericalFailure or OutputError.
   */
  nlohmann::json run_scene(const std::string &file_or_text,
                           MPI_Comm comm,
                           bool is_text = false,
                           bool write_output = true,
                           const ExtraOutput &extra = {},
                           const std::vector<std::string> &overrides = {});

  /**
   * `shearzone study refinement FILE.prm`: the run of FILE.prm, with one
   * row per refinement cycle in refinement.csv (errors against the exact
   * reference and observed rates) and refinement.png. Returns an ExitCode.
   */
  int study_command(const ParameterFileInput &input, MPI_Comm comm);

  /**
   * The content of refinement.csv for a run's summary: one row per cycle
   * (sizes, time, angles, errors against the exact reference) with the
   * observed rates log(e_{k-1}/e_k) / log(h_{k-1}/h_k) in the finest cell
   * size h.
   */
  std::string refinement_table(const nlohmann::json &summary);

  /**
   * The content of refinement_rates.csv: for each error of
   * refinement_table(), the least-squares slope of log(error) against
   * log(h) over the last half of the cycles (at least three; cycles
   * whose error is zero or missing are left out), and the error on the
   * finest mesh. Where the cycle-to-cycle rates scatter (an error at a
   * small fraction of the cell size), this is the rate to read.
   */
  std::string fitted_rates(const nlohmann::json &summary);

  /**
   * The bench's estimate of the seconds left: the cases after the first
   * seconds.size() of @p families (one family name per case, in the order
   * they run) take, per family, the last case's time times the growth
   * from the family's case before (clamped to [1, 10]; 2 while a family
   * has one case), and the mean of the cases done for a family not yet
   * run. NaN before the first case.
   */
  double bench_time_to_go(const std::vector<std::string> &families,
                          const std::vector<double> &seconds);

  /// The options of `shearzone bench continuum`.
  struct BenchOptions
  {
    /// the scene; empty: the installed default scene
    std::string scene;
    /// the output directory
    std::string output = "output/bench-continuum";
    /// fewer cases (tests)
    bool quick = false;
    /// `--set` overrides of the scene
    std::vector<std::string> overrides;
  };

  /**
   * `shearzone bench continuum [SCENE.prm] [--output DIR] [--quick]`: runs
   * the scene with each of the solver's strategies (and the peers found on
   * this machine), one process at a time, and prints and writes (bench.csv,
   * bench.png) the errors against wall time, CPU time and peak memory.
   * Returns an ExitCode.
   */
  int bench_command(const BenchOptions &options, MPI_Comm comm);

  /// `shearzone run FILE.prm [--set ...]`: returns an ExitCode.
  int run_command(const ParameterFileInput &input, MPI_Comm comm);

  /// Every parameter of `run`, with its documentation and default (the
  /// text `shearzone run --help` ends with).
  std::string parameter_documentation();

  /// Run a parameter file with @p extra outputs; report errors on the
  /// first process, as `shearzone COMMAND`. Returns an ExitCode.
  int run_reporting_errors(const std::string &command,
                           const ParameterFileInput &input,
                           MPI_Comm comm,
                           const ExtraOutput &extra = {});
} // namespace shearzone::continuum
