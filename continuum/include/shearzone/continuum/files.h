#pragma once
/**
 * @file files.h
 * Files and directories written atomically, and plotting scripts run on
 * them. No deal.II objects: used by the solver's output and by the
 * benchmark driver alike.
 */

#include <mpi.h>

#include <stdexcept>
#include <string>

namespace shearzone::continuum
{
  /// The output could not be written (file system full, no permission).
  class OutputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * The normalised output directory name; throws InputError for the
   * current, a parent or the root directory.
   */
  std::string output_directory_name(const std::string &directory);

  /**
   * An output directory written atomically: files go to DIR.partial, and
   * commit() renames it to DIR (an existing DIR is kept as DIR.previous).
   * A run that fails before commit() leaves no DIR that looks complete.
   * Collective over @p comm; the file system work is done on process 0.
   */
  class StagedDirectory
  {
  public:
    StagedDirectory(const std::string &directory, MPI_Comm comm);
    /// Path of the staging directory (where files are written).
    const std::string &path() const { return staging; }
    /// Rename the staging directory to its final name.
    void commit();

  private:
    std::string final_dir, staging;
    MPI_Comm comm;
  };

  /// Write @p text to @p file atomically and durably (write a temporary,
  /// fsync, rename); throws OutputError.
  void write_file_atomically(const std::string &file, const std::string &text);

  /**
   * Run a plotting script of scripts/ on an output directory (Python 3
   * with matplotlib; SHEARZONE_PYTHON overrides the interpreter found at
   * configure time). Returns false, with a warning, if it fails.
   */
  bool draw_with_script(const std::string &script, const std::string &dir);
} // namespace shearzone::continuum
