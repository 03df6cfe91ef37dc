#pragma once
/**
 * @file process.h
 * Child processes without a shell, with their resource use: the plotting
 * scripts and the runs of `shearzone bench`.
 */

#include <string>
#include <vector>

namespace shearzone::continuum
{
  /// How a child process ended and what it used.
  struct ProcessResult
  {
    /// exit status; -1 if it could not be started, 128 + n if killed by
    /// signal n
    int exit_code = -1;
    /// wall time from start to exit (s)
    double wall_seconds = 0.;
    /// user plus system CPU time of the child (s)
    double cpu_seconds = 0.;
    /// peak resident memory of the child (MiB), measured by GNU time
    /// (/usr/bin/time) when it is installed, else from wait4 (then at
    /// least the caller's resident size)
    double peak_memory_mib = 0.;
    /// true if the process ran and exited with status 0
    bool ok() const { return exit_code == 0; }
  };

  /**
   * Run @p argv (argv[0] searched in PATH) with stdout and stderr sent to
   * the file @p log (created or truncated), wait for it and return its
   * exit status, wall time, CPU time and peak memory (from wait4). No shell
   * is involved: each element reaches the child as one argument.
   */
  ProcessResult run_process(const std::vector<std::string> &argv,
                            const std::string &log);
} // namespace shearzone::continuum
