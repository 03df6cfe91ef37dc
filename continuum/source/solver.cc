#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/grid/grid_tools.h>

#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/sparsity_tools.h>

#include <deal.II/numerics/vector_tools.h>

#include <shearzone/continuum/driver.h>
#include <shearzone/continuum/mesh.h>
#include <shearzone/continuum/solver.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace shearzone::continuum
{
  using namespace dealii;

  namespace
  {
    /// u = +V/2 for y > 0, -V/2 for y < 0, 0 at the cut points.
    class WallVelocity : public Function<2>
    {
    public:
      WallVelocity(const double V, const double R)
        : V(V)
        , tol(1e-12 * R)
      {}
      double value(const Point<2> &p, const unsigned int = 0) const override
      {
        return p[1] > tol ? V / 2 : (p[1] < -tol ? -V / 2 : 0.);
      }

    private:
      double V, tol;
    };

    /// s_eps(g) and Phi'(s)/s.
    struct PointwiseLaw
    {
      double s, dphi_over_s;
    };

    inline PointwiseLaw
    evaluate(const rheology::DissipationPotential &phi,
             const Tensor<1, 2> &g,
             const double eps)
    {
      const double s = std::sqrt(g.norm_square() + eps * eps);
      // d^2/dg^2 Phi(s) = Phi'/s (I - g g^T / s^2) + Phi'' g g^T / s^2
      return {s, phi.first_derivative(s) / s};
    }

    /// Throw with PETSc's message if @p ierr reports an error.
    void check_petsc(const PetscErrorCode ierr, const char *call)
    {
      if (ierr != 0)
        {
          const char *text = nullptr;
          PetscErrorMessage(ierr, &text, nullptr);
          throw std::runtime_error(std::string("PETSc ") + call + ": " +
                                   (text ? text : "unknown error"));
        }
    }
  } // namespace

  AntiplaneSolver::AntiplaneSolver(const RunParameters &p, MPI_Comm comm)
    : pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0)
    , timer(comm, pcout, TimerOutput::never, TimerOutput::wall_times)
    , params(p)
    , comm(comm)
    , geom(p.geometry.radius,
           p.geometry.interface_angle_deg * M_PI / 180.,
           p.geometry.interface_offset)
    , exact(geometry::exact_path(geom,
                                 p.material[0].law.static_friction(),
                                 p.material[1].law.static_friction()))
    , phi{p.potential(0), p.potential(1)}
    , rate_scale(p.loading.wall_speed / p.geometry.radius)
    , tria(comm,
           Triangulation<2>::limit_level_difference_at_vertices,
           parallel::distributed::Triangulation<2>::default_setting)
    , fe(p.refinement.polynomial_degree)
    , map(1)
    , dofs(tria)
    , boundary_function(std::make_shared<WallVelocity>(p.loading.wall_speed,
                                                       p.geometry.radius))
  {}

  void AntiplaneSolver::set_manufactured_problem(
    std::shared_ptr<const Function<2>> bv,
    std::shared_ptr<const Function<2>> f)
  {
    boundary_function = std::move(bv);
    source = std::move(f);
    // the cell quadrature holds the points' positions only with a source
    cell_quadrature = CellQuadrature();
  }

  void AntiplaneSolver::make_mesh()
  {
    make_split_cylinder_mesh(tria, geom, params.refinement.coarse_cell_size,
                             params.refinement.subdivided_triangles);
  }

  void AntiplaneSolver::refine_globally(const unsigned int times)
  {
    tria.refine_global(times);
  }

  void AntiplaneSolver::make_constraints()
  {
    for (AffineConstraints<double> *c : {&value_constraints, &zero_constraints})
      {
        c->clear();
        c->reinit(relevant);
        DoFTools::make_hanging_node_constraints(dofs, *c);
      }
    for (const types::boundary_id b : {upper_wall_id, lower_wall_id})
      {
        VectorTools::interpolate_boundary_values(
          map, dofs, b, *boundary_function, value_constraints);
        VectorTools::interpolate_boundary_values(
          map, dofs, b, Functions::ZeroFunction<2>(), zero_constraints);
      }
    value_constraints.close();
    zero_constraints.close();
  }

  void AntiplaneSolver::setup_system(const bool keep_solution)
  {
    TimerOutput::Scope scope(timer, "setup");
    dofs.distribute_dofs(fe);
    owned = dofs.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dofs, relevant);
    make_constraints();

    // On one process the pattern has no row set: deal.II's PETSc matrix
    // reinit calls DynamicSparsityPattern::begin(row) about 16 times per
    // row, and with a row set each call searches the IndexSet.
    const bool serial = Utilities::MPI::n_mpi_processes(comm) == 1;
    DynamicSparsityPattern dsp = serial ?
                                   DynamicSparsityPattern(relevant.size()) :
                                   DynamicSparsityPattern(relevant);
    DoFTools::make_sparsity_pattern(dofs, dsp, zero_constraints, false);
    if (!serial)
      SparsityTools::distribute_sparsity_pattern(dsp, owned, comm, relevant);
    if (serial)
      make_serial_matrix(dsp);
    else
      system_matrix.reinit(owned, owned, dsp, comm);
    system_rhs.reinit(owned, comm);
    direct_solver.reset();
    dual.clear();
    cell_quadrature = CellQuadrature();
    direct_assembly = DirectAssembly();
    if (!keep_solution)
      {
        u.reinit(owned, comm);
        u = 0.;
        value_constraints.distribute(u);
        u_ghosted.reinit(owned, relevant, comm);
        u_ghosted = u;
      }
  }

  void AntiplaneSolver::make_serial_matrix(const DynamicSparsityPattern &dsp)
  {
    // deal.II's reinit hands PETSc the pattern row by row
    // (MatMPIAIJSetPreallocationCSR inserts every entry through
    // MatSetValues, then assembles); here PETSc takes the compressed rows
    // as they are. The handle system_matrix wraps is kept and its contents
    // replaced (MatHeaderReplace), so that deal.II's object stays valid.
    const std::size_t n = dsp.n_rows();
    SerialStorage next;
    next.rows.resize(n + 1);
    next.columns.resize(dsp.n_nonzero_elements());
    std::size_t k = 0;
    for (std::size_t row = 0; row < n; ++row)
      {
        next.rows[row] = k;
        // the rows of a DynamicSparsityPattern are kept sorted
        const std::size_t length = dsp.row_length(row);
        for (std::size_t e = 0; e < length; ++e)
          next.columns[k++] = dsp.column_number(row, e);
      }
    next.rows[n] = k;
    next.values.assign(k, 0.);
    next.off_rows.assign(n + 1, 0);
    // PETSc reads these pointers even for an empty block
    next.off_columns.assign(1, 0);
    next.off_values.assign(1, 0.);
    Mat A;
    check_petsc(MatCreateMPIAIJWithSplitArrays(
                  comm, n, n, n, n, next.rows.data(), next.columns.data(),
                  next.values.data(), next.off_rows.data(),
                  next.off_columns.data(), next.off_values.data(), &A),
                "MatCreateMPIAIJWithSplitArrays");
    // an entry outside the pattern is an error, as with deal.II's reinit
    check_petsc(MatSetOption(A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE),
                "MatSetOption");
    check_petsc(MatHeaderReplace(system_matrix.petsc_matrix(), &A),
                "MatHeaderReplace");
    // the former matrix's arrays are no longer referenced
    std::swap(serial_storage, next);
  }

  void AntiplaneSolver::update_ghosts()
  {
    u_ghosted = u;
  }

  const AntiplaneSolver::CellQuadrature &AntiplaneSolver::quadrature() const
  {
    CellQuadrature &c = cell_quadrature;
    if (c.ready())
      return c;
    const QGauss<2> quad(fe.degree + 1);
    c.n_q = quad.size();
    c.n_dofs = fe.n_dofs_per_cell();
    c.shape_values.resize(c.n_q * c.n_dofs);
    c.reference_gradients.resize(c.n_q * c.n_dofs);
    for (unsigned int q = 0; q < c.n_q; ++q)
      for (unsigned int i = 0; i < c.n_dofs; ++i)
        {
          c.shape_values[q * c.n_dofs + i] = fe.shape_value(i, quad.point(q));
          c.reference_gradients[q * c.n_dofs + i] =
            fe.shape_grad(i, quad.point(q));
        }
    const std::size_t n = tria.n_active_cells() * c.n_q;
    c.jxw.assign(n, 0.);
    c.inverse_jacobian.assign(n, Tensor<2, 2>());
    // the positions only where a source term is integrated
    if (source)
      c.points.assign(n, Point<2>());
    // local indices: owned first, then the ghosts in increasing order
    const IndexSet ghosts = [&] {
      IndexSet g = relevant;
      g.subtract_set(owned);
      return g;
    }();
    const auto local_of = [&](const types::global_dof_index i) {
      return static_cast<unsigned int>(
        owned.is_element(i) ? owned.index_within_set(i) :
                              owned.n_elements() + ghosts.index_within_set(i));
    };
    c.local_index.assign(tria.n_active_cells() * c.n_dofs, 0);
    std::vector<types::global_dof_index> cell_dofs(c.n_dofs);
    FEValues<2> fev(map, fe, quad,
                    update_JxW_values | update_inverse_jacobians |
                      (source ? update_quadrature_points : update_default));
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fev.reinit(cell);
          cell->get_dof_indices(cell_dofs);
          for (unsigned int i = 0; i < c.n_dofs; ++i)
            c.local_index[cell->active_cell_index() * c.n_dofs + i] =
              local_of(cell_dofs[i]);
          const std::size_t base = cell->active_cell_index() * c.n_q;
          for (unsigned int q = 0; q < c.n_q; ++q)
            {
              c.jxw[base + q] = fev.JxW(q);
              if (source)
                c.points[base + q] = fev.quadrature_point(q);
              for (unsigned int a = 0; a < 2; ++a)
                for (unsigned int b = 0; b < 2; ++b)
                  c.inverse_jacobian[base + q][a][b] =
                    fev.inverse_jacobian(q)[a][b];
            }
        }
    return c;
  }

  AntiplaneSolver::LocalValues::LocalValues(const LA::MPI::Vector &v,
                                            const std::size_t n_relevant)
    : global(v)
  {
    check_petsc(VecGhostGetLocalForm(global, &local), "VecGhostGetLocalForm");
    // a vector without ghosts has no local form: its own array is it
    PetscInt length = 0;
    check_petsc(VecGetLocalSize(local ? local : global, &length),
                "VecGetLocalSize");
    if (static_cast<std::size_t>(length) != n_relevant)
      {
        if (local)
          VecGhostRestoreLocalForm(global, &local);
        throw std::logic_error("AntiplaneSolver: a vector without the "
                               "relevant ghost entries was read per cell");
      }
    check_petsc(VecGetArrayRead(local ? local : global, &values),
                "VecGetArrayRead");
  }

  AntiplaneSolver::LocalValues::~LocalValues()
  {
    VecRestoreArrayRead(local ? local : global, &values);
    if (local)
      VecGhostRestoreLocalForm(global, &local);
  }

  void AntiplaneSolver::cell_gradients(
    const LocalValues &v,
    const DoFHandler<2>::active_cell_iterator &cell,
    Vector<double> &local,
    std::vector<Tensor<1, 2>> &grads) const
  {
    const CellQuadrature &c = quadrature();
    const unsigned int *index =
      &c.local_index[cell->active_cell_index() * c.n_dofs];
    const double *values = v.data();
    for (unsigned int i = 0; i < c.n_dofs; ++i)
      local[i] = values[index[i]];
    const std::size_t base = cell->active_cell_index() * c.n_q;
    for (unsigned int q = 0; q < c.n_q; ++q)
      {
        // reference gradient, then d/dx = (d xi / d x)^T d/dxi
        Tensor<1, 2> g;
        const Tensor<1, 2> *rg = &c.reference_gradients[q * c.n_dofs];
        for (unsigned int i = 0; i < c.n_dofs; ++i)
          g += local[i] * rg[i];
        grads[q] = g * c.inverse_jacobian[base + q];
      }
  }

  AntiplaneSolver::CellScratch::CellScratch(const unsigned int n,
                                            const unsigned int nq)
    : matrix(n, n)
    , rhs(n)
    , local(n)
    , dof_indices(n)
    , grads(nq)
  {}

  Mat AntiplaneSolver::sequential_block()
  {
    Mat A = system_matrix.petsc_matrix(), block = A;
    PetscBool is_mpi = PETSC_FALSE;
    check_petsc(PetscObjectTypeCompare(reinterpret_cast<PetscObject>(A),
                                       MATMPIAIJ, &is_mpi),
                "PetscObjectTypeCompare");
    if (is_mpi)
      {
        Mat off;
        const PetscInt *colmap;
        check_petsc(MatMPIAIJGetSeqAIJ(A, &block, &off, &colmap),
                    "MatMPIAIJGetSeqAIJ");
      }
    return block;
  }

  void AntiplaneSolver::build_direct_assembly(Mat block)
  {
    const unsigned int n = quadrature().n_dofs;
    const std::size_t n2 = std::size_t(n) * n;
    std::vector<types::global_dof_index> local_dofs(n);
    DirectAssembly &da = direct_assembly;
    da.kind.assign(tria.n_active_cells(), DirectAssembly::general);
    da.positions.assign(tria.n_active_cells() * n2, -1);
    da.first.assign(tria.n_active_cells() * (n + 1), 0);
    da.expansion_start.assign(tria.n_active_cells() + 1, 0);
    da.matrix_start.assign(tria.n_active_cells() + 1, 0);
    da.diagonal_start.assign(tria.n_active_cells() + 1, 0);
    PetscInt rows = 0;
    const PetscInt *ia = nullptr, *ja = nullptr;
    PetscBool done = PETSC_FALSE;
    check_petsc(MatGetRowIJ(block, 0, PETSC_FALSE, PETSC_FALSE, &rows, &ia,
                            &ja, &done),
                "MatGetRowIJ");
    const auto position = [&](const PetscInt row, const PetscInt col) {
      const PetscInt *k = std::lower_bound(ja + ia[row], ja + ia[row + 1], col);
      AssertThrow(k != ja + ia[row + 1] && *k == col, ExcInternalError());
      return static_cast<PetscInt>(k - ja);
    };
    for (const auto &cell : dofs.active_cell_iterators())
      {
        const unsigned int index = cell->active_cell_index();
        if (done && cell->is_locally_owned())
          {
            cell->get_dof_indices(local_dofs);
            const bool constrained =
              std::any_of(local_dofs.begin(), local_dofs.end(),
                          [&](const auto i) {
                            return zero_constraints.is_constrained(i);
                          });
            if (!constrained)
              {
                da.kind[index] = DirectAssembly::plain;
                PetscInt *pos = &da.positions[index * n2];
                for (unsigned int i = 0; i < n; ++i)
                  for (unsigned int j = 0; j < n; ++j)
                    pos[i * n + j] = position(local_dofs[i], local_dofs[j]);
              }
            else
              {
                da.kind[index] = DirectAssembly::constrained;
                const std::size_t e0 = da.rows.size();
                unsigned short *first = &da.first[index * (n + 1)];
                for (unsigned int i = 0; i < n; ++i)
                  {
                    const auto g = local_dofs[i];
                    first[i] = da.rows.size() - e0;
                    if (const auto *line =
                          zero_constraints.get_constraint_entries(g))
                      {
                        for (const auto &[k, w] : *line)
                          {
                            da.rows.push_back(k);
                            da.weights.push_back(w);
                          }
                        da.diagonal.push_back(
                          {position(g, g), static_cast<unsigned short>(i)});
                      }
                    else
                      {
                        da.rows.push_back(g);
                        da.weights.push_back(1.);
                      }
                  }
                AssertThrow(da.rows.size() - e0 <= 65535, ExcInternalError());
                first[n] = da.rows.size() - e0;
                for (unsigned int i = 0; i < n; ++i)
                  for (unsigned int a = first[i]; a < first[i + 1]; ++a)
                    for (unsigned int j = 0; j < n; ++j)
                      for (unsigned int b = first[j]; b < first[j + 1]; ++b)
                        da.matrix_positions.push_back(
                          position(da.rows[e0 + a], da.rows[e0 + b]));
              }
          }
        da.expansion_start[index + 1] = da.rows.size();
        da.matrix_start[index + 1] = da.matrix_positions.size();
        da.diagonal_start[index + 1] = da.diagonal.size();
      }
    if (done)
      check_petsc(MatRestoreRowIJ(block, 0, PETSC_FALSE, PETSC_FALSE, &rows,
                                  &ia, &ja, &done),
                  "MatRestoreRowIJ");
  }

  void AntiplaneSolver::cell_residual_and_tangent(
    const LocalValues &u_values,
    const DoFHandler<2>::active_cell_iterator &cell,
    const double eps,
    const bool use_dual,
    CellScratch &scratch) const
  {
    const CellQuadrature &c = quadrature();
    const unsigned int n = c.n_dofs, nq = c.n_q;
    const double p = params.loading.pressure;
    FullMatrix<double> &cell_matrix = scratch.matrix;
    Vector<double> &cell_rhs = scratch.rhs;
    std::vector<Tensor<1, 2>> &grads = scratch.grads;
    cell_gradients(u_values, cell, scratch.local, grads);
    const std::size_t base = cell->active_cell_index() * nq;
    const auto &law = phi[cell->material_id() == 2 ? 1 : 0];
    cell_matrix = 0.;
    cell_rhs = 0.;
    for (unsigned int q = 0; q < nq; ++q)
      {
        const PointwiseLaw L = evaluate(law, grads[q], eps);
        const double jxw = c.jxw[base + q];
        const double w = p * jxw;
        const double fq = source ? source->value(c.points[base + q]) : 0.;
        // Tangent p [Phi'/s (I - a b^T / s) + Phi'' g g^T / s^2]:
        // primal a = b = g / s; primal-dual a, b = w, g / s
        // symmetrised.
        const Tensor<1, 2> gs = grads[q] / L.s;
        const Tensor<1, 2> wq = use_dual ? dual[base + q] : gs;
        const double d2 = law.second_derivative(L.s) / (L.s * L.s);
        // The 2x2 tangent K at this point, then K_ij = gi . K gj with
        // gi = T^T ri (T = d xi / d x, ri the reference gradient):
        // K_ij = ri . (T K T^T) rj.
        const Tensor<2, 2> K =
          w * (L.dphi_over_s *
                 (unit_symmetric_tensor<2>() -
                  0.5 * (outer_product(wq, gs) + outer_product(gs, wq))) +
               d2 * outer_product(grads[q], grads[q]));
        const Tensor<2, 2> &T = c.inverse_jacobian[base + q];
        const Tensor<2, 2> Kr = T * K * transpose(T);
        // the residual's p Phi'/s g . gj = (T g) . rj
        const Tensor<1, 2> rr = (w * L.dphi_over_s) * (T * grads[q]);
        const Tensor<1, 2> *rg = &c.reference_gradients[q * n];
        const double *sv = &c.shape_values[q * n];
        for (unsigned int j = 0; j < n; ++j)
          {
            const Tensor<1, 2> Kgj = Kr * rg[j];
            // K is symmetric: fill the upper triangle only
            for (unsigned int i = 0; i <= j; ++i)
              cell_matrix(i, j) += rg[i] * Kgj;
            cell_rhs(j) -= rr * rg[j];
            if (source)
              cell_rhs(j) += fq * sv[j] * jxw;
          }
      }
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = j + 1; i < n; ++i)
        cell_matrix(i, j) = cell_matrix(j, i);
  }

  void AntiplaneSolver::add_plain_cell(const unsigned int index,
                                       const CellScratch &scratch,
                                       PetscScalar *a,
                                       PetscScalar *b) const
  {
    const CellQuadrature &c = quadrature();
    const unsigned int n = c.n_dofs;
    const std::size_t n2 = std::size_t(n) * n;
    const FullMatrix<double> &cell_matrix = scratch.matrix;
    const Vector<double> &cell_rhs = scratch.rhs;
    // on one process the local index is the global one
    const PetscInt *pos = &direct_assembly.positions[index * n2];
    const unsigned int *row = &c.local_index[index * n];
    for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int j = 0; j < n; ++j)
          a[pos[i * n + j]] += cell_matrix(i, j);
        b[row[i]] += cell_rhs(i);
      }
  }

  void AntiplaneSolver::add_constrained_cell(const unsigned int index,
                                             const CellScratch &scratch,
                                             PetscScalar *a,
                                             PetscScalar *b) const
  {
    // the constrained cell as distribute_local_to_global condenses it
    // (homogeneous constraints): C^T K C and C^T r, and on the diagonal of
    // each constrained row |K_ii|, or the mean of |K_jj| where K_ii is 0
    const DirectAssembly &da = direct_assembly;
    const unsigned int n = quadrature().n_dofs;
    const FullMatrix<double> &cell_matrix = scratch.matrix;
    const Vector<double> &cell_rhs = scratch.rhs;
    const unsigned short *first = &da.first[index * (n + 1)];
    const std::size_t e0 = da.expansion_start[index];
    const PetscInt *rows = &da.rows[e0];
    const double *weights = &da.weights[e0];
    const PetscInt *pos = &da.matrix_positions[da.matrix_start[index]];
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int e = first[i]; e < first[i + 1]; ++e)
        {
          const double wi = weights[e];
          b[rows[e]] += wi * cell_rhs(i);
          for (unsigned int j = 0; j < n; ++j)
            {
              const double kij = wi * cell_matrix(i, j);
              for (unsigned int f = first[j]; f < first[j + 1]; ++f)
                a[*pos++] += kij * weights[f];
            }
        }
    double mean = 0.;
    for (unsigned int i = 0; i < n; ++i)
      mean += std::abs(cell_matrix(i, i));
    mean /= n;
    if (mean == 0.)
      mean = cell_matrix.l1_norm() / n;
    if (mean == 0.)
      mean = 1.;
    for (std::size_t e = da.diagonal_start[index];
         e < da.diagonal_start[index + 1]; ++e)
      {
        const auto &d = da.diagonal[e];
        const double kii = std::abs(cell_matrix(d.i, d.i));
        a[d.position] += kii != 0. ? kii : mean;
      }
  }

  void AntiplaneSolver::assemble_system(const double eps)
  {
    TimerOutput::Scope scope(timer, "assembly");
    system_matrix = 0.;
    system_rhs = 0.;
    const CellQuadrature &c = quadrature();
    CellScratch scratch(c.n_dofs, c.n_q);
    const bool use_dual = !dual.empty();

    // On one process the matrix is one sequential block whose value array
    // takes every cell's entries directly (direct_assembly); on several,
    // and where PETSc gives no row structure, the cells go through the
    // constraints.
    const bool serial =
      direct_assembly_on && Utilities::MPI::n_mpi_processes(comm) == 1;
    const Mat block = serial ? sequential_block() : nullptr;
    if (serial && direct_assembly.kind.empty())
      build_direct_assembly(block);
    const auto direct = [&](const auto &cell) {
      return serial && direct_assembly.kind[cell->active_cell_index()] !=
                         DirectAssembly::general;
    };

    // Each cell's matrix and vector, added straight into the value arrays
    // @p a, @p b where they are given, through deal.II where not.
    const LocalValues u_values(u_ghosted, relevant.n_elements());
    const auto assemble_cell =
      [&](const auto &cell, PetscScalar *a, PetscScalar *b) {
        cell_residual_and_tangent(u_values, cell, eps, use_dual, scratch);
        const unsigned int index = cell->active_cell_index();
        if (a && direct_assembly.kind[index] == DirectAssembly::plain)
          add_plain_cell(index, scratch, a, b);
        else if (a)
          add_constrained_cell(index, scratch, a, b);
        else
          {
            cell->get_dof_indices(scratch.dof_indices);
            zero_constraints.distribute_local_to_global(scratch.matrix,
                                                        scratch.rhs,
                                                        scratch.dof_indices,
                                                        system_matrix,
                                                        system_rhs);
          }
      };

    if (serial)
      {
        PetscScalar *a = nullptr, *b = nullptr;
        check_petsc(MatSeqAIJGetArray(block, &a), "MatSeqAIJGetArray");
        check_petsc(VecGetArray(system_rhs, &b), "VecGetArray");
        for (const auto &cell : dofs.active_cell_iterators())
          if (cell->is_locally_owned() && direct(cell))
            assemble_cell(cell, a, b);
        check_petsc(VecRestoreArray(system_rhs, &b), "VecRestoreArray");
        check_petsc(MatSeqAIJRestoreArray(block, &a),
                    "MatSeqAIJRestoreArray");
      }
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned() && !direct(cell))
        assemble_cell(cell, nullptr, nullptr);
    system_matrix.compress(VectorOperation::add);
    system_rhs.compress(VectorOperation::add);
  }

  void AntiplaneSolver::initialise_dual(const double eps)
  {
    const unsigned int nq = quadrature().n_q;
    Vector<double> local(fe.n_dofs_per_cell());
    std::vector<Tensor<1, 2>> grads(nq);
    dual.assign(tria.n_active_cells() * nq, Tensor<1, 2>());
    const LocalValues u_values(u_ghosted, relevant.n_elements());
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell_gradients(u_values, cell, local, grads);
          for (unsigned int q = 0; q < nq; ++q)
            dual[cell->active_cell_index() * nq + q] =
              grads[q] / std::sqrt(grads[q].norm_square() + eps * eps);
        }
  }

  void AntiplaneSolver::update_dual(const LA::MPI::Vector &delta,
                                    const double eps)
  {
    const unsigned int nq = quadrature().n_q;
    Vector<double> local(fe.n_dofs_per_cell());
    std::vector<Tensor<1, 2>> grads(nq), dgrads(nq);
    const LocalValues u_values(u_ghosted, relevant.n_elements()),
      delta_values(delta, relevant.n_elements());
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell_gradients(u_values, cell, local, grads);
          cell_gradients(delta_values, cell, local, dgrads);
          for (unsigned int q = 0; q < nq; ++q)
            {
              Tensor<1, 2> &w = dual[cell->active_cell_index() * nq + q];
              const Tensor<1, 2> &g = grads[q];
              const double s = std::sqrt(g.norm_square() + eps * eps);
              // linearisation of s w - grad u = 0
              const Tensor<1, 2> dw =
                (dgrads[q] - w * (g * dgrads[q]) / s) / s - (w - g / s);
              // largest t with |w + t dw| <= 1, shortened by 1 %
              double t = 1.;
              const double a = dw.norm_square(), b = w * dw,
                           c = w.norm_square() - 1.;
              if (a > 0.)
                {
                  const double tmax =
                    (-b + std::sqrt(std::max(b * b - a * c, 0.))) / a;
                  t = std::min(1., 0.99 * tmax);
                }
              w += t * dw;
            }
        }
  }

  double AntiplaneSolver::energy(const LA::MPI::Vector &v,
                                 const double eps,
                                 const bool with_source) const
  {
    TimerOutput::Scope scope(timer, "energy");
    const bool work = with_source && source;
    const CellQuadrature &c = quadrature();
    const unsigned int nq = c.n_q, n = c.n_dofs;
    Vector<double> local(n);
    std::vector<Tensor<1, 2>> grads(nq);
    const double p = params.loading.pressure;
    double sum = 0.;
    const LocalValues values(v, relevant.n_elements());
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell_gradients(values, cell, local, grads);
          const std::size_t base = cell->active_cell_index() * nq;
          const auto &law = phi[cell->material_id() == 2 ? 1 : 0];
          for (unsigned int q = 0; q < nq; ++q)
            {
              const double s = std::sqrt(grads[q].norm_square() + eps * eps);
              sum += p * law.value(s) * c.jxw[base + q];
              if (work)
                {
                  double value = 0.;
                  for (unsigned int i = 0; i < n; ++i)
                    value += local[i] * c.shape_values[q * n + i];
                  sum -= source->value(c.points[base + q]) * value *
                         c.jxw[base + q];
                }
            }
        }
    return Utilities::MPI::sum(sum, comm);
  }

  double AntiplaneSolver::l1_error() const
  {
    return continuum::l1_error(velocity_field(), exact, params.loading.wall_speed);
  }

  double AntiplaneSolver::dissipation() const
  {
    return energy(u_ghosted, 0., false);
  }


  AntiplaneSolver::DirectSolver::DirectSolver(MPI_Comm comm)
  {
    // A user's PETSC_OPTIONS take precedence (KSPSetFromOptions below).
    const auto default_option = [](const char *name, const char *value) {
      PetscBool set = PETSC_FALSE;
      PetscOptionsHasName(nullptr, nullptr, name, &set);
      if (!set)
        PetscOptionsSetValue(nullptr, name, value);
    };
    // Approximate minimum degree ordering: measured 2.7 times faster than
    // MUMPS's default (METIS) on these 2D meshes.
    default_option("-mat_mumps_icntl_7", "0");
    // No scaling: MUMPS's default computes one on every factorisation, 5
    // to 6 % of the linear solves' time here. The tangent is symmetric
    // positive definite, and without the scaling MUMPS's symmetric LDL^T
    // (PETSc's Cholesky of a matrix not flagged SPD) still takes every
    // pivot in the analysis's order: no delayed, no 2x2 and no negative
    // pivots in any factorisation of three scenes of 45 to 63 (MUMPS's
    // statistics, continuum/README.md, 'Linear solver').
    default_option("-mat_mumps_icntl_8", "0");
    check_petsc(KSPCreate(comm, &ksp), "KSPCreate");
    check_petsc(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
    PC pc;
    check_petsc(KSPGetPC(ksp, &pc), "KSPGetPC");
    check_petsc(PCSetType(pc, PCCHOLESKY), "PCSetType");
    check_petsc(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS),
                "PCFactorSetMatSolverType");
    check_petsc(KSPSetFromOptions(ksp), "KSPSetFromOptions");
  }

  AntiplaneSolver::DirectSolver::~DirectSolver()
  {
    KSPDestroy(&ksp);
  }

  void AntiplaneSolver::DirectSolver::solve(const LA::MPI::SparseMatrix &A,
                                            LA::MPI::Vector &x,
                                            const LA::MPI::Vector &b)
  {
    // Same Mat object and nonzero pattern each call: PCSetUp reuses the
    // symbolic factorisation and refactors numerically.
    check_petsc(KSPSetOperators(ksp, A, A), "KSPSetOperators");
    check_petsc(KSPSolve(ksp, b, x), "KSPSolve");
    KSPConvergedReason reason;
    check_petsc(KSPGetConvergedReason(ksp, &reason), "KSPGetConvergedReason");
    if (reason < 0)
      throw std::runtime_error(std::string("MUMPS factorisation or solve "
                                           "failed (KSP reason ") +
                               KSPConvergedReasons[reason] + ")");
  }

  namespace
  {
    /// Throw unless the Newton step is a descent direction of D_eps: its
    /// decrement @p lambda2 = -R . delta finite and not negative beyond
    /// round-off of the energy @p E (eps @p eps_vr in units of V/R).
    void check_descent(const double lambda2, const double E, const double eps_vr)
    {
      if (!std::isfinite(lambda2) || lambda2 < -1e-12 * std::abs(E))
        throw NumericalFailure(
          "Newton: the direction is not a descent direction (decrement " +
          std::to_string(lambda2) + ") at eps = " + std::to_string(eps_vr) +
          " V/R.");
    }

    /// The convergence test: the Newton decrement lambda^2/2 (the
    /// predicted decrease of D_eps) at most @p tol times @p scale.
    bool newton_converged(const double lambda2,
                          const double tol,
                          const double scale)
    {
      return 0.5 * lambda2 <= tol * scale;
    }

    /// One Newton iteration's progress line (verbosity 1).
    void print_newton_step(const ConditionalOStream &out,
                           const unsigned int it,
                           const double residual,
                           const double lambda2,
                           const double t,
                           const bool line_searched)
    {
      out << "      Newton " << std::setw(2) << it << "  |R| = "
          << std::scientific << std::setprecision(3) << residual
          << "  decrement = " << 0.5 * lambda2
          << "  step = " << std::defaultfloat << std::setprecision(4) << t
          << (line_searched ? " (line search)" : "") << std::endl;
    }
  } // namespace

  double AntiplaneSolver::decrement_scale() const
  {
    // the largest friction the law can reach
    const auto largest = [](const rheology::DissipationPotential &law) {
      return law.rate_independent() ?
               law.friction_law().static_friction() :
               law.friction_law().dense_flow_friction();
    };
    const double mu_max = std::max(largest(phi[0]), largest(phi[1]));
    return params.loading.pressure * mu_max * params.loading.wall_speed *
           params.geometry.radius;
  }

  void AntiplaneSolver::solve_linear_system(LA::MPI::Vector &delta,
                                            const double eps,
                                            const unsigned int it,
                                            const double residual)
  {
    SolverControl control(10000, 1e-12 * residual);
    delta = 0.;
    TimerOutput::Scope linear_scope(timer, "linear solve");
    try
      {
        if (params.solver.linear_solver == "direct")
          {
            if (!direct_solver)
              direct_solver = std::make_unique<DirectSolver>(comm);
            direct_solver->solve(system_matrix, delta, system_rhs);
          }
        else
          {
            PETScWrappers::SolverCG solver(control, comm);
            PETScWrappers::PreconditionBoomerAMG::AdditionalData data;
            data.symmetric_operator = true;
            PETScWrappers::PreconditionBoomerAMG amg(system_matrix, data);
            solver.solve(system_matrix, delta, system_rhs, amg);
          }
      }
    catch (const std::exception &e)
      {
        // every process fails in the same collective solve
        throw NumericalFailure(
          "Newton: the linear solver failed at eps = " +
          std::to_string(eps / rate_scale) + " V/R (iteration " +
          std::to_string(it) + "): " + e.what() +
          " Fix: Nonlinear solver/Linear solver = direct.");
      }
    zero_constraints.distribute(delta);
  }

  AntiplaneSolver::LineSearchStep
  AntiplaneSolver::line_search(const LA::MPI::Vector &delta,
                               const double E,
                               const double lambda2,
                               const double eps,
                               const unsigned int it,
                               LA::MPI::Vector &trial,
                               LA::MPI::Vector &trial_ghosted) const
  {
    const SolverParameters &sp = params.solver;
    // Backtracking Armijo line search on D_eps with safeguarded quadratic
    // interpolation; a step that had to be shortened is then lengthened
    // while D_eps keeps falling (D_eps is convex along the line, so this
    // approaches the exact line minimum).
    const auto energy_at = [&](const double step) {
      trial = u;
      trial.add(step, delta);
      trial_ghosted = trial;
      return energy(trial_ghosted, eps);
    };
    double t = 1., E_trial = energy_at(t);
    unsigned int backtracks = 0;
    while (!(std::isfinite(E_trial) && E_trial <= E - sp.armijo * t * lambda2))
      {
        // Below round-off the energy cannot decide; the decrement can.
        if (0.5 * lambda2 <= 1e-13 * std::abs(E) && std::isfinite(E_trial))
          break;
        const double slope = -lambda2;
        const double t_new =
          std::isfinite(E_trial) ?
            -slope * t * t / (2. * (E_trial - E - slope * t)) :
            0.1 * t;
        t = std::clamp(t_new, 0.1 * t, 0.5 * t);
        ++backtracks;
        if (t < sp.min_step)
          {
            std::ostringstream msg;
            msg << "Newton: the line search found no decrease down to "
                   "step length "
                << sp.min_step << " at eps = " << eps / rate_scale
                << " V/R (iteration " << it << ", decrement "
                << 0.5 * lambda2 << "). Fix: raise Nonlinear "
                   "solver/Final regularisation or lower Regularisation "
                   "reduction.";
            throw NumericalFailure(msg.str());
          }
        E_trial = energy_at(t);
        if (params.output.verbosity >= 2)
          pcout << "        line search: step " << t << ", D_eps - D = "
                << E_trial - E << std::endl;
      }
    while (backtracks > 0 && t < 0.5)
      {
        const double E_longer = energy_at(2. * t);
        if (!(E_longer < E_trial))
          break;
        t *= 2.;
        E_trial = E_longer;
      }
    return {t, E_trial, backtracks};
  }

  NewtonReport AntiplaneSolver::solve_newton(const double eps,
                                             const double tolerance)
  {
    const SolverParameters &sp = params.solver;
    const double tol = tolerance > 0. ? tolerance : sp.tolerance;
    const double scale = decrement_scale();
    NewtonReport report;
    report.eps = eps;

    LA::MPI::Vector delta(owned, comm), trial(owned, comm);
    LA::MPI::Vector trial_ghosted(owned, relevant, comm);
    const bool primal_dual = sp.newton_variant == "primal-dual";
    if (primal_dual && dual.empty())
      initialise_dual(eps);
    double E = energy(u_ghosted, eps);
    for (unsigned int it = 1; it <= sp.max_iterations; ++it)
      {
        assemble_system(eps);
        report.residual = system_rhs.l2_norm();
        if (!std::isfinite(report.residual))
          throw NumericalFailure("Newton: the residual is not finite at eps = " +
                                 std::to_string(eps / rate_scale) + " V/R.");

        solve_linear_system(delta, eps, it, report.residual);

        // Newton decrement: lambda^2 = -R . delta = predicted decrease x 2.
        const double lambda2 = system_rhs * delta;
        report.decrement = 0.5 * lambda2;
        report.iterations = it;
        check_descent(lambda2, E, eps / rate_scale);

        const LineSearchStep step =
          line_search(delta, E, lambda2, eps, it, trial, trial_ghosted);
        if (primal_dual)
          {
            trial_ghosted = delta;
            update_dual(trial_ghosted, eps);
          }
        u.add(step.length, delta);
        u_ghosted = u;
        E = step.energy;
        if (params.output.verbosity >= 1)
          print_newton_step(pcout, it, report.residual, lambda2, step.length,
                            step.backtracks > 0);
        if (newton_converged(lambda2, tol, scale))
          return report;
      }
    std::ostringstream msg;
    msg << "Newton did not converge in " << sp.max_iterations
        << " iterations at eps = " << eps / rate_scale
        << " V/R (last decrement " << report.decrement << ", tolerance "
        << tol * scale
        << "). Fix: raise Nonlinear solver/Maximum Newton iterations or "
           "lower Regularisation reduction.";
    throw NumericalFailure(msg.str());
  }

  unsigned int AntiplaneSolver::solve_continuation(const double eps_first,
                                                   const double eps_final,
                                                   const double final_tolerance)
  {
    unsigned int iterations = 0;
    double eps = eps_first;
    unsigned int step = 0;
    while (true)
      {
        ++step;
        pcout << "    continuation step " << step << ": eps = " << eps
              << " V/R" << std::endl;
        const bool last = eps <= eps_final * (1. + 1e-12);
        iterations +=
          solve_newton(eps * rate_scale,
                       last ? final_tolerance :
                              params.solver.intermediate_tolerance)
            .iterations;
        if (last)
          break;
        eps = std::max(eps * params.solver.regularisation_reduction, eps_final);
      }
    return iterations;
  }

  std::pair<double, double>
  AntiplaneSolver::errors_against(const Function<2> &exact) const
  {
    Vector<float> cellwise(tria.n_active_cells());
    VectorTools::integrate_difference(map, dofs, u_ghosted, exact, cellwise,
                                      QGauss<2>(fe.degree + 2),
                                      VectorTools::L2_norm);
    const double l2 = VectorTools::compute_global_error(tria, cellwise,
                                                        VectorTools::L2_norm);
    VectorTools::integrate_difference(map, dofs, u_ghosted, exact, cellwise,
                                      QGauss<2>(fe.degree + 2),
                                      VectorTools::H1_seminorm);
    const double h1 = VectorTools::compute_global_error(
      tria, cellwise, VectorTools::H1_seminorm);
    return {l2, h1};
  }

  unsigned int AntiplaneSolver::n_active_cells() const
  {
    return tria.n_global_active_cells();
  }

  types::global_dof_index AntiplaneSolver::n_dofs() const
  {
    return dofs.n_dofs();
  }

  double AntiplaneSolver::min_cell_size() const
  {
    return continuum::min_cell_size(tria);
  }

  void AntiplaneSolver::setup_initial_mesh()
  {
    {
      TimerOutput::Scope scope(timer, "mesh generation");
      make_mesh();
      refine_globally(params.refinement.initial_refinements);
    }
    setup_system();
  }

  void AntiplaneSolver::refine_for_cycle(const unsigned int cycle)
  {
    TimerOutput::Scope scope(timer, "adaptive refinement");
    const unsigned int min_level = params.refinement.initial_refinements;
    adapt_mesh(min_level + cycle, min_level, params.refinement.uniform);
  }

  unsigned int AntiplaneSolver::solve_on_current_mesh(const bool initial)
  {
    // Every mesh's solve at the final eps goes to the final tolerance: its
    // zone decides which cells the next refinement takes, and a solve
    // stopped early leaves the zone where it was on the coarser mesh. (With
    // the dual variable carried through the refinement the decrement is
    // small from the first iteration on, so the intermediate tolerance
    // stopped after 1 to 3 iterations and the refinement study's angle
    // errors stalled.)
    const double tol = params.solver.tolerance;
    return initial ?
             solve_continuation(params.solver.initial_regularisation,
                                params.solver.final_regularisation,
                                tol) :
             solve_newton(params.solver.final_regularisation * rate_scale, tol)
               .iterations;
  }

  std::vector<CycleRecord> AntiplaneSolver::run()
  {
    return run_cycles(*this);
  }
} // namespace shearzone::continuum
