// Atomic files, staged output directories, installed data.
#include <shearzone/common/files.h>
#include <shearzone/common/process.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

namespace shearzone
{
  namespace fs = std::filesystem;

  namespace
  {
    int rank(MPI_Comm comm)
    {
      int r = 0;
      MPI_Comm_rank(comm, &r);
      return r;
    }

    /// @p text of process 0 on every process of @p comm.
    std::string broadcast(MPI_Comm comm, std::string text)
    {
      unsigned long n = text.size();
      MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, comm);
      text.resize(n);
      if (n > 0)
        MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, comm);
      return text;
    }
  } // namespace

  void sync_directory(const std::string &dir)
  {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd >= 0)
      {
        ::fsync(fd);
        ::close(fd);
      }
  }

  StagedDirectory::StagedDirectory(const std::string &directory,
                                   MPI_Comm comm,
                                   const bool keep_partial)
    : final_dir(output_directory_name(directory))
    , staging(final_dir + ".partial")
    , comm(comm)
  {
    std::string error;
    if (rank(comm) == 0)
      {
        std::error_code ec;
        if (!keep_partial)
          fs::remove_all(staging, ec);
        if (!ec)
          fs::create_directories(staging, ec);
        if (ec)
          error = "Cannot create the output directory '" + staging +
                  "': " + ec.message() + ". Fix: Output/Directory.";
        else
          log = std::make_unique<LogFile>(staging + "/log.txt", keep_partial);
      }
    error = broadcast(comm, error);
    if (!error.empty())
      throw OutputError(error);
  }

  StagedDirectory::~StagedDirectory() = default;

  void StagedDirectory::commit()
  {
    MPI_Barrier(comm);
    std::string error;
    if (rank(comm) == 0)
      {
        if (log)
          log->flush();
        std::error_code ec;
        const std::string previous = final_dir + ".previous";
        if (fs::exists(final_dir))
          {
            fs::remove_all(previous, ec);
            if (!ec)
              fs::rename(final_dir, previous, ec);
            if (ec)
              error = "Cannot keep the earlier '" + final_dir + "' as '" +
                      previous + "': " + ec.message();
          }
        if (error.empty())
          {
            // the log's open file follows the rename
            fs::rename(staging, final_dir, ec);
            if (ec)
              error = "Cannot rename '" + staging + "' to '" + final_dir +
                      "': " + ec.message();
            else
              sync_directory(fs::path(final_dir).parent_path().empty() ?
                               "." :
                               fs::path(final_dir).parent_path().string());
          }
      }
    error = broadcast(comm, error);
    if (!error.empty())
      throw OutputError(error);
  }

  void StagedDirectory::discard()
  {
    if (rank(comm) != 0)
      return;
    log.reset();
    std::error_code ec;
    fs::remove_all(staging, ec);
  }

  std::string output_directory_name(const std::string &directory,
                                    const std::string &entry)
  {
    std::string d = fs::path(directory).lexically_normal().string();
    while (d.size() > 1 && d.back() == '/')
      d.pop_back();
    const std::string last = fs::path(d).filename().string();
    if (d.empty() || d == "/" || last == "." || last == "..")
      {
        const auto slash = entry.rfind('/');
        const std::string name =
          slash == std::string::npos ? entry : entry.substr(slash + 1);
        const std::string section =
          slash == std::string::npos ? "" : entry.substr(0, slash);
        throw InputError(
          "Parameter '" + name + "'" +
          (section.empty() ? "" : " in subsection '" + section + "'") +
          " must name a directory of its own, not '" + directory +
          "' (which is the current, a parent or the root directory). Fix: "
          "set " + name + " = output/my-run.");
      }
    return d;
  }

  void write_file_atomically(const std::string &file, const std::string &text)
  {
    const std::string tmp = file + ".tmp";
    FILE *out = std::fopen(tmp.c_str(), "wb");
    bool ok = out != nullptr;
    if (ok)
      {
        ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
        ok = (std::fflush(out) == 0) && ok;
        ok = (::fsync(::fileno(out)) == 0) && ok;
        ok = (std::fclose(out) == 0) && ok;
      }
    std::error_code ec;
    if (ok)
      fs::rename(tmp, file, ec);
    if (!ok || ec)
      {
        fs::remove(tmp, ec);
        throw OutputError("Cannot write '" + file + "'");
      }
  }

  std::string data_directory()
  {
    if (const char *env = std::getenv("SHEARZONE_DATA_DIR"))
      return env;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec)
      return "share/shearzone";
    return (exe.parent_path().parent_path() / "share" / "shearzone").string();
  }

  std::string script_path(const std::string &name)
  {
    return data_directory() + "/scripts/" + name;
  }

  std::string python_interpreter()
  {
    const char *env = std::getenv("SHEARZONE_PYTHON");
    return env ? env : SHEARZONE_PYTHON;
  }

  bool draw_with_script(const std::string &name, const std::string &dir)
  {
    const std::string python = python_interpreter();
    const std::string script = script_path(name);
    const std::string log = dir + "/plot.log";
    if (!run_process({python, script, dir}, log).ok())
      {
        std::cerr << "warning: " << python << " " << script << " " << dir
                  << " failed (see " << log
                  << "); the picture is missing, the data are complete."
                  << std::endl;
        return false;
      }
    std::error_code ec;
    fs::remove(log, ec);
    return true;
  }
} // namespace shearzone
