#pragma once
/**
 * @file run.h
 * The command line of the particle code: `shearzone dem FILE.prm` and
 * `shearzone bench dem`.
 */

#include <shearzone/common/command.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace shearzone::particles
{
  /**
   * `shearzone dem FILE.prm [--set ...]`: run a DEM scene and write its
   * output directory (parameters.prm, timeseries.csv, summary.json, HDF5
   * snapshots with snapshots.xdmf, log.txt, optional lammps/). Returns the
   * exit code: 0 success, 2 bad input, 3 numerical failure, 4 output
   * failure.
   */
  int dem_command(const ParameterFileInput &input);

  /**
   * `shearzone dem --import-lammps DIR [--set ...]`: the analysis of a
   * split-cylinder LAMMPS deck that ran (import_lammps_cylinder()); the
   * exit codes of dem_command().
   */
  int dem_import_command(const std::string &deck_dir,
                         const std::vector<std::string> &overrides);

  /// Every parameter of `dem`, with its documentation and default (the
  /// text `shearzone dem --help` ends with).
  std::string parameter_documentation();

  /// The options of `shearzone bench dem`.
  struct BenchDemOptions
  {
    /// sphere counts
    std::vector<std::size_t> sizes{4000, 32000};
    /// timed steps per run
    std::uint64_t steps = 2000;
    /// rounds
    unsigned int repeat = 3;
    /// the LAMMPS executable (empty: the one found at configure time)
    std::string lammps;
    /// keep the LAMMPS inputs in this directory (empty: a temporary one)
    std::string keep;
    /// time one thread only
    bool one_thread = false;
    /// also time one thread pinned to each of the first two CPUs
    bool per_core = false;
    /// the pair kernel: automatic, generic, avx2 or avx512
    std::string pair_kernel = "automatic";
  };

  /**
   * `shearzone bench dem [--sizes N1,N2,...] [--steps S] [--repeat R]
   * [--lammps PATH] [--keep DIR] [--one-thread] [--per-core]`: a dense
   * sheared polydisperse box (volume fraction 0.6, mu = 0.5, linear
   * contacts with history, Lees-Edwards shear) at each size, timed on one
   * and two threads, and the same exported system in LAMMPS when found, in
   * R rounds one after the other (best of each reported, for a shared
   * machine); prints `particle-steps/s: shearzone X, LAMMPS Y, ratio X/Y`
   * per size, the 2-thread speed-up and the memory per particle. With
   * --per-core each round also times one thread pinned to each of the
   * first two CPUs, and the 2-thread rate is given as a fraction of their
   * sum and as a speed-up over each (the cores of a virtual machine need
   * not be equally fast, and the unpinned 1-thread run may land on
   * either).
   */
  int bench_command(const BenchDemOptions &options);

  /// A duration for progress lines: "42 s", "3.5 min" or "2.1 h".
  std::string format_seconds(double seconds);

  /**
   * Run the scene of a parameter file or text to its end time, writing
   * the output directory; throws the errors of the engine, input and
   * output. Used by dem_command() and the tests.
   */
  void run_dem(const std::string &file_or_text, bool is_text = false,
               const std::vector<std::string> &overrides = {});

  struct DemParameters;

  /**
   * The driver of the box scenes (`Box/Walls = none` or `rough y`): run
   * @p prm to its end time, writing the output directory (parameters.prm
   * = @p complete, timeseries.csv, snapshots, summary.json); checkpoints
   * and restarts as the parameters say.
   */
  void run_box(const DemParameters &prm, const std::string &complete);
} // namespace shearzone::particles
