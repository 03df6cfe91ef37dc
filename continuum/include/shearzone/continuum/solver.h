#pragma once
/**
 * @file solver.h
 * Steady antiplane shear of a mu(I) material on the split-cylinder disk.
 *
 * The steady velocity u minimises the dissipation
 *   D_eps[u] = integral of p Phi_m(s_eps(grad u)) dA,
 *   s_eps(g) = sqrt(|g|^2 + eps^2),
 * with Phi_m the dissipation potential of the material m of each cell
 * (rheology::DissipationPotential; Phi = mu_s gamma in the quasi-static
 * limit), u = +V/2 on the upper wall half and -V/2 on the lower one. The
 * regularisation eps (a shear rate) makes D_eps smooth; it is reduced by
 * continuation. Each eps is solved by Newton's method on the Euler-Lagrange
 * equations with a backtracking Armijo line search on D_eps (a convex
 * functional, so every Newton direction is a descent direction). After the
 * continuation on the initial mesh, adaptive cycles refine the zone (cells
 * over which u varies) plus buffer layers, coarsen the rigid blocks, and
 * solve again at the final eps.
 *
 * Linear algebra is PETSc on a parallel::distributed::Triangulation, so any
 * number of MPI processes gives the same answer.
 */

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/timer.h>

#include <deal.II/distributed/tria.h>

#include <deal.II/dofs/dof_handler.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/mapping_q.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/generic_linear_algebra.h>
#include <deal.II/lac/vector.h>

#include <petscksp.h>

#include <shearzone/common/errors.h>
#include <shearzone/continuum/parameters.h>
#include <shearzone/continuum/field.h>
#include <shearzone/continuum/zone.h>
#include <shearzone/geometry/split_cylinder.h>

#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

namespace shearzone::continuum
{
  namespace LA = dealii::LinearAlgebraPETSc;

  /// Numerical failure (Newton did not converge, the line search stalled,
  /// a NaN appeared): shearzone::NumericalFailure, reported as a failed
  /// run, never written as a result.
  using shearzone::NumericalFailure;

  /// One Newton solve at fixed eps.
  struct NewtonReport
  {
    double eps = 0.;
    unsigned int iterations = 0;
    double decrement = 0.;
    double residual = 0.;
  };

  /**
   * The continuum solver: the numerical steps of a run (mesh, setup,
   * continuation and Newton solves, refinement, measurement). run() does
   * the whole computation through run_cycles (driver.h), which owns the
   * cycle loop, the stopping rule and the progress lines; the finer
   * functions are public for the driver and the verification tests.
   */
  class AntiplaneSolver
  {
  public:
    AntiplaneSolver(const RunParameters &params, MPI_Comm comm);

    /**
     * Replace the wall data and add a source f (the Euler-Lagrange equation
     * becomes -div(p Phi'(s) grad u / s) = f on every boundary face's
     * Dirichlet data @p boundary_values): the manufactured-solution test.
     */
    void set_manufactured_problem(
      std::shared_ptr<const dealii::Function<2>> boundary_values,
      std::shared_ptr<const dealii::Function<2>> source);

    /// Generate the coarse mesh and refine it globally.
    void make_mesh();
    /// Refine every cell @p times more.
    void refine_globally(unsigned int times);

    /// Distribute DOFs, build constraints, sparsity, vectors; set u to the
    /// wall data (interior 0) unless @p keep_solution.
    void setup_system(bool keep_solution = false);

    /// Continuation over eps on the current mesh, ending at eps_final
    /// (units of V/R) solved to @p final_tolerance (the intermediate eps
    /// to the intermediate tolerance). Returns the total Newton iterations.
    unsigned int solve_continuation(double eps_first,
                                    double eps_final,
                                    double final_tolerance);

    /// Newton's method at fixed eps (physical shear-rate units), to the
    /// relative @p tolerance (Nonlinear solver/Tolerance if negative).
    NewtonReport solve_newton(double eps, double tolerance = -1.);

    /// The system matrix from the pattern on one process, without
    /// entry-by-entry insertion.
    void make_serial_matrix(const dealii::DynamicSparsityPattern &dsp);

    /// Refine the zone and buffer, coarsen the rest, transfer u; with
    /// @p uniform refine every cell instead.
    void adapt_mesh(unsigned int max_level,
                    unsigned int min_level,
                    bool uniform = false);

    /// The full run: continuation, adaptive cycles, measurements
    /// (run_cycles in driver.h).
    std::vector<CycleRecord> run();

    /// The run's first step: generate the coarse mesh, refine it
    /// Initial refinements times, and set up the system on it.
    void setup_initial_mesh();

    /// Adapt the mesh for adaptive cycle @p cycle (1, 2, ...): the zone
    /// refined up to initial refinements + @p cycle levels, the rest
    /// coarsened down to the initial level (every cell refined for Mesh
    /// refinement/Uniform), the solution carried over.
    void refine_for_cycle(unsigned int cycle);

