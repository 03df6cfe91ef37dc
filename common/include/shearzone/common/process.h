#pragma once
/**
 * @file process.h
 * Child processes without a shell, with their resource use: the plotting
 * scripts, the runs of `shearzone bench`, LAMMPS. The one way the project
 * starts a program: each argument reaches the child as it is, never
 * through a shell.
 */

#include <atomic>
#include <string>
#include <vector>

namespace shearzone
{
  /// How a child process ended and what it used.
  struct ProcessResult
  {
    /// exit status; -1 if it could not be started (127 when GNU time
    /// started it and the program was not found), 128 + n if killed by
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

  /// How a child's environment differs from the caller's.
  struct ProcessOptions
  {
    /// remove the variables whose names start with one of these (e.g.
    /// "OMPI_" and "PMIX_", which a program that is itself an MPI
    /// singleton must strip before it starts mpirun)
    std::vector<std::string> unset_prefixes;
    /// set these, "NAME=VALUE" (after the removal)
    std::vector<std::string> set;
    /// the child's current directory, if not empty (@p log stays relative
    /// to the caller's)
    std::string working_directory;
    /// append to the log instead of truncating it (a restarted run's log
    /// keeps the interrupted part)
    bool append_log = false;
    /// if set, the child runs in a process group of its own and, once
    /// *stop becomes true, the group receives SIGTERM (a terminal's Ctrl-C
    /// then reaches the caller only, which decides); the result is then
    /// the child's exit status after the signal
    const std::atomic<bool> *stop = nullptr;
  };

  /// run_process() with a changed environment.
  ProcessResult run_process(const std::vector<std::string> &argv,
                            const std::string &log,
                            const ProcessOptions &options);

  /**
   * The environment for an mpirun started by this program, itself an MPI
   * singleton: without its Open MPI and PMIx variables (a launcher that
   * sees them takes itself for a child of this job), with Open MPI's
   * permission to run as root (other users ignore it).
   */
  ProcessOptions mpi_launcher_options();
} // namespace shearzone
