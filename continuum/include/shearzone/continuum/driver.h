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

#include <functional>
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

  /// The steps of a model's run that the cycle loop calls.
  struct CycleSteps
  {
    const dealii::ConditionalOStream &pcout;
    MPI_Comm comm;
    /// the initial mesh and the system on it
    std::function<void()> setup_initial_mesh;
    /// adapt the mesh for cycle k = 1, 2, ..., the solution carried over
    std::function<void(unsigned int)> refine_for_cycle;
    std::function<unsigned int()> n_active_cells;
    std::function<dealii::types::global_dof_index()> n_dofs;
    /// solve on the current mesh (the continuation where initial); the
    /// Newton iterations
    std::function<unsigned int(bool initial)> solve_on_current_mesh;
    /// fill the cycle's record (previous: the cycle before, or nullptr)
    std::function<void(CycleRecord &, const CycleRecord *previous)> measure_cycle;
  };

  /**
   * The cycle loop of either model: cycle 0 on the initial mesh, then
   * Adaptive cycles refinements, then more up to Maximum cycles while the
   * reported angles' uncertainty is above Target angle accuracy, each with
   * a line of progress and the time to go.
   */
  std::vector<CycleRecord> run_cycles(const CycleSteps &steps,
                                      const RefinementParameters &rp);

  /**
   * The full computation on @p solver, freshly constructed: the initial
   * mesh with the continuation over eps, then the adaptive cycles by
   * CycleSchedule, each measured (zone, refraction estimates, errors).
   * Prints the progress through the solver's pcout and, at verbosity 1 or
   * more, the timer summary. Returns one record per cycle, cycle 0 first.
   */
  std::vector<CycleRecord> run_cycles(AntiplaneSolver &solver);
} // namespace shearzone::continuum