    /// Solve on the current mesh to the final tolerance: the continuation
    /// over eps where @p initial (the first mesh), else Newton at the final
    /// eps from the transferred solution. Returns the Newton iterations.
    unsigned int solve_on_current_mesh(bool initial);

    /**
     * Fill @p rec from the current solution: mesh sizes, dissipation, L1
     * error, the zone on the interface, and by estimate_refraction the
     * extrapolated and reported points and the angle uncertainty, with
     * @p previous the cycle before (nullptr on the first).
     */
    void measure_cycle(CycleRecord &rec, const CycleRecord *previous) const;

    /// Regularised dissipation D_eps[u], minus the work of the source
    /// unless @p with_source is false (eps = 0: the dissipation itself).
    double energy(const LA::MPI::Vector &u_ghosted,
                  double eps,
                  bool with_source = true) const;

    /// Assemble the Jacobian into system_matrix and -residual into
    /// system_rhs at u = current solution.
    void assemble_system(double eps);

    /**
     * Set the dual variable w = grad u / s_eps(grad u) at every quadrature
     * point of the owned cells (the primal-dual Newton variant).
     */
    void initialise_dual(double eps);

    /// Unregularised dissipation integral of p Phi(|grad u|) (W/m).
    double dissipation() const;

    /// Measure refraction point and angles on the interface.
    ZoneMeasurement measure_zone() const;

    /// The velocity u as the measurements of field.h take it.
    ScalarField velocity_field() const { return {dofs, u_ghosted, map, geom}; }

    /// The exact zero-width reference of the scene (static frictions).
    const geometry::ExactPath &exact_reference() const { return exact; }

    /// integral of |u - u_exact| dA / (V R) against the exact reference.
    double l1_error() const;

    /// L2 and H1-seminorm errors against @p exact.
    std::pair<double, double>
    errors_against(const dealii::Function<2> &exact) const;

    /// Sizes.
    unsigned int n_active_cells() const;
    dealii::types::global_dof_index n_dofs() const;
    double min_cell_size() const;

    const geometry::SplitCylinder &geometry() const { return geom; }
    const RunParameters &parameters() const { return params; }
    const dealii::DoFHandler<2> &dof_handler() const { return dofs; }
    const dealii::parallel::distributed::Triangulation<2> &
    triangulation() const
    {
      return tria;
    }
    const dealii::Mapping<2> &mapping() const { return map; }
    /// Ghosted solution.
    const LA::MPI::Vector &solution() const { return u_ghosted; }
    /// Mutable owned solution; call update_ghosts() after changing it.
    LA::MPI::Vector &owned_solution() { return u; }
    void update_ghosts();
    LA::MPI::SparseMatrix &jacobian() { return system_matrix; }
    LA::MPI::Vector &minus_residual() { return system_rhs; }
    const dealii::AffineConstraints<double> &update_constraints() const
    {
      return zero_constraints;
    }
    /// On one process the assembly adds into the PETSc arrays directly
    /// (DirectAssembly); off, every cell goes through deal.II's
    /// distribute_local_to_global, the reference the tests compare with.
    void set_direct_assembly(const bool on) { direct_assembly_on = on; }

    /// Friction law evaluation for a cell of material id m (1 or 2).
    const rheology::DissipationPotential &potential(unsigned int m) const
    {
      return phi[m - 1];
    }

    /// Output stream that prints on the first process only.
    dealii::ConditionalOStream pcout;

    /// Wall time per section (assembly, linear solve, line search, ...).
    mutable dealii::TimerOutput timer;

  private:
    RunParameters params;
    MPI_Comm comm;
    geometry::SplitCylinder geom;
    geometry::ExactPath exact;
    rheology::DissipationPotential phi[2];
    /// shear-rate scale V/R (1/s); eps parameters are in these units
    double rate_scale;

    dealii::parallel::distributed::Triangulation<2> tria;
    dealii::FE_Q<2> fe;
    dealii::MappingQ<2> map;
    dealii::DoFHandler<2> dofs;
    dealii::IndexSet owned, relevant;
    dealii::AffineConstraints<double> value_constraints, zero_constraints;
    /**
     * On one process the matrix's arrays (its compressed rows, and the
     * empty off-process block PETSc's MPIAIJ format has): PETSc uses them
     * in place, so they are declared before system_matrix and outlive it.
     */
    struct SerialStorage
    {
      std::vector<PetscInt> rows, columns, off_rows, off_columns;
      std::vector<PetscScalar> values, off_values;
    } serial_storage;
    LA::MPI::SparseMatrix system_matrix;
    LA::MPI::Vector u, u_ghosted, system_rhs;

