#pragma once
/**
 * @file command.h
 * The command front-end shared by every sub-command: the options of a
 * command that reads a parameter file (the file and its `--set`
 * overrides), and the one place where an error becomes a message and an
 * exit code. The option parsing itself is CLI11's (app/shearzone.cc).
 */

#include <mpi.h>

#include <shearzone/common/errors.h>

#include <functional>
#include <string>
#include <vector>

namespace shearzone
{
  /// What a command that reads a parameter file is given.
  struct ParameterFileInput
  {
    /// the parameter file
    std::string file;
    /// `--set SECTION/ENTRY=VALUE` overrides, in the order given
    std::vector<std::string> overrides;
  };

  /**
   * Run @p body as `shearzone COMMAND` and return its exit code: an
   * InputError gives bad_input (2), a NumericalFailure numerical_failure
   * (3), an OutputError output_failure (4), any other exception
   * internal_error (1); the message is printed once, on process 0 of
   * @p comm, as "shearzone COMMAND: bad input: ...". An unexpected error
   * on several processes aborts them all (others may wait in a
   * collective call).
   */
  int report_errors(const std::string &command, MPI_Comm comm,
                    const std::function<int()> &body);
} // namespace shearzone
