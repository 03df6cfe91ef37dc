// Adaptive refinement of the shear zone, the measurement of the refraction
// point on the interface, and the estimates of a cycle's record (zone.h).
#include <deal.II/distributed/solution_transfer.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_dgq.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/grid/grid_tools.h>

#include <shearzone/continuum/mesh.h>
#include <shearzone/continuum/solver.h>
#include <shearzone/continuum/zone.h>
#include <shearzone/geometry/zone_profile.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace shearzone::continuum
{
  using namespace dealii;

  void AntiplaneSolver::adapt_mesh(const unsigned int max_level,
                                   const unsigned int min_level,
                                   const bool uniform)
  {
    const double V = params.loading.wall_speed;
    const double threshold = params.refinement.zone_threshold * V;

    // Zone cells: u varies over the cell by more than the threshold. Known
    // on owned and ghost cells (the ghosted solution covers both).
    std::vector<int> zone(tria.n_active_cells(), 0);
    Vector<double> local(fe.n_dofs_per_cell());
    for (const auto &cell : dofs.active_cell_iterators())
      if (!cell->is_artificial())
        {
          cell->get_dof_values(u_ghosted, local);
          const auto [lo, hi] = std::minmax_element(local.begin(), local.end());
          zone[cell->active_cell_index()] = (*hi - *lo > threshold);
        }

    // Buffer layers: grow the zone through shared vertices, one layer at a
    // time, and give the ghost cells their owners' flags after each layer,
    // so that the mesh does not depend on the partition.
    std::vector<char> vertex_flag(tria.n_vertices());
    for (unsigned int layer = 0; layer < params.refinement.buffer_layers;
         ++layer)
      {
        std::fill(vertex_flag.begin(), vertex_flag.end(), 0);
        for (const auto &cell : tria.active_cell_iterators())
          if (!cell->is_artificial() && zone[cell->active_cell_index()])
            for (const auto v : cell->vertex_indices())
              vertex_flag[cell->vertex_index(v)] = 1;
        for (const auto &cell : tria.active_cell_iterators())
          if (cell->is_locally_owned())
            for (const auto v : cell->vertex_indices())
              if (vertex_flag[cell->vertex_index(v)])
                zone[cell->active_cell_index()] = 1;
        GridTools::exchange_cell_data_to_ghosts<int>(
          tria,
          [&](const auto &cell) -> std::optional<int> {
            return zone[cell->active_cell_index()];
          },
          [&](const auto &cell, const int &flag) {
            zone[cell->active_cell_index()] = flag;
          });
      }

    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          if (uniform)
            cell->set_refine_flag();
          else if (zone[cell->active_cell_index()])
            {
              if (static_cast<unsigned int>(cell->level()) < max_level)
                cell->set_refine_flag();
            }
          else if (static_cast<unsigned int>(cell->level()) > min_level)
            cell->set_coarsen_flag();
        }

    // The dual variable of the primal-dual Newton goes through the
    // refinement too, as a discontinuous field whose nodes are the
    // quadrature points: the converged stress direction. Restarting it
    // from grad u / s_eps(grad u) of the interpolated u points it at
    // random in the rigid blocks, where grad u is noise below eps.
    const bool carry_dual = !dual.empty();
    const QGauss<2> quad(fe.degree + 1);
    const unsigned int nq = quad.size();
    const FESystem<2> dual_fe(FE_DGQArbitraryNodes<2>(QGauss<1>(fe.degree + 1)),
                              2);
    DoFHandler<2> dual_dofs(tria);
    // the quadrature point and the component of each node of a cell
    std::vector<unsigned int> node_q(dual_fe.n_dofs_per_cell()),
      node_c(dual_fe.n_dofs_per_cell());
    for (unsigned int i = 0; i < dual_fe.n_dofs_per_cell(); ++i)
      {
        const auto [c, b] = dual_fe.system_to_component_index(i);
        const Point<2> &x = dual_fe.base_element(0).unit_support_point(b);
        node_c[i] = c;
        node_q[i] = nq;
        for (unsigned int q = 0; q < nq; ++q)
          if (x.distance(quad.point(q)) < 1e-12)
            node_q[i] = q;
        Assert(node_q[i] < nq, ExcInternalError());
      }
    std::vector<types::global_dof_index> dual_indices(dual_fe.n_dofs_per_cell());
    const auto dual_cell = [&](const auto &cell) {
      return typename DoFHandler<2>::active_cell_iterator(
        &tria, cell->level(), cell->index(), &dual_dofs);
    };
    LA::MPI::Vector dual_ghosted;
    if (carry_dual)
      {
        dual_dofs.distribute_dofs(dual_fe);
        const IndexSet d_owned = dual_dofs.locally_owned_dofs();
        IndexSet d_relevant;
        DoFTools::extract_locally_relevant_dofs(dual_dofs, d_relevant);
        LA::MPI::Vector w(d_owned, comm);
        for (const auto &cell : tria.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              dual_cell(cell)->get_dof_indices(dual_indices);
              const std::size_t base = cell->active_cell_index() * nq;
              for (unsigned int i = 0; i < dual_indices.size(); ++i)
                w[dual_indices[i]] = dual[base + node_q[i]][node_c[i]];
            }
        w.compress(VectorOperation::insert);
        dual_ghosted.reinit(d_owned, d_relevant, comm);
        dual_ghosted = w;
      }

    parallel::distributed::SolutionTransfer<2, LA::MPI::Vector> transfer(dofs),
      dual_transfer(dual_dofs);
    tria.prepare_coarsening_and_refinement();
    transfer.prepare_for_coarsening_and_refinement(u_ghosted);
    if (carry_dual)
      dual_transfer.prepare_for_coarsening_and_refinement(dual_ghosted);
    tria.execute_coarsening_and_refinement();

    setup_system(true);
    u.reinit(owned, comm);
    transfer.interpolate(u);
    // New boundary vertices take the wall data, hanging nodes their
    // constrained values.
    value_constraints.distribute(u);
    u_ghosted.reinit(owned, relevant, comm);
    u_ghosted = u;

    if (carry_dual)
      {
        dual_dofs.distribute_dofs(dual_fe);
        LA::MPI::Vector w(dual_dofs.locally_owned_dofs(), comm);
        dual_transfer.interpolate(w);
        dual.assign(tria.n_active_cells() * nq, Tensor<1, 2>());
        for (const auto &cell : tria.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              dual_cell(cell)->get_dof_indices(dual_indices);
              const std::size_t base = cell->active_cell_index() * nq;
              for (unsigned int i = 0; i < dual_indices.size(); ++i)
                dual[base + node_q[i]][node_c[i]] = w[dual_indices[i]];
              // the interpolant of a child may leave the unit disk, which
              // the dual update keeps |w| inside
              for (unsigned int q = 0; q < nq; ++q)
                {
                  const double norm = dual[base + q].norm();
                  if (norm >= 1.)
                    dual[base + q] *= 0.99 / norm;
                }
            }
      }
  }

  ZoneMeasurement AntiplaneSolver::measure_zone() const
  {
    return continuum::measure_zone(velocity_field(), params.loading.wall_speed);
  }

  void AntiplaneSolver::measure_cycle(CycleRecord &rec,
                                      const CycleRecord *previous) const
  {
    rec.cells = n_active_cells();
    rec.dofs = n_dofs();
    rec.min_cell_size = min_cell_size();
    rec.dissipation = dissipation();
    rec.l1_error = l1_error();
    {
      TimerOutput::Scope scope(timer, "measurement");
      rec.zone = measure_zone();
    }
    estimate_refraction(rec, previous, geom,
                        params.refinement.refraction_point_estimate);
  }

  double extrapolate_to_zero_cell_size(const double x_coarse,
                                       const double h_coarse,
                                       const double x_fine,
                                       const double h_fine)
  {
    Assert(h_fine < h_coarse, ExcMessage("the finer mesh must be finer"));
    return x_fine + (x_fine - x_coarse) * h_fine / (h_coarse - h_fine);
  }

  double angle_uncertainty_from_changes(const double change,
                                        const double previous_change,
                                        const double centre_change)
  {
    // A change measures the previous cycle's error more than this one's,
    // and on meshes before the asymptotic range it can be small by
    // coincidence after a large one (the centre line alternating or
    // stalling between cycles): in 4 of 109 scenes drawn at random from
    // the accuracy study's scene family (results/continuum-accuracy), stopping on the change alone left the angles 0.059
    // to 0.166 deg off. Where the centre line converges below first order
    // the extrapolation under-corrects by about the same amount every
    // cycle, so its change stays small while its error does not: with
    // ratio r of the centre line's successive changes the extrapolated
    // point is off by about (r / (1 - r) - 1) times the last change, a
    // quarter of it at r = 0.56, and one scene of 114 more stopped at 0.098
    // deg on a change of 0.014 deg (results/continuum-accuracy/README.md,
    // 'Scenes off the grid').
    if (std::isnan(change))
      return change;
    double u = change;
    if (!std::isnan(previous_change))
      u = std::max(u, 0.25 * previous_change);
    if (!std::isnan(centre_change))
      u = std::max(u, 0.25 * centre_change);
    return u;
  }

  void estimate_refraction(CycleRecord &rec,
                           const CycleRecord *previous,
                           const geometry::SplitCylinder &geom,
                           const std::string &kind)
  {
    const ZoneMeasurement &z = rec.zone;
    const auto estimate_at = [&](const geometry::Point2 &p) {
      const auto a = geom.angles_from_point(p);
      return RefractionEstimate{p, a[0], a[1]};
    };
    const auto change = [](const RefractionEstimate &a,
                           const RefractionEstimate &b) {
      return std::max(std::abs(a.phi1 - b.phi1), std::abs(a.phi2 - b.phi2));
    };

    // The centre line converges smoothly in the finest cell size, in most
    // scenes from one side, at an observed order of 0.5 to 1
    // (continuum/README.md, 'Which refraction point'), so its limit is
    // extrapolated from the last two meshes with the first-order factor,
    // which under-corrects rather than overshoots below first order. The
    // point stays on the chord.
    rec.extrapolated.reset();
    // The cell size is the one at the crossing: the mesh's smallest cell
    // may lie elsewhere (a cut point's fan) and need not halve when the
    // crossing's cells do; with it the factor h_f / (h_c - h_f) was 2.6
    // instead of 1 at the cycles where two scenes of
    // results/continuum-accuracy had their largest errors. A refinement
    // that did not make the crossing's cells finer (at most 10 %) gives no
    // second resolution to extrapolate from.
    const double h_c = previous ? previous->zone.crossing_cell_size : 0.,
                 h_f = z.crossing_cell_size;
    if (previous && z.zero_crossing && previous->zone.zero_crossing &&
        h_f < 0.9 * h_c)
      {
        const double half = geom.chord_half_length();
        const double s = extrapolate_to_zero_cell_size(
          geom.interface_coordinate(*previous->zone.zero_crossing),
          h_c,
          geom.interface_coordinate(*z.zero_crossing),
          h_f);
        rec.extrapolated =
          estimate_at(geom.interface_point(std::clamp(s, -half, half)));
      }

    rec.reported.reset();
    rec.angle_change = rec.angle_uncertainty =
      std::numeric_limits<double>::quiet_NaN();
    if (!z.zero_crossing)
      return;
    const RefractionEstimate centre = *z.centre_line();
    if (kind == "largest shear rate")
      {
        rec.reported = z.largest_shear_rate();
        // the two definitions converge to the same point
        if (previous && previous->reported)
          rec.angle_change =
            std::max(change(*rec.reported, centre),
                     change(*rec.reported, *previous->reported));
      }
    else if (kind == "centre line")
      {
        rec.reported = centre;
        if (previous && previous->reported)
          rec.angle_change = change(*rec.reported, *previous->reported);
      }
    else
      {
        Assert(kind == "extrapolated centre line", ExcInternalError());
        // the last mesh's centre line until two meshes are known
        rec.reported = rec.extrapolated ? *rec.extrapolated : centre;
        if (rec.extrapolated && previous && previous->extrapolated)
          rec.angle_change =
            change(*rec.extrapolated, *previous->extrapolated);
      }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double centre_change =
      kind == "extrapolated centre line" && previous &&
          previous->zone.zero_crossing ?
        change(centre, *previous->zone.centre_line()) :
        nan;
    rec.angle_uncertainty = angle_uncertainty_from_changes(
      rec.angle_change, previous ? previous->angle_change : nan, centre_change);
  }
} // namespace shearzone::continuum
