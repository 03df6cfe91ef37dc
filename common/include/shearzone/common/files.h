#pragma once
/**
 * @file files.h
 * Files and directories written atomically, the installed data (plotting
 * scripts, the bench's peer inputs) found relative to the executable, and
 * the plotting scripts run on an output directory.
 */

#include <mpi.h>

#include <shearzone/common/errors.h>
#include <shearzone/common/log.h>

#include <memory>
#include <string>

namespace shearzone
{
  /**
   * The normalised output directory name; throws InputError (naming the
   * parameter @p entry, "Output/Directory" by default) for the current, a
   * parent or the root directory.
   */
  std::string output_directory_name(const std::string &directory,
                                    const std::string &entry =
                                      "Output/Directory");

  /**
   * An output directory written atomically: files go to DIR.partial, and
   * commit() renames it to DIR (an existing DIR is kept as DIR.previous).
   * A run that fails before commit() leaves no DIR that looks complete.
   * What the terminal shows from construction on (and before, see
   * log.h) is written to log.txt in it. Collective over @p comm; the file
   * system work is done on process 0.
   */
  class StagedDirectory
  {
  public:
    /**
     * @param directory the final directory
     * @param comm the processes that write into it
     * @param keep_partial keep an existing DIR.partial (a run that
     *        continues from a checkpoint in it) instead of starting empty
     */
    StagedDirectory(const std::string &directory, MPI_Comm comm,
                    bool keep_partial = false);
    ~StagedDirectory();
    /// Path of the staging directory (where files are written).
    const std::string &path() const { return staging; }
    /// Rename the staging directory to its final name.
    void commit();
    /// Remove the staging directory (refused input: nothing is left that
    /// could be taken for a run's output).
    void discard();

  private:
    std::string final_dir, staging;
    MPI_Comm comm;
    std::unique_ptr<LogFile> log;
  };

  /// Write @p text to @p file atomically and durably (write a temporary,
  /// fsync, rename); throws OutputError.
  void write_file_atomically(const std::string &file, const std::string &text);

  /// Make a rename or a new file in @p dir durable (fsync of the directory).
  void sync_directory(const std::string &dir);

  /**
   * The installed data directory, share/shearzone beside the executable's
   * bin/ (the build tree has the same layout): SHEARZONE_DATA_DIR
   * overrides it. Holds scripts/ and the bench's peer inputs.
   */
  std::string data_directory();

  /// The plotting script @p name (e.g. "plot_shear_rate.py") of
  /// data_directory()/scripts.
  std::string script_path(const std::string &name);

  /// The Python 3 interpreter of the plotting scripts: SHEARZONE_PYTHON,
  /// else the one found at configure time.
  std::string python_interpreter();

  /**
   * Run the plotting script @p name of scripts/ on an output directory
   * (Python 3 with matplotlib; SHEARZONE_PYTHON overrides the interpreter
   * found at configure time). Returns false, with a warning, if it fails.
   */
  bool draw_with_script(const std::string &name, const std::string &dir);
} // namespace shearzone