    std::shared_ptr<const dealii::Function<2>> boundary_function, source;

    /**
     * MUMPS Cholesky factorisation kept for one mesh: the Newton steps on a
     * mesh share the sparsity pattern, so PETSc redoes only the numerical
     * factorisation and MUMPS's analysis (ordering, symbolic) runs once per
     * mesh. Reset by setup_system().
     */
    class DirectSolver
    {
    public:
      explicit DirectSolver(MPI_Comm comm);
      ~DirectSolver();
      DirectSolver(const DirectSolver &) = delete;
      DirectSolver &operator=(const DirectSolver &) = delete;
      /// Factorise @p A (numerically only after the first call) and solve
      /// A x = b; throws std::runtime_error with PETSc's reason on failure.
      void solve(const LA::MPI::SparseMatrix &A,
                 LA::MPI::Vector &x,
                 const LA::MPI::Vector &b);

    private:
      KSP ksp;
    };
    std::unique_ptr<DirectSolver> direct_solver;

    /// Primal-dual Newton (Chan, Golub, Mulet 1999): the normalised
    /// gradient w = grad u / s at each quadrature point of the owned cells,
    /// indexed by active cell index times quadrature points; empty when
    /// not yet set for the current mesh.
    std::vector<dealii::Tensor<1, 2>> dual;

    /// Newton update of the dual variable for the primal step @p delta
    /// (ghosted), each point's step shortened to keep |w| < 1.
    void update_dual(const LA::MPI::Vector &delta, double eps);

    /// The scale of Newton's stopping test, p mu_max V R (mu_max the
    /// largest friction either law can reach): the decrement is compared
    /// with the tolerance times it.
    double decrement_scale() const;

    /**
     * Solve the Newton system J delta = -R (system_matrix, system_rhs) by
     * Nonlinear solver/Linear solver and set delta's constrained entries;
     * a failure of the solver becomes a NumericalFailure naming @p eps and
     * the Newton iteration @p it. @p residual: |R|, the CG's scale.
     */
    void solve_linear_system(LA::MPI::Vector &delta,
                             double eps,
                             unsigned int it,
                             double residual);

    /// A line search's result: the step length along delta, D_eps there,
    /// and how many times the full step was shortened.
    struct LineSearchStep
    {
      double length;
      double energy;
      unsigned int backtracks;
    };

    /**
     * Backtracking Armijo line search on D_eps from the current solution
     * along @p delta, with energy @p E there and Newton decrement
     * @p lambda2 (safeguarded quadratic interpolation, then a shortened
     * step doubled while D_eps keeps falling). @p trial and
     * @p trial_ghosted are work vectors. Throws a NumericalFailure below
     * Minimum step length.
     */
    LineSearchStep line_search(const LA::MPI::Vector &delta,
                               double E,
                               double lambda2,
                               double eps,
                               unsigned int it,
                               LA::MPI::Vector &trial,
                               LA::MPI::Vector &trial_ghosted) const;

    void make_constraints();

    /**
     * The Gauss rule of the solver's integrals (degree + 1 points per
     * direction) on the owned cells of the current mesh, computed once per
     * mesh: the Newton loop evaluates the energy, the tangent and the dual
     * update on the same cells many times, and the mapping's work per cell
     * (FEValues::reinit) would be repeated each time (its share of a
     * run: results/continuum-accuracy/README.md). Per point the
     * weight JxW, the inverse Jacobian d xi / d x and, for a source term,
     * the position; the
     * shape functions' values and reference gradients are the same on
     * every cell. Reset by setup_system().
     */
    struct CellQuadrature
    {
      unsigned int n_q = 0, n_dofs = 0;
      /// per active cell index and point
      std::vector<double> jxw;
      std::vector<dealii::Tensor<2, 2>> inverse_jacobian;
      /// (empty unless a source term is set)
      std::vector<dealii::Point<2>> points;
      /// per point and shape function (q * n_dofs + i)
      std::vector<double> shape_values;
      std::vector<dealii::Tensor<1, 2>> reference_gradients;
      /// per owned cell and DOF (cell index * n_dofs + i): the DOF's index
      /// in the local form of a vector ghosted with (owned, relevant), the
      /// owned entries first, then the ghosts in increasing global index
      /// (as deal.II builds it); on one process the global index
      std::vector<unsigned int> local_index;
      bool ready() const { return n_q > 0; }
    };
    mutable CellQuadrature cell_quadrature;
    /// cell_quadrature, computed for the current mesh if it is not yet
    const CellQuadrature &quadrature() const;

