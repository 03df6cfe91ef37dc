#pragma once
/**
 * @file driver.h
 * The run's cycle loop, apart from the numerics (the layout of deal.II's
 * step-40, whose run() calls the solver's steps): the initial mesh and
 * its continuation, then adaptive cycles of refinement, solve and
 * measurement, until the stopping rule ends them, with a progress line per
 * cycle. The numerical steps are AntiplaneSolver's (setup_initial_mesh,
 * refine_for_cycle, solve_on_current_mesh, measure_cycle).
 */

#include <shearzone/continuum/parameters.h>
#include <shearzone/continuum/solver.h>
#include <shearzone/continuum/zone.h>

#include <vector>

namespace shearzone::continuum
{
  /**
   * How many adaptive cycles a run does (continuum/README.md, 'How many
   * cycles'): Adaptive cycles always; with a Target angle accuracy above
   * zero, more, up to Maximum cycles, while the estimated uncertainty of
   * the reported angles is above the target.
   */
  class CycleSchedule
  {
  public:
    explicit CycleSchedule(const RefinementParameters &rp);

    /// the cycles always done (cycle 0, the initial mesh, not counted)
    unsigned int adaptive_cycles() const { return adaptive; }
    /// the last cycle the run may reach
    unsigned int maximum_cycle() const { return maximum; }
    /// the target of the angle uncertainty (radians); 0 for none
    double target() const { return target_rad; }

    /**
     * Whether the cycle recorded in @p rec ends the run: the last cycle
     * allowed, or, after the adaptive cycles, the target met or no angles
     * to estimate (the zone does not cross the interface).
     */
    bool is_last(const CycleRecord &rec) const;

    /// The cycles still expected after @p cycle (the remaining ones up to
    /// Adaptive cycles, at least one unless @p last), for the time estimate.
    unsigned int cycles_to_go(unsigned int cycle, bool last) const;

    /// Whether @p final_cycle, the run's last, ended above the target with
    /// angles to report (the run then warns).
    bool missed_target(const CycleRecord &final_cycle) const;

  private:
    unsigned int adaptive, maximum;
    double target_rad;
  };

  /**
   * The full computation on @p solver, freshly constructed: the initial
   * mesh with the continuation over eps, then the adaptive cycles by
   * CycleSchedule, each measured (zone, refraction estimates, errors).
   * Prints the progress through the solver's pcout and, at verbosity 1 or
   * more, the timer summary. Returns one record per cycle, cycle 0 first.
   */
  std::vector<CycleRecord> run_cycles(AntiplaneSolver &solver);
} // namespace shearzone::continuum
