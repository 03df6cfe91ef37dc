#ifndef SHEARZONE_PARTICLES_AFFINITY_H
#define SHEARZONE_PARTICLES_AFFINITY_H

/**
 * @file
 * Pinning the calling thread to one CPU, for `shearzone bench dem
 * --per-core`: the one-thread speed of each core on its own, so that a
 * 2-thread speed-up can be read against the cores it ran on (the cores of
 * a virtual machine need not be equally fast). Linux only; elsewhere no
 * CPU is listed and nothing is pinned.
 */

#include <stdexcept>
#include <string>
#include <vector>

#ifdef __linux__
#include <sched.h>
#endif

namespace shearzone::particles
{
  /// The CPUs the calling thread may run on, in increasing order.
  inline std::vector<int> allowed_cpus()
  {
    std::vector<int> cpus;
#ifdef __linux__
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof(set), &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set))
          cpus.push_back(c);
#endif
    return cpus;
  }

  /// The calling thread runs on CPU @p cpu only while this object lives;
  /// its former CPUs are restored on destruction.
  class PinnedToCpu
  {
  public:
    explicit PinnedToCpu(const int cpu)
    {
#ifdef __linux__
      if (sched_getaffinity(0, sizeof(old), &old) != 0)
        throw std::runtime_error("sched_getaffinity failed");
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(cpu, &set);
      if (sched_setaffinity(0, sizeof(set), &set) != 0)
        throw std::runtime_error("cannot pin the thread to CPU " +
                                 std::to_string(cpu));
#else
      (void)cpu;
#endif
    }
    ~PinnedToCpu()
    {
#ifdef __linux__
      sched_setaffinity(0, sizeof(old), &old);
#endif
    }
    PinnedToCpu(const PinnedToCpu &) = delete;
    PinnedToCpu &operator=(const PinnedToCpu &) = delete;

  private:
#ifdef __linux__
    cpu_set_t old;
#endif
  };
} // namespace shearzone::particles

#endif