    /**
     * Read access to the local form of a vector ghosted with (owned,
     * relevant), for CellQuadrature::local_index: deal.II's
     * get_dof_values looks every entry up through the ghost index set,
     * on every evaluation of every cell.
     */
    class LocalValues
    {
    public:
      /// @p n_relevant: the length the local form must have (a vector
      /// without the ghosts would be read out of range)
      LocalValues(const LA::MPI::Vector &v, std::size_t n_relevant);
      ~LocalValues();
      LocalValues(const LocalValues &) = delete;
      LocalValues &operator=(const LocalValues &) = delete;
      const double *data() const { return values; }

    private:
      Vec global = nullptr, local = nullptr;
      const PetscScalar *values = nullptr;
    };

    /// @p cell's values of the vector read by @p v into @p local and the
    /// gradients at the points of the cell quadrature into @p grads
    void cell_gradients(const LocalValues &v,
                        const dealii::DoFHandler<2>::active_cell_iterator &cell,
                        dealii::Vector<double> &local,
                        std::vector<dealii::Tensor<1, 2>> &grads) const;

    /**
     * On one process, the places in the value array of the PETSc matrix
     * (and of the right-hand side) where each owned cell's entries go, so
     * that the assembly adds them there directly; deal.II's
     * AffineConstraints::distribute_local_to_global passes a cell to
     * MatSetValues row by row, each a search in the row's columns (the
     * largest cost of the assembly after the cell quadrature; the cells
     * with constrained DOFs get the same). Built on the first assembly of a
     * mesh, reset
     * by setup_system(); empty on several processes, where every cell goes
     * through distribute_local_to_global.
     */
    struct DirectAssembly
    {
      /// how a cell is added: through deal.II, by its n x n positions, or
      /// by the entries of its condensed matrix and vector
      enum Kind : unsigned char
      {
        general,
        plain,
        constrained
      };
      /// per active cell index
      std::vector<Kind> kind;
      /// plain cells: row i, column j of the cell matrix at position
      /// positions[cell * n * n + i * n + j]
      std::vector<PetscInt> positions;
      /// constrained cells: each local DOF's global rows and weights after
      /// the constraints (itself with weight 1, the DOFs a hanging node
      /// hangs on, none for a wall DOF): DOF i's pairs are
      /// [first[cell * (n + 1) + i], first[cell * (n + 1) + i + 1]) from
      /// expansion_start[cell] on
      std::vector<unsigned short> first;
      std::vector<std::size_t> expansion_start;
      std::vector<PetscInt> rows;
      std::vector<double> weights;
      /// the value-array positions of the condensed matrix's entries, in
      /// the order: i, its pairs, j, its pairs (the assembly walks them
      /// so), from matrix_start[cell] on
      std::vector<std::size_t> matrix_start;
      std::vector<PetscInt> matrix_positions;
      /// the diagonal position of each constrained local DOF i, from
      /// diagonal_start[cell] on
      struct Diagonal
      {
        PetscInt position;
        unsigned short i;
      };
      std::vector<std::size_t> diagonal_start;
      std::vector<Diagonal> diagonal;
    };
    DirectAssembly direct_assembly;
    bool direct_assembly_on = true;

    /// One cell's work space in the assembly: its matrix and right-hand
    /// side, the solution's values and gradients, its DOF indices.
    struct CellScratch
    {
      CellScratch(unsigned int n_dofs, unsigned int n_q);
      dealii::FullMatrix<double> matrix;
      dealii::Vector<double> rhs, local;
      std::vector<dealii::types::global_dof_index> dof_indices;
      std::vector<dealii::Tensor<1, 2>> grads;
    };

    /// On one process, the sequential block of the PETSc matrix whose
    /// value array the direct assembly adds into (the matrix itself
    /// unless it is MPIAIJ).
    Mat sequential_block();

    /// Fill direct_assembly for the current mesh from the row structure of
    /// @p block (every cell general where PETSc gives none).
    void build_direct_assembly(Mat block);

    /**
     * The cell quadrature of the residual and the tangent on @p cell at
     * the values read by @p u_values: scratch.matrix the tangent (primal,
     * or with the dual variable where @p use_dual), scratch.rhs minus the
     * residual plus the source's work.
     */
    void cell_residual_and_tangent(
      const LocalValues &u_values,
      const dealii::DoFHandler<2>::active_cell_iterator &cell,
      double eps,
      bool use_dual,
      CellScratch &scratch) const;

    /// Add a cell without constrained DOFs (direct_assembly's plain kind)
    /// into the matrix's value array @p a and the right-hand side's @p b.
    void add_plain_cell(unsigned int index,
                        const CellScratch &scratch,
                        PetscScalar *a,
                        PetscScalar *b) const;

    /// Add a cell with constrained DOFs into @p a and @p b as deal.II's
    /// distribute_local_to_global condenses it: C^T K C, C^T r, and the
    /// constrained rows' diagonals.
    void add_constrained_cell(unsigned int index,
                              const CellScratch &scratch,
                              PetscScalar *a,
                              PetscScalar *b) const;
  };
} // namespace shearzone::continuum
