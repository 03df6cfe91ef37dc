#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>

#include <deal.II/distributed/grid_refinement.h>
#include <deal.II/distributed/solution_transfer.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/grid/grid_tools.h>

#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>

#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/fe_field_function.h>
#include <deal.II/numerics/vector_tools.h>

#include <petscksp.h>

#include <shearzone/continuum/mesh.h>
#include <shearzone/continuum/nonlocal.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

namespace shearzone::continuum
{
  using namespace dealii;

  std::pair<double, double> NonlocalMaterial::local_fluidity(const double mu,
                                                             const double eta) const
  {
    // x = (mu - mu_s)_+ smoothed over eta: g_loc is then smooth at mu_s (a
    // kink there stalls Newton), and below mu_s of order eta^2 / (mu_s -
    // mu), a floor far below the flowing fluidity
    const double y = mu - mu_s(), r = std::sqrt(y * y + eta * eta);
    const double x = 0.5 * (y + r), dx = 0.5 * (1. + y / r);
    if (x <= 0.)
      return {0., 0.};
    double I = 0., dI = 0.;
    if (law.form == rheology::LawForm::mu_i)
      {
        const rheology::MuI &m = law.mu_i;
        // I = I_0 x / (mu_2 - mu_s - x), continued linearly beyond x_c =
        // 0.9 (mu_2 - mu_s), I = 9 I_0, with its slope there (I diverges
        // at mu_2; iterates beyond it would see fluidities without bound)
        const double span = m.mu_2 - m.mu_s;
        const double x_c = 0.9 * span;
        const auto at = [&](const double z) {
          return std::pair<double, double>{m.I_0 * z / (span - z),
                                           m.I_0 * span / ((span - z) * (span - z))};
        };
        if (x < x_c)
          std::tie(I, dI) = at(x);
        else
          {
            const auto [Ic, dIc] = at(x_c);
            I = Ic + dIc * (x - x_c);
            dI = dIc;
          }
      }
    else
      {
        const rheology::PowerLaw &pl = law.power;
        I = std::pow(x / pl.a, 1. / pl.b);
        dI = I / (pl.b * x);
      }
    dI *= dx;
    // g_loc = I / (mu kappa)
    return {I / (mu * kappa), (dI / mu - I / (mu * mu)) / kappa};
  }

  std::pair<double, double> NonlocalRegularisation::floored(const double g) const
  {
    const double d = fluidity_floor, r = std::sqrt(g * g + d * d);
    return {d + 0.5 * (g + r), 0.5 * (1. + g / r)};
  }

  std::pair<double, double> NonlocalRegularisation::smooth_abs(const double x) const
  {
    const double r = std::sqrt(x * x + friction * friction);
    return {r, x / r};
  }

  namespace
  {
    /// w on the wall: +1/2 for y > 0, -1/2 for y < 0 (units of V).
    class WallVelocity : public Function<2>
    {
    public:
      double value(const Point<2> &p, const unsigned int) const override
      {
        return p[1] > 1e-12 ? 0.5 : (p[1] < -1e-12 ? -0.5 : 0.);
      }
    };

    const FEValuesExtractors::Scalar stress(0), fluidity(1);
  } // namespace

