#ifndef SHEARZONE_PARTICLES_BALANCE_H
#define SHEARZONE_PARTICLES_BALANCE_H

/**
 * @file
 * The contiguous range of spheres each thread integrates, and whose list
 * rows and force sums it computes, moved between steps so that the threads
 * finish each phase of a step together.
 *
 * Equal ranges leave one thread waiting: the threads do not run at the same
 * speed, because the half list makes their work asymmetric (the rows of
 * thread 0 read the positions and velocities thread 1 wrote at both faces
 * of its slab, the force sums of thread 1 read the pair forces thread 0
 * wrote), and because the two cores of a virtual machine need not be
 * equally fast. The engine's results do not depend on the ranges: every
 * list entry and every sphere is computed by one thread in a fixed order,
 * so any ranges give the same bits; only the speed changes.
 */

#include <cstddef>
#include <utility>
#include <vector>

namespace shearzone::particles
{
  /**
   * Per-thread ranges [bounds[t], bounds[t+1]) of n spheres, updated from the
   * busy seconds each thread reports: every interval() steps each thread's
   * share moves halfway towards the share proportional to its measured
   * speed (spheres per busy second), but not below min_share() of an
   * equal share (before the shares are scaled to add up to n).
   */
  class ThreadBalance
  {
  public:
    /// Steps between two moves of the boundaries.
    static constexpr unsigned int interval() { return 32; }
    /// Smallest share of a thread, as a fraction of an equal share.
    static constexpr double min_share() { return 0.25; }

    /**
     * The T + 1 boundaries for @p n spheres on @p threads threads; equal
     * ranges (the first n % T threads one sphere more, as schedule(static))
     * when n, the thread count or the fixed shares changed.
     */
    const std::vector<std::size_t> &bounds(std::size_t n, int threads);

    /// Add @p seconds of work to thread @p t (called by thread t only).
    void add(int t, double seconds) { busy[t].seconds += seconds; }

    /// End of a step: move the boundaries every interval() steps.
    void end_step();

    /**
     * Fixed shares (normalised here), for tests: the ranges no longer adapt.
     * They are used when their number is the thread count; otherwise the
     * ranges stay equal. An empty vector restores the adaptive ranges.
     */
    void fix_shares(const std::vector<double> &shares);

    /// The boundaries @p busy_seconds ask for, from @p old (one step of the
    /// rule above; exposed for the tests).
    static std::vector<std::size_t>
    moved(const std::vector<std::size_t> &old,
          const std::vector<double> &busy_seconds);

  private:
    /// One thread's accumulator, on its own cache line.
    struct alignas(64) Busy
    {
      double seconds = 0.;
    };
    std::vector<std::size_t> b;
    std::vector<Busy> busy;
    std::vector<double> fixed;
    unsigned int steps = 0;
    bool fixed_changed = false;
  };
} // namespace shearzone::particles

#endif
