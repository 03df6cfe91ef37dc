// Child processes with their resource use (wait4).
#include <shearzone/common/process.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <unistd.h>

#include <csignal>
#include <cerrno>
#include <chrono>
#include <thread>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

extern char **environ;

namespace shearzone
{
  namespace
  {
    /// GNU time, if installed: it forks its child from a small process, so
    /// that the child's peak memory is its own. A child spawned directly
    /// from a large process inherits that process's resident size as its
    /// high-water mark (the exec records the shared address space's).
    const char *const gnu_time = "/usr/bin/time";
  } // namespace

  ProcessResult run_process(const std::vector<std::string> &argv_in,
                            const std::string &log)
  {
    return run_process(argv_in, log, ProcessOptions());
  }

  ProcessResult run_process(const std::vector<std::string> &argv_in,
                            const std::string &log_in,
                            const ProcessOptions &options)
  {
    const std::string &working_directory = options.working_directory;
    // the log and GNU time's file are opened by the child after it changed
    // directory: make them absolute first
    std::string log = log_in;
    if (!working_directory.empty() && !log.empty() && log[0] != '/')
      {
        char cwd[4096];
        if (::getcwd(cwd, sizeof cwd))
          log = std::string(cwd) + "/" + log;
      }
    ProcessResult result;
    const bool with_time = access(gnu_time, X_OK) == 0;
    const std::string memory_file = log + ".maxrss";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(),
                                     O_WRONLY | O_CREAT |
                                       (options.append_log ? O_APPEND :
                                                             O_TRUNC),
                                     0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<std::string> args;
    if (with_time)
      args = {gnu_time, "-f", "%M", "-o", memory_file, "--"};
    args.insert(args.end(), argv_in.begin(), argv_in.end());
    std::vector<char *> argv;
    for (std::string &a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);

    std::vector<std::string> env_text;
    for (char **e = environ; *e; ++e)
      {
        const std::string v = *e;
        bool keep = true;
        for (const std::string &p : options.unset_prefixes)
          keep = keep && v.compare(0, p.size(), p) != 0;
        const std::string name = v.substr(0, v.find('='));
        for (const std::string &o : options.set)
          keep = keep && o.substr(0, o.find('=')) != name;
        if (keep)
          env_text.push_back(v);
      }
    env_text.insert(env_text.end(), options.set.begin(), options.set.end());
    std::vector<char *> envp;
    for (std::string &v : env_text)
      envp.push_back(v.data());
    envp.push_back(nullptr);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 29)
    if (!working_directory.empty())
      posix_spawn_file_actions_addchdir_np(&actions,
                                           working_directory.c_str());
#else
    if (!working_directory.empty())
      return result;
#endif

    const auto start = std::chrono::steady_clock::now();
    pid_t pid = 0;
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    if (options.stop)
      {
        // a group of its own: GNU time and the program receive the stop
        // together, and a terminal's SIGINT reaches only the caller
        posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
        posix_spawnattr_setpgroup(&attributes, 0);
      }
    const int rc = posix_spawnp(&pid, argv[0], &actions, &attributes,
                                argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
    if (rc != 0)
      return result;
    int status = 0;
    struct rusage usage = {};
    pid_t waited = -1;
    if (options.stop)
      {
        bool signalled = false;
        while (true)
          {
            waited = wait4(pid, &status, WNOHANG, &usage);
            if (waited == pid || (waited < 0 && errno != EINTR))
              break;
            if (!signalled && options.stop->load())
              {
                ::kill(-pid, SIGTERM);
                signalled = true;
              }
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
          }
      }
    else
      do
        waited = wait4(pid, &status, 0, &usage);
      while (waited < 0 && errno == EINTR);
    result.wall_seconds = std::chrono::duration<double>(
                            std::chrono::steady_clock::now() - start)
                            .count();
    if (waited != pid)
      return result;
    result.cpu_seconds = usage.ru_utime.tv_sec + 1e-6 * usage.ru_utime.tv_usec +
                         usage.ru_stime.tv_sec + 1e-6 * usage.ru_stime.tv_usec;
    result.peak_memory_mib = usage.ru_maxrss / 1024.; // ru_maxrss in KiB
    if (WIFEXITED(status))
      result.exit_code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
      result.exit_code = 128 + WTERMSIG(status);
    if (with_time)
      {
        // the last line is %M (KiB); earlier ones report a failed child
        std::ifstream in(memory_file);
        std::string line, last;
        while (std::getline(in, line))
          if (!line.empty())
            last = line;
        char *end = nullptr;
        const double kib = std::strtod(last.c_str(), &end);
        result.peak_memory_mib =
          end != last.c_str() ? kib / 1024. : std::nan("");
        std::remove(memory_file.c_str());
      }
    return result;
  }

  ProcessOptions mpi_launcher_options()
  {
    ProcessOptions options;
    options.unset_prefixes = {"OMPI_", "PMIX_", "ORTE_", "OPAL_", "PRTE_"};
    options.set = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"};
    return options;
  }
} // namespace shearzone
