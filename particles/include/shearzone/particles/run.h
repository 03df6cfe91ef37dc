#pragma once
/**
 * @file run.h
 * The command line of the particle code: `shearzone dem FILE.prm` and
 * `shearzone bench dem`.
 */

#include <string>

namespace shearzone::particles
{
  /**
   * `shearzone dem FILE.prm` (or `--help`): run a DEM scene and write its
   * output directory (parameters.prm, timeseries.csv, summary.json, HDF5
   * snapshots with snapshots.xdmf, optional lammps/). Returns the exit code:
   * 0 success, 2 bad input, 3 numerical failure, 4 output failure.
   */
  int dem_command(int argc, char **argv);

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
  int bench_command(int argc, char **argv);

  /// A duration for progress lines: "42 s", "3.5 min" or "2.1 h".
  std::string format_seconds(double seconds);

  /**
   * Run the scene of a parameter file or text to its end time, writing
   * the output directory; throws the errors of the engine, input and
   * output. Used by dem_command() and the tests.
   */
  void run_dem(const std::string &file_or_text, bool is_text = false);
} // namespace shearzone::particles
