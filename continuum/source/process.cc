// Child processes with their resource use (wait4).
#include <shearzone/continuum/process.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>

extern char **environ;

namespace shearzone::continuum
{
  ProcessResult run_process(const std::vector<std::string> &argv_in,
                            const std::string &log)
  {
    ProcessResult result;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<std::string> args = argv_in;
    std::vector<char *> argv;
    for (std::string &a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);

    const auto start = std::chrono::steady_clock::now();
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(),
                                environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0)
      return result;
    int status = 0;
    struct rusage usage = {};
    pid_t waited = -1;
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
    return result;
  }
} // namespace shearzone::continuum