  NonlocalSolver::NonlocalSolver(const geometry::SplitCylinder &g,
                                 const std::array<NonlocalMaterial, 2> &m,
                                 const NonlocalRegularisation &r,
                                 const unsigned int degree,
                                 MPI_Comm comm)
    : pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0)
    , comm(comm)
    , geom(g)
    , mats(m)
    , reg(r)
    , tria(comm,
           Triangulation<2>::limit_level_difference_at_vertices,
           parallel::distributed::Triangulation<2>::default_setting)
    , fe(FE_Q<2>(degree), 2)
    , map(degree)
    , dofs(tria)
    , fe_w(degree)
    , dofs_w(tria)
  {
    if (std::abs(geom.radius() - 1.) > 1e-12)
      throw std::invalid_argument("NonlocalSolver: the geometry's radius must be 1 "
                                  "(lengths in units of R)");
    for (const auto &mat : mats)
      {
        if (mat.law.rate_independent())
          throw InputError("The nonlocal model needs a rate-dependent local "
                           "law (its local fluidity g_loc inverts mu(I)); a "
                           "material has a rate-independent one. Fix: give "
                           "both materials a Friction increment > 0, or a "
                           "calibrated material with its mu(I) law.");
        if (!(mat.length > 0.) || !(mat.kappa > 0.))
          throw InputError("The nonlocal model needs A d / R > 0 and a wall "
                           "speed > 0 for both materials. Fix: 'Nonlocal "
                           "amplitude' and 'Grain diameter' > 0, and "
                           "Loading/Wall speed > 0.");
      }
  }

  void NonlocalSolver::set_manufactured_problem(std::shared_ptr<const Function<2>> exact,
                                                std::shared_ptr<const Function<2>> f)
  {
    boundary_function = std::move(exact);
    sources = std::move(f);
    manufactured = true;
  }

  void NonlocalSolver::make_mesh(const double cell_size, const unsigned int refinements)
  {
    make_split_cylinder_mesh(tria, geom, cell_size);
    tria.refine_global(refinements);
    finest_continuation_level = refinements;
  }

  unsigned int NonlocalSolver::n_active_cells() const
  {
    return tria.n_global_active_cells();
  }

  void NonlocalSolver::make_constraints()
  {
    for (AffineConstraints<double> *c : {&value_constraints, &zero_constraints})
      {
        c->clear();
        c->reinit(relevant);
        DoFTools::make_hanging_node_constraints(dofs, *c);
      }
    // psi pinned at B (its constant is free; the sink at B then drops out,
    // the remaining equations holding the flux's balance), the source at A
    point_sources.clear();
    const double pin = manufactured ? boundary_function->value(Point<2>(1., 0.), 0) : 0.;
    bool pinned = false;
    for (const auto &cell : dofs.active_cell_iterators())
      if (!cell->is_artificial())
        for (const unsigned int v : cell->vertex_indices())
          {
            const Point<2> &x = cell->vertex(v);
            const types::global_dof_index i = cell->vertex_dof_index(v, 0);
            if (x.distance(Point<2>(1., 0.)) < 1e-10 && !pinned)
              {
                for (AffineConstraints<double> *c : {&value_constraints, &zero_constraints})
                  if (!c->is_constrained(i))
                    {
                      c->add_line(i);
                      c->set_inhomogeneity(i, c == &value_constraints ? pin : 0.);
                    }
                pinned = true;
              }
            if (!manufactured && x.distance(Point<2>(-1., 0.)) < 1e-10 &&
                owned.is_element(i) &&
                std::none_of(point_sources.begin(), point_sources.end(),
                             [&](const auto &q) { return q.first == i; }))
              point_sources.emplace_back(i, 1.);
          }
    value_constraints.close();
    zero_constraints.close();
  }

  void NonlocalSolver::setup_system(const bool keep_solution, const double g0)
  {
    dofs.distribute_dofs(fe);
    owned = dofs.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dofs, relevant);
    make_constraints();
    DynamicSparsityPattern dsp(relevant);
    DoFTools::make_sparsity_pattern(dofs, dsp, zero_constraints, false);
    SparsityTools::distribute_sparsity_pattern(dsp, owned, comm, relevant);
    matrix.reinit(owned, owned, dsp, comm);
    if (!keep_solution)
      {
        state.reinit(owned, comm);
        state = 0.;
        const IndexSet g_dofs =
          DoFTools::extract_dofs(dofs, fe.component_mask(fluidity));
        for (const auto i : g_dofs)
          if (owned.is_element(i))
            state[i] = g0;
        state.compress(VectorOperation::insert);
        value_constraints.distribute(state);
        state_ghosted.reinit(owned, relevant, comm);
        state_ghosted = state;
      }
  }

  void NonlocalSolver::adapt_mesh(const double refine_fraction,
                                  const double coarsen_fraction,
                                  const unsigned int max_level)
  {
    // Kelly's indicator of each field, each over its own largest value,
    // summed: cells where either field varies are refined
    Vector<float> indicator(tria.n_active_cells());
    for (const auto &extractor : {stress, fluidity})
      {
        Vector<float> e(tria.n_active_cells());
        KellyErrorEstimator<2>::estimate(map, dofs, QGauss<1>(fe.degree + 1), {},
                                         state_ghosted, e,
                                         fe.component_mask(extractor));
        const double top = Utilities::MPI::max(static_cast<double>(e.linfty_norm()), comm);
        if (top > 0.)
          indicator.add(1. / top, e);
      }
    // a fixed number of cells: the point sources' cells at A and B have
    // the largest indicators at every level, and a fixed fraction of the
    // estimated error would go to them alone once they reach max_level
    parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(
      tria, indicator, refine_fraction, coarsen_fraction);
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned() && cell->level() >= static_cast<int>(max_level))
        cell->clear_refine_flag();
    execute_refinement();
  }

  unsigned int NonlocalSolver::refine_for_length(const double factor,
                                                 const unsigned int max_level,
                                                 const double min_fraction)
  {
    const QGauss<2> quad(fe.degree + 1);
    unsigned int passes = 0;
    for (;;)
      {
        // the disk's mean fluidity, the scale of "negligible"
        FEValues<2> fv(map, fe, quad,
                       update_values | update_gradients | update_JxW_values);
        std::vector<double> val_g(quad.size());
        std::vector<Tensor<1, 2>> grad_g(quad.size());
        double local[2] = {0., 0.};
        for (const auto &cell : dofs.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(cell);
              fv[fluidity].get_function_values(state_ghosted, val_g);
              for (unsigned int q = 0; q < quad.size(); ++q)
                {
                  local[0] += std::max(val_g[q], 0.) * fv.JxW(q);
                  local[1] += fv.JxW(q);
                }
            }
        double sum[2];
        Utilities::MPI::sum(ArrayView<const double>(local, 2), comm,
                            ArrayView<double>(sum, 2));
        const double negligible = 1e-2 * sum[0] / sum[1];
        unsigned int flagged = 0;
        for (const auto &cell : dofs.active_cell_iterators())
          if (cell->is_locally_owned() && cell->level() < static_cast<int>(max_level))
            {
              const NonlocalMaterial &mat = mats[cell->material_id() == 2 ? 1 : 0];
              const double h = cell->diameter() / std::sqrt(2.);
              if (h <= continuation_cell_size * factor * mat.length)
                continue;
              // refined where g matters and changes by more than half its
              // value over the cell: the boundary layers of decay length
              // xi = l / sqrt(mu_s - mu) at the zone's edges and the fans,
              // not the zone's inside, where g varies over its width
              fv.reinit(cell);
              fv[fluidity].get_function_values(state_ghosted, val_g);
              fv[fluidity].get_function_gradients(state_ghosted, grad_g);
              double g_top = 0., slope = 0.;
              for (unsigned int q = 0; q < quad.size(); ++q)
                {
                  g_top = std::max(g_top, std::abs(val_g[q]));
                  slope = std::max(slope, grad_g[q].norm());
                }
              if (g_top > negligible && h * slope > 0.5 * g_top)
                {
                  cell->set_refine_flag();
                  ++flagged;
                }
            }
        const unsigned int n_flagged = Utilities::MPI::sum(flagged, comm);
        if (n_flagged == 0 || n_flagged < min_fraction * tria.n_global_active_cells())
          {
            for (const auto &cell : tria.active_cell_iterators())
              if (cell->is_locally_owned())
                cell->clear_refine_flag();
            return passes;
          }
        execute_refinement();
        ++passes;
        finest_continuation_level =
          std::max(finest_continuation_level, tria.n_global_levels() - 1);
      }
  }

  void NonlocalSolver::execute_refinement()
  {
    parallel::distributed::SolutionTransfer<2, NLA::MPI::Vector> transfer(dofs);
    tria.prepare_coarsening_and_refinement();
    transfer.prepare_for_coarsening_and_refinement(state_ghosted);
    tria.execute_coarsening_and_refinement();
    setup_system(true);
    NLA::MPI::Vector moved(owned, comm);
    transfer.interpolate(moved);
    value_constraints.distribute(moved);
    state.reinit(owned, comm);
    state = moved;
    state_ghosted.reinit(owned, relevant, comm);
    state_ghosted = state;
    // the velocity belongs to the old mesh
    velocity.clear();
  }

  void NonlocalSolver::assemble(const NLA::MPI::Vector &u,
                                NLA::MPI::Vector &residual,
                                const bool matrix_too,
                                const Fields fields)
  {
    const QGauss<2> quad(fe.degree + 1);
    FEValues<2> fv(map, fe, quad,
                   update_values | update_gradients | update_JxW_values |
                     (manufactured ? update_quadrature_points : update_default));
    const unsigned int n = fe.n_dofs_per_cell(), nq = quad.size();
    FullMatrix<double> K(n, n);
    Vector<double> r(n);
    std::vector<types::global_dof_index> idx(n);
    std::vector<Tensor<1, 2>> grad_psi(nq), grad_g(nq);
    std::vector<double> val_g(nq);
    std::vector<Vector<double>> f(nq, Vector<double>(2));
    std::vector<double> chi(n);
    std::vector<Tensor<1, 2>> dphi(n), dchi(n);
    residual.reinit(owned, comm);
    if (matrix_too)
      matrix = 0.;
    // the blocks: psi-psi, psi-g, g-psi, g-g (a staggered solve keeps its
    // own diagonal block only)
    const double cp = fields != Fields::fluidity ? 1. : 0.,
                 cg = fields != Fields::stress ? 1. : 0.,
                 cc = fields == Fields::both ? 1. : 0.;
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[stress].get_function_gradients(u, grad_psi);
          fv[fluidity].get_function_gradients(u, grad_g);
          fv[fluidity].get_function_values(u, val_g);
          if (manufactured)
            sources->vector_value_list(fv.get_quadrature_points(), f);
          const NonlocalMaterial &mat = mats[cell->material_id() == 2 ? 1 : 0];
          const double l = amplitude_factor * mat.length, l2 = l * l;
          K = 0.;
          r = 0.;
          for (unsigned int q = 0; q < nq; ++q)
            {
              const double jxw = fv.JxW(q);
              const auto [gh, dgh] = reg.floored(val_g[q]);
              const double mu = std::sqrt(grad_psi[q].norm_square() +
                                          reg.stress * reg.stress);
              // kappa scaled by the rate continuation's factor
              auto [gl, dgl] = mat.local_fluidity(mu, reg.friction);
              gl /= rate_factor;
              dgl /= rate_factor;
              const auto [m, dm] = reg.smooth_abs(mu - mat.mu_s());
              const double F = m * (val_g[q] - gl);
              const double F_mu = dm * (val_g[q] - gl) - m * dgl;
              const Tensor<1, 2> dmu = grad_psi[q] / mu;
              for (unsigned int i = 0; i < n; ++i)
                {
                  dphi[i] = fv[stress].gradient(i, q);
                  dchi[i] = fv[fluidity].gradient(i, q);
                  chi[i] = fv[fluidity].value(i, q);
                }
              const double fp = manufactured ? f[q][0] : 0.,
                           fg = manufactured ? f[q][1] : 0.;
              for (unsigned int i = 0; i < n; ++i)
                {
                  const double phi_i = fv[stress].value(i, q);
                  r[i] += (gh * (grad_psi[q] * dphi[i]) - fp * phi_i +
                           l2 * (grad_g[q] * dchi[i]) + (F - fg) * chi[i]) *
                          jxw;
                  if (!matrix_too)
                    continue;
                  for (unsigned int j = 0; j < n; ++j)
                    K(i, j) += (cp * gh * (dphi[j] * dphi[i]) +
                                cc * dgh * chi[j] * (grad_psi[q] * dphi[i]) +
                                cc * F_mu * (dmu * dphi[j]) * chi[i] +
                                cg * (l2 * (dchi[j] * dchi[i]) + m * chi[j] * chi[i])) *
                               jxw;
                }
            }
          if (fields != Fields::both)
            {
              // the frozen field: identity rows and no residual, so that
              // its update is zero
              const unsigned int frozen = fields == Fields::stress ? 1 : 0;
              for (unsigned int i = 0; i < n; ++i)
                if (fe.system_to_component_index(i).first == frozen)
                  {
                    r[i] = 0.;
                    K(i, i) = cell->measure();
                  }
            }
          cell->get_dof_indices(idx);
          if (matrix_too)
            zero_constraints.distribute_local_to_global(K, r, idx, matrix, residual);
          else
            zero_constraints.distribute_local_to_global(r, idx, residual);
        }
    // the point source at A: -phi(A) in the stress equation's residual
    if (fields != Fields::fluidity)
      for (const auto &[i, value] : point_sources)
        residual(i) += -value;
    if (matrix_too)
      matrix.compress(VectorOperation::add);
    residual.compress(VectorOperation::add);
  }

  void NonlocalSolver::assemble_residual(const NLA::MPI::Vector &u,
                                         NLA::MPI::Vector &residual)
  {
    assemble(u, residual, false, Fields::both);
  }

  void NonlocalSolver::assemble_system(const NLA::MPI::Vector &u,
                                       NLA::MPI::Vector &residual)
  {
    assemble(u, residual, true, Fields::both);
  }

  namespace
  {
    /// The largest |entry| of @p v over the DOFs of one component.
    double component_max(const NLA::MPI::Vector &v, const IndexSet &component,
                         MPI_Comm comm)
    {
      double m = 0.;
      for (const auto i : component)
        if (v.locally_owned_elements().is_element(i))
          m = std::max(m, std::abs(v[i]));
      return Utilities::MPI::max(m, comm);
    }
  } // namespace

  void NonlocalSolver::initialise()
  {
    // psi with the fluidity frozen (a linear problem), then g with psi frozen,
    // so that the coupled Newton starts from a state where both equations
    // nearly hold
    // The fluidity first: the cut points' fans. The flux g d psi / dn = 1
    // leaves A into the half disk, so near A g |grad psi| = 1 / (pi r);
    // a uniform g would give mu = |grad psi| ~ 1 / (pi g r), far beyond
    // any friction the law reaches. g = g0 + 1 / (pi mu* (r_A + r_0)) + the
    // same at B, with mu* midway between the static and the dense-flow
    // frictions and r_0 = 0.01 R, gives the fans moderate stresses.
    if (!manufactured)
      {
        const double mu_star =
          0.25 * (mats[0].mu_s() + mats[1].mu_s() +
                  mats[0].law.dense_flow_friction() + mats[1].law.dense_flow_friction());
        const auto g_dofs = DoFTools::extract_dofs(dofs, fe.component_mask(fluidity));
        std::map<types::global_dof_index, Point<2>> support;
        DoFTools::map_dofs_to_support_points(map, dofs, support, fe.component_mask(fluidity));
        const double g0 = component_max(state, g_dofs, comm);
        for (const auto &[i, x] : support)
          if (owned.is_element(i))
            state[i] = g0 +
                       1. / (M_PI * mu_star * (x.distance(Point<2>(-1., 0.)) + 0.01)) +
                       1. / (M_PI * mu_star * (x.distance(Point<2>(1., 0.)) + 0.01));
        state.compress(VectorOperation::insert);
        state_ghosted = state;
      }
    for (unsigned int sweep = 0; sweep < staggered_sweeps; ++sweep)
      {
        solve_newton(1e-8, 50, Fields::stress);
        solve_newton(1e-8, 100, Fields::fluidity);
      }
  }

  NonlocalNewtonReport NonlocalSolver::solve_newton(const double tolerance,
                                                    const unsigned int max_iterations)
  {
    return solve_newton(tolerance, max_iterations, Fields::both);
  }

  NonlocalNewtonReport NonlocalSolver::solve_newton(const double tolerance,
                                                    const unsigned int max_iterations,
                                                    const Fields fields)
  {
    const IndexSet psi_dofs = DoFTools::extract_dofs(dofs, fe.component_mask(stress));
    const IndexSet g_dofs = DoFTools::extract_dofs(dofs, fe.component_mask(fluidity));
    NLA::MPI::Vector residual(owned, comm), delta(owned, comm), trial(owned, comm),
      trial_ghosted(owned, relevant, comm), minus_residual(owned, comm);
    NonlocalNewtonReport rep;
    for (unsigned int it = 1; it <= max_iterations; ++it)
      {
        assemble(state_ghosted, residual, true, fields);
        const double r0 = residual.l2_norm();
        if (!std::isfinite(r0))
          throw NumericalFailure("Nonlocal Newton: the residual is not finite at "
                                 "iteration " + std::to_string(it) +
                                 " (amplitude factor " +
                                 std::to_string(amplitude_factor) + ", rate factor " +
                                 std::to_string(rate_factor) + ").");
        minus_residual = residual;
        minus_residual *= -1.;
        if (iterative_linear_solver && fields == Fields::both)
          linear_iterations += solve_iteratively(delta, minus_residual);
        else
          {
            SolverControl control(1, 0.);
            PETScWrappers::SparseDirectMUMPS direct(control, comm);
            try
              {
                direct.solve(matrix, delta, minus_residual);
              }
            catch (const std::exception &e)
              {
                throw NumericalFailure("Nonlocal Newton: MUMPS failed at iteration " +
                                       std::to_string(it) + ": " + e.what());
              }
          }
        zero_constraints.distribute(delta);
        if (!std::isfinite(delta.l2_norm()))
          throw NumericalFailure("Nonlocal Newton: the update is not finite at "
                                 "iteration " + std::to_string(it) + ".");
        // the full step's largest entries, relative to psi's range and to
        // the largest g
        const double g_max = component_max(state, g_dofs, comm);
        const double dpsi_full = component_max(delta, psi_dofs, comm) /
                                 std::max(component_max(state, psi_dofs, comm), 1e-3);
        const double dg_full = component_max(delta, g_dofs, comm) / std::max(g_max, 1e-300);
        // converged when the full step is below the tolerance (then the
        // residual is at round-off and a line search cannot reduce it), or
        // when the residual is at 1e-3 of the tolerance (the point source
        // has norm 1; where g is at its floor, psi is nearly free and its
        // update says little)
        if ((dpsi_full < tolerance || r0 < 1e-3 * tolerance) && dg_full < tolerance)
          {
            state.add(1., delta);
            state_ghosted = state;
            rep.iterations = it;
            rep.update_psi = dpsi_full;
            rep.update_g = dg_full;
            rep.residual = r0;
            return rep;
          }
        // the fluidity stays positive: the step at most as long as takes
        // a nodal g to 1 % of its value (fraction to the boundary), then
        // backtracking on the residual's norm
        double t = 1., r1 = 0.;
        // (only where g is above 1e-3 of its largest value: in a rigid
        // region the discrete fluidity may undershoot below zero, which
        // the floor g^ admits)
        const double g_big = 1e-3 * g_max;
        for (const auto i : g_dofs)
          if (owned.is_element(i) && delta[i] < 0. && state[i] > g_big)
            t = std::min(t, 0.99 * state[i] / -delta[i]);
        t = Utilities::MPI::min(t, comm);
        const double t_first = t;
        for (;;)
          {
            trial = state;
            trial.add(t, delta);
            trial_ghosted = trial;
            assemble(trial_ghosted, residual, false, fields);
            r1 = residual.l2_norm();
            if (std::isfinite(r1) && r1 <= (1. - 1e-4 * t) * r0)
              break;
            t *= 0.5;
            if (t < t_first / 1024.)
              break;
          }
        if (!std::isfinite(r1) || (t < t_first / 1024. && r1 > r0))
          throw NumericalFailure(
            "Nonlocal Newton: the line search found no decrease of the "
            "residual at iteration " + std::to_string(it) + " (residual " +
            [&] {
              std::ostringstream o;
              o << std::scientific << std::setprecision(3) << r0;
              return o.str();
            }() +
            ", amplitude factor " +
            std::to_string(amplitude_factor) + ", rate factor " +
                                 std::to_string(rate_factor) + ").");
        state = trial;
        state_ghosted = state;
        if (verbosity > 0)
          pcout << "nonlocal: Newton " << it << ": residual " << r0 << " -> " << r1
                << ", step " << t << " (at most " << t_first << "), update "
                << t * dpsi_full << " of psi, " << t * dg_full << " of the largest g"
                << std::endl;
        rep.iterations = it;
        rep.update_psi = t * dpsi_full;
        rep.update_g = t * dg_full;
        rep.residual = r1;
      }
    throw NumericalFailure("Nonlocal Newton did not converge in " +
                           std::to_string(max_iterations) +
                           " iterations (last update " + std::to_string(rep.update_psi) +
                           " of psi, " + std::to_string(rep.update_g) +
                           " of the largest g; amplitude factor " +
                           std::to_string(amplitude_factor) + ", rate factor " +
                                 std::to_string(rate_factor) + ").");
  }

  unsigned int NonlocalSolver::solve_continuation(const double first_factor,
                                                  const double reduction,
                                                  const double tolerance)
  {
    return continuation(amplitude_factor, "A factor", first_factor, reduction,
                        tolerance);
  }

  unsigned int NonlocalSolver::solve_rate_continuation(const double first_factor,
                                                       const double reduction,
                                                       const double tolerance)
  {
    return continuation(rate_factor, "rate factor", first_factor, reduction,
                        tolerance);
  }

  unsigned int NonlocalSolver::continuation(double &factor,
                                            const std::string &name,
                                            const double first_factor,
                                            const double reduction,
                                            const double tolerance)
  {
    // each step from the last converged state; a step whose Newton fails
    // is retried from there at the geometric middle of the step, until
    // the step would be below 2 % (then the failure is reported); a first
    // step that fails is retried at twice its factor, up to 64 times the
    // first factor
    // A shortened step is lengthened again (its ratio squared, up to the
    // reduction) after `needed` consecutive steps that Newton took in at
    // most 6 iterations; a lengthened step that fails doubles `needed`.
    // An intermediate step gives up after 25 iterations (the easy ones
    // take under 10), the first and the last after 50.
    unsigned int total = 0, streak = 0, needed = 3;
    bool lengthened = false;
    double done = 0.;
    double f = std::max(first_factor, 1.);
    NLA::MPI::Vector converged(state);
    for (;;)
      {
        factor = f;
        try
          {
            const auto rep = solve_newton(f > 1. ? std::max(tolerance, 1e-6) : tolerance,
                                          done == 0. || f == 1. ? 50 : 25);
            total += rep.iterations;
            streak = rep.iterations <= 6 ? streak + 1 : 0;
            pcout << "nonlocal: " << name << " " << f << ": " << rep.iterations
                  << " Newton iterations" << std::endl;
          }
        catch (const NumericalFailure &e)
          {
            if (done == 0.)
              {
                // the first step from the staggered start: a larger
                // factor is closer to the uniform fluidity it started
                // from
                if (f >= 64. * std::max(first_factor, 1.))
                  throw;
                pcout << "nonlocal: " << name << " " << f << " failed ("
                      << e.what() << "); starting from " << 2. * f
                      << std::endl;
                state = converged;
                state_ghosted = state;
                f *= 2.;
                continue;
              }
            if (f / done > 0.98)
              throw;
            pcout << "nonlocal: " << name << " " << f << " failed (" << e.what()
                  << "); a shorter step" << std::endl;
            state = converged;
            state_ghosted = state;
            if (lengthened)
              needed *= 2;
            lengthened = false;
            streak = 0;
            f = std::sqrt(f * done);
            continue;
          }
        double step = done > 0. ? std::max(f / done, reduction) : reduction;
        lengthened = false;
        if (step > reduction && streak >= needed)
          {
            step = std::max(step * step, reduction);
            lengthened = true;
            streak = 0;
          }
        // (a step that ends within round-off of 1 ends at 1)
        const double next = f * step < 1. + 1e-9 ? 1. : f * step;
        if (continuation_cell_size > 0.)
          {
            // the mesh for the next step's cooperative length (the
            // amplitude continuation's next factor; the rate
            // continuation's amplitude stays), then the state solved on it
            // at this step's factor, so that a failed next step restarts
            // from a converged state on the mesh it runs on
            const double next_amplitude =
              &factor == &amplitude_factor ? next : amplitude_factor;
            const unsigned int passes = refine_for_length(
              next_amplitude, continuation_max_level, f == 1. ? 0. : 0.02);
            if (passes > 0)
              {
                const auto rep =
                  solve_newton(f > 1. ? std::max(tolerance, 1e-6) : tolerance);
                total += rep.iterations;
                pcout << "nonlocal: " << name << " " << f << ": refined ("
                      << passes << " pass(es), " << n_active_cells()
                      << " cells), " << rep.iterations << " Newton iterations"
                      << std::endl;
              }
          }
        converged.reinit(owned, comm);
        converged = state;
        if (f == 1.)
          return total;
        done = f;
        f = next;
      }
  }

  std::array<double, 4>
  NonlocalSolver::errors_against(const Function<2> &exact) const
  {
    std::array<double, 4> out{};
    const QGauss<2> quad(fe.degree + 2);
    for (unsigned int c = 0; c < 2; ++c)
      {
        const ComponentSelectFunction<2> mask(c, 2);
        Vector<float> cellwise(tria.n_active_cells());
        VectorTools::integrate_difference(map, dofs, state_ghosted, exact, cellwise,
                                          quad, VectorTools::L2_norm, &mask);
        out[c] = VectorTools::compute_global_error(tria, cellwise, VectorTools::L2_norm);
        VectorTools::integrate_difference(map, dofs, state_ghosted, exact, cellwise,
                                          quad, VectorTools::H1_seminorm, &mask);
        out[2 + c] =
          VectorTools::compute_global_error(tria, cellwise, VectorTools::H1_seminorm);
      }
    return out;
  }

  void NonlocalSolver::compute_velocity()
  {
    dofs_w.distribute_dofs(fe_w);
    const IndexSet owned_w = dofs_w.locally_owned_dofs();
    IndexSet relevant_w;
    DoFTools::extract_locally_relevant_dofs(dofs_w, relevant_w);
    AffineConstraints<double> c;
    c.reinit(relevant_w);
    DoFTools::make_hanging_node_constraints(dofs_w, c);
    for (const types::boundary_id b : {upper_wall_id, lower_wall_id})
      VectorTools::interpolate_boundary_values(map, dofs_w, b, WallVelocity(), c);
    c.close();
    DynamicSparsityPattern dsp(relevant_w);
    DoFTools::make_sparsity_pattern(dofs_w, dsp, c, false);
    SparsityTools::distribute_sparsity_pattern(dsp, owned_w, comm, relevant_w);
    NLA::MPI::SparseMatrix a;
    a.reinit(owned_w, owned_w, dsp, comm);
    NLA::MPI::Vector rhs(owned_w, comm), w(owned_w, comm);
    const QGauss<2> quad(fe.degree + 1);
    FEValues<2> fv_w(map, fe_w, quad, update_values | update_gradients | update_JxW_values);
    FEValues<2> fv(map, fe, quad, update_values | update_gradients);
    const unsigned int n = fe_w.n_dofs_per_cell();
    FullMatrix<double> K(n, n);
    Vector<double> r(n);
    std::vector<types::global_dof_index> idx(n);
    std::vector<Tensor<1, 2>> grad_psi(quad.size());
    std::vector<double> val_g(quad.size());
    for (const auto &cell : dofs_w.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const DoFHandler<2>::active_cell_iterator other(&tria, cell->level(),
                                                          cell->index(), &dofs);
          fv_w.reinit(cell);
          fv.reinit(other);
          fv[stress].get_function_gradients(state_ghosted, grad_psi);
          fv[fluidity].get_function_values(state_ghosted, val_g);
          K = 0.;
          r = 0.;
          for (unsigned int q = 0; q < quad.size(); ++q)
            {
              // grad w = g^ curl psi, curl psi = (d psi / dy, -d psi / dx)
              Tensor<1, 2> target;
              const double gh = reg.floored(val_g[q]).first;
              target[0] = gh * grad_psi[q][1];
              target[1] = -gh * grad_psi[q][0];
              for (unsigned int i = 0; i < n; ++i)
                {
                  r[i] += target * fv_w.shape_grad(i, q) * fv_w.JxW(q);
                  for (unsigned int j = 0; j < n; ++j)
                    K(i, j) += fv_w.shape_grad(i, q) * fv_w.shape_grad(j, q) * fv_w.JxW(q);
                }
            }
          cell->get_dof_indices(idx);
          c.distribute_local_to_global(K, r, idx, a, rhs);
        }
    a.compress(VectorOperation::add);
    rhs.compress(VectorOperation::add);
    SolverControl control(1, 0.);
    PETScWrappers::SparseDirectMUMPS direct(control, comm);
    direct.set_symmetric_mode(true);
    direct.solve(a, w, rhs);
    c.distribute(w);
    velocity.reinit(owned_w, relevant_w, comm);
    velocity = w;
  }

  double NonlocalSolver::dissipation() const
  {
    const QGauss<2> quad(fe.degree + 1);
    FEValues<2> fv(map, fe, quad, update_values | update_gradients | update_JxW_values);
    std::vector<Tensor<1, 2>> grad_psi(quad.size());
    std::vector<double> val_g(quad.size());
    double local = 0.;
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[stress].get_function_gradients(state_ghosted, grad_psi);
          fv[fluidity].get_function_values(state_ghosted, val_g);
          for (unsigned int q = 0; q < quad.size(); ++q)
            local += reg.floored(val_g[q]).first * grad_psi[q].norm_square() * fv.JxW(q);
        }
    return Utilities::MPI::sum(local, comm);
  }

  double NonlocalSolver::min_cell_size() const
  {
    return continuum::min_cell_size(tria);
  }

  std::array<double, 3> NonlocalSolver::point_value(const Point<2> &p) const
  {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    double v[4] = {0., 0., 0., 0.};
    try
      {
        const auto found = GridTools::find_active_cell_around_point(map, dofs, p);
        if (found.first.state() == IteratorState::valid && found.first->is_locally_owned())
          {
            const Quadrature<2> q(GeometryInfo<2>::project_to_unit_cell(found.second));
            FEValues<2> fv(map, fe, q, update_values);
            fv.reinit(found.first);
            std::vector<Vector<double>> value(1, Vector<double>(2));
            fv.get_function_values(state_ghosted, value);
            v[1] = value[0][0];
            v[2] = value[0][1];
            v[0] = nan;
            if (velocity.size() == dofs_w.n_dofs() && velocity.size() > 0)
              {
                const DoFHandler<2>::active_cell_iterator cw(&tria, found.first->level(),
                                                             found.first->index(), &dofs_w);
                FEValues<2> fw(map, fe_w, q, update_values);
                fw.reinit(cw);
                std::vector<double> w(1);
                fw.get_function_values(velocity, w);
                v[0] = w[0];
              }
            v[3] = 1.;
          }
      }
    catch (...)
      {
        // outside the mesh, or in a cell of another process
      }
    double sum[4];
    Utilities::MPI::sum(ArrayView<const double>(v, 4), comm, ArrayView<double>(sum, 4));
    if (sum[3] < 0.5)
      return {nan, nan, nan};
    return {sum[0] / sum[3], sum[1] / sum[3], sum[2] / sum[3]};
  }

  unsigned int NonlocalSolver::solve_iteratively(NLA::MPI::Vector &delta,
                                                 const NLA::MPI::Vector &rhs)
  {
    // the owned DOFs of each field, in PETSc's global numbering (deal.II's)
    const auto field_is = [&](const unsigned int c) {
      const IndexSet f =
        DoFTools::extract_dofs(dofs, fe.component_mask(
                                       FEValuesExtractors::Scalar(c))) &
        owned;
      std::vector<PetscInt> idx;
      idx.reserve(f.n_elements());
      for (const auto i : f)
        idx.push_back(static_cast<PetscInt>(i));
      IS is;
      ISCreateGeneral(comm, static_cast<PetscInt>(idx.size()), idx.data(),
                      PETSC_COPY_VALUES, &is);
      return is;
    };
    IS is_psi = field_is(0), is_g = field_is(1);
    KSP ksp;
    PC pc;
    // every call after a failed one is skipped (ierr: any call failed)
    bool ierr = KSPCreate(comm, &ksp);
    ierr = ierr || KSPSetOperators(ksp, matrix.petsc_matrix(), matrix.petsc_matrix());
    ierr = ierr || KSPSetType(ksp, KSPGMRES);
    ierr = ierr || KSPGMRESSetRestart(ksp, 200);
    ierr = ierr || KSPSetTolerances(ksp, 1e-10, 1e-300, 1e10, 1000);
    ierr = ierr || KSPGetPC(ksp, &pc);
    ierr = ierr || PCSetType(pc, PCFIELDSPLIT);
    ierr = ierr || PCFieldSplitSetIS(pc, "psi", is_psi);
    ierr = ierr || PCFieldSplitSetIS(pc, "g", is_g);
    ierr = ierr || PCFieldSplitSetType(pc, PC_COMPOSITE_MULTIPLICATIVE);
    ierr = ierr || KSPSetUp(ksp);
    PetscInt n_split = 0;
    KSP *sub = nullptr;
    ierr = ierr || PCFieldSplitGetSubKSP(pc, &n_split, &sub);
    for (PetscInt k = 0; k < n_split && !ierr; ++k)
      {
        PC sub_pc;
        ierr = ierr || KSPSetType(sub[k], KSPPREONLY);
        ierr = ierr || KSPGetPC(sub[k], &sub_pc);
        ierr = ierr || PCSetType(sub_pc, PCHYPRE);
        ierr = ierr || PCHYPRESetType(sub_pc, "boomeramg");
      }
    if (sub)
      PetscFree(sub);
    ierr = ierr || KSPSolve(ksp, rhs, delta);
    KSPConvergedReason reason = KSP_DIVERGED_ITS;
    PetscInt iterations = 0;
    PetscReal rnorm = 0.;
    if (!ierr)
      {
        KSPGetConvergedReason(ksp, &reason);
        KSPGetIterationNumber(ksp, &iterations);
        KSPGetResidualNorm(ksp, &rnorm);
      }
    KSPDestroy(&ksp);
    ISDestroy(&is_psi);
    ISDestroy(&is_g);
    if (ierr || reason <= 0)
      {
        std::ostringstream m;
        m << "Nonlocal Newton: GMRES with the field-split BoomerAMG "
             "preconditioner did not converge ("
          << (ierr ? std::string("a PETSc call failed") :
                     "PETSc's reason " + std::to_string(static_cast<int>(reason)))
          << ", " << iterations << " iterations, residual " << rnorm
          << "). Fix: Nonlocal model/Linear solver = direct.";
        throw NumericalFailure(m.str());
      }
    return static_cast<unsigned int>(iterations);
  }

  double NonlocalSolver::w_difference(const DoFHandler<2> &other_dofs,
                                      const NLA::MPI::Vector &other,
                                      const Mapping<2> &other_mapping) const
  {
    if (velocity.size() == 0)
      throw std::logic_error("NonlocalSolver::w_difference: compute_velocity() first");
    // the other field at this mesh's quadrature points (one process: the
    // local model's solution on its own triangulation)
    Functions::FEFieldFunction<2, NLA::MPI::Vector> w_other(other_dofs, other,
                                                            other_mapping);
    const QGauss<2> quad(fe.degree + 1);
    FEValues<2> fv(map, fe_w, quad,
                   update_values | update_quadrature_points | update_JxW_values);
    std::vector<double> w(quad.size());
    double sum = 0.;
    for (const auto &cell : dofs_w.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv.get_function_values(velocity, w);
          for (unsigned int q = 0; q < quad.size(); ++q)
            {
              const double d = w[q] - w_other.value(fv.quadrature_point(q));
              sum += d * d * fv.JxW(q);
            }
        }
    return std::sqrt(Utilities::MPI::sum(sum, comm));
  }
} // namespace shearzone::continuum
