// The cycle loop of a run: the stopping rule and the progress display
// around the solver's numerical steps.
#include <deal.II/base/timer.h>

#include <shearzone/continuum/driver.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <string>

namespace shearzone::continuum
{
  using namespace dealii;

  CycleSchedule::CycleSchedule(const RefinementParameters &rp)
    : adaptive(rp.adaptive_cycles)
    // With a target, cycles beyond Adaptive cycles are added while the
    // estimated angle uncertainty is above it.
    , target_rad(rp.target_angle_accuracy * M_PI / 180.)
  {
    maximum = target_rad > 0. ? std::max(rp.maximum_cycles, adaptive) :
                                adaptive;
  }

  bool CycleSchedule::is_last(const CycleRecord &rec) const
  {
    bool last = rec.cycle == maximum;
    if (!last && rec.cycle >= adaptive)
      // stop when the target is met, or where the zone does not cross
      // the interface (no angles to estimate); go on where it crosses
      // but the estimate needs another cycle
      last = !rec.reported || rec.angle_uncertainty <= target_rad;
    return last;
  }

  unsigned int CycleSchedule::cycles_to_go(const unsigned int cycle,
                                           const bool last) const
  {
    return last ? 0 : std::max(adaptive, cycle + 1) - cycle;
  }

  bool CycleSchedule::missed_target(const CycleRecord &final_cycle) const
  {
    return target_rad > 0. && final_cycle.reported &&
           !(final_cycle.angle_uncertainty <= target_rad);
  }

  namespace
  {
    /// "cycle k/N (up to M): cells, dofs", before the cycle's solve.
    void print_cycle_start(const ConditionalOStream &out,
                           const CycleSchedule &schedule,
                           const unsigned int cycle,
                           const unsigned int cells,
                           const types::global_dof_index dofs)
    {
      out << "cycle " << cycle << "/" << schedule.adaptive_cycles()
          << (schedule.maximum_cycle() > schedule.adaptive_cycles() ?
                " (up to " + std::to_string(schedule.maximum_cycle()) + ")" :
                std::string())
          << ": " << cells << " cells, " << dofs << " dofs" << std::endl;
    }

    /// The cycle's reported angles with their uncertainty, the finest cell,
    /// the time so far and the estimated time to go.
    void print_cycle_done(const ConditionalOStream &out,
                          const CycleRecord &rec,
                          const double elapsed,
                          const double eta)
    {
      out << "  cycle " << rec.cycle << " done: ";
      if (rec.reported)
        out << "phi1 = " << std::fixed << std::setprecision(3)
            << rec.reported->phi1 * 180 / M_PI
            << " deg, phi2 = " << rec.reported->phi2 * 180 / M_PI << " deg";
      else
        out << "zone does not cross the interface";
      if (std::isfinite(rec.angle_uncertainty))
        out << " (+- " << std::fixed << std::setprecision(3)
            << rec.angle_uncertainty * 180 / M_PI << ")";
      out << ", h_min = " << std::scientific << std::setprecision(2)
          << rec.min_cell_size << ", elapsed " << std::fixed
          << std::setprecision(1) << elapsed << " s, about " << eta
          << " s to go" << std::defaultfloat << std::endl;
    }

    /// The warning of a run whose last cycle is above the target.
    void print_missed_target(const ConditionalOStream &out,
                             const CycleRecord &final_cycle,
                             const double target_deg,
                             const std::size_t n_records)
    {
      out << "warning: the uncertainty of phi1, phi2 ";
      if (std::isfinite(final_cycle.angle_uncertainty))
        out << "(estimated " << std::defaultfloat << std::setprecision(3)
            << final_cycle.angle_uncertainty * 180 / M_PI << " deg) is above";
      else
        out << "could not be estimated (the cycles before the last do "
               "not all cross the interface) against";
      out << " Target angle accuracy (" << target_deg << " deg) after "
          << n_records - 1
          << " cycles. Fix: raise Mesh refinement/Maximum cycles."
          << std::endl;
    }
  } // namespace

  std::vector<CycleRecord> run_cycles(const CycleSteps &steps,
                                      const RefinementParameters &rp)
  {
    Timer clock(steps.comm, true);
    const CycleSchedule schedule(rp);
    steps.setup_initial_mesh();
    std::vector<CycleRecord> records;
    for (unsigned int cycle = 0; cycle <= schedule.maximum_cycle(); ++cycle)
      {
        const double t0 = clock.wall_time();
        if (cycle > 0)
          steps.refine_for_cycle(cycle);
        print_cycle_start(steps.pcout, schedule, cycle, steps.n_active_cells(),
                          steps.n_dofs());
        CycleRecord rec;
        rec.cycle = cycle;
        rec.newton_iterations = steps.solve_on_current_mesh(cycle == 0);
        steps.measure_cycle(rec, records.empty() ? nullptr : &records.back());
        const bool last = schedule.is_last(rec);
        rec.wall_seconds = clock.wall_time() - t0;
        records.push_back(rec);
        const double elapsed = clock.wall_time();
        // Each cycle costs about twice the one before (twice the zone
        // cells); the estimate counts the cycles up to Adaptive cycles.
        const unsigned int to_go = schedule.cycles_to_go(cycle, last);
        const double eta = rec.wall_seconds * ((1u << to_go) - 1) * 2;
        print_cycle_done(steps.pcout, rec, elapsed, eta);
        if (last)
          break;
      }
    if (schedule.missed_target(records.back()))
      print_missed_target(steps.pcout, records.back(),
                          rp.target_angle_accuracy, records.size());
    return records;
  }

  std::vector<CycleRecord> run_cycles(AntiplaneSolver &solver)
  {
    const CycleSteps steps{
      solver.pcout,
      solver.triangulation().get_communicator(),
      [&]() { solver.setup_initial_mesh(); },
      [&](const unsigned int cycle) { solver.refine_for_cycle(cycle); },
      [&]() { return solver.n_active_cells(); },
      [&]() { return solver.n_dofs(); },
      [&](const bool initial) { return solver.solve_on_current_mesh(initial); },
      [&](CycleRecord &rec, const CycleRecord *previous) {
        solver.measure_cycle(rec, previous);
      }};
    std::vector<CycleRecord> records =
      run_cycles(steps, solver.parameters().refinement);
    if (solver.parameters().output.verbosity >= 1)
      solver.timer.print_summary();
    return records;
  }
} // namespace shearzone::continuum
