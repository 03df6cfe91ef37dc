#pragma once
/**
 * @file errors.h
 * The errors every command reports, and the exit codes they map to. A
 * command stops with one of these; the front-end prints the message and
 * returns the code (see command.h).
 */

#include <stdexcept>

namespace shearzone
{
  /**
   * Bad input: a malformed file, an unknown parameter, a value out of its
   * range, a bad command-line argument. The message names the parameter,
   * its value, the allowed range and the fix. Nothing has been computed or
   * written when it is thrown.
   */
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// An output could not be written (file system full, no permission).
  class OutputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * A computation failed numerically (Newton did not converge, a value
   * became NaN, the kinetic energy exploded): nothing is written as a
   * result.
   */
  class NumericalFailure : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Exit codes of every `shearzone` command.
  enum ExitCode : int
  {
    /// the command did what it was asked
    success = 0,
    /// an unexpected error (a bug or a failed library call): the message
    /// says what
    internal_error = 1,
    /// bad input: a parameter, a file or a command-line argument
    bad_input = 2,
    /// numerical failure: no result was written
    numerical_failure = 3,
    /// an output could not be written
    output_failure = 4,
    /// interrupted (signal or time limit): the same command continues
    /// from the checkpoints
    interrupted = 5
  };
} // namespace shearzone
