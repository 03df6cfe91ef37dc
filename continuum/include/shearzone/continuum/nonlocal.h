#pragma once
/**
 * @file nonlocal.h
 * Steady antiplane flow of the nonlocal granular fluidity model (Kamrin
 * and Koval 2012; Henann and Kamrin 2013) on the split-cylinder disk.
 *
 * In units of R (lengths), V (velocities), V/R (rates, fluidities) and p
 * (stresses), with w the axial velocity, g = gamma_dot / mu the granular
 * fluidity and tau = grad w / g the shear stress over p:
 *
 *   div tau = 0,                                           (momentum)
 *   l^2 laplacian(g) = |mu - mu_s| (g - g_loc(mu)),        (fluidity)
 *   mu = |tau|,
 *
 * with l = A d / R per material (A the nonlocal amplitude, d the grain
 * diameter) and g_loc(mu) = I(mu) / (mu kappa) the local fluidity of the
 * material's calibrated law mu(I) inverted (kappa = d sqrt(rho_s / p) V /
 * R, the wall's inertial number scale; g_loc = 0 for mu <= mu_s). This is
 * the fluidity equation xi^2 laplacian(g) = g - g_loc with xi = A d /
 * sqrt(|mu - mu_s|) multiplied by |mu - mu_s|, which removes the
 * singularity of xi at mu = mu_s (shared/design/physics.md, section 5).
 *
 * The stress is solved for, through its stress function psi: tau =
 * curl psi = (d psi / dy, -d psi / dx) is divergence free, and tau g =
 * grad w holds if curl(g tau) = 0, that is div(g grad psi) = 0. The wall
 * data w = +-1/2 on the upper and lower halves become the flux g d psi /
 * dn = delta_A - delta_B: a unit point source at the cut point A and a
 * sink at B (d w / dt = -g d psi / dn along the boundary, and w jumps by
 * -1 at A and +1 at B going round it). So mu = |grad psi| is a smooth
 * function of the unknowns wherever the flow is rigid (g -> 0, grad w ->
 * 0), where the ratio |grad w| / g of a velocity formulation is 0 / 0; in
 * a rigid region the coefficient g of the stress equation becomes small,
 * a linear difficulty a direct solver takes. w follows afterwards from
 * grad w = g curl psi, by least squares with its wall data
 * (compute_velocity()).
 *
 * Weak form, on each material's cells: integral g^ grad psi . grad phi =
 * phi(A) - phi(B) and integral l^2 grad g . grad chi + |mu - mu_s|_eta
 * (g - g_loc(mu)) chi = 0, psi fixed at the disk's top point (its
 * constant is free). Across the interface psi and g are continuous (one
 * continuous finite element space), so the stress and the velocity are,
 * and the fluxes g d psi / dn (the velocity's tangential derivative) and
 * l^2 dg / dn are continuous (natural conditions; l jumps with A d). At
 * the wall dg/dn = 0 (Henann and Kamrin's condition, natural here).
 *
 * Regularisations, each a documented parameter: g^ = delta + (g +
 * sqrt(g^2 + delta^2)) / 2, a smooth floor of the fluidity at delta in
 * the stress equation (a negative nodal g, which a discrete rigid region
 * may have, keeps the coefficient positive); mu = sqrt(|grad psi|^2 + eps^2); |mu - mu_s|_eta = sqrt((mu -
 * mu_s)^2 + eta^2), and (mu - mu_s)_+ smoothed over eta in g_loc. In a
 * rigid region g decays like exp(-x / xi), xi = l / sqrt(mu_s - mu).
 *
 * Newton's method on the coupled system with the exact Jacobian (tested
 * against finite differences), from a staggered start (each equation with
 * the other field frozen), a backtracking line search on the residual
 * norm, and a continuation in A from a large amplitude (g nearly uniform,
 * a nearly linear problem) down to the materials' amplitudes, the mesh
 * refined between its steps where g matters and the cells are coarse
 * against the next step's cooperative length (the adaptive
 * continuation). Linear systems: MUMPS (LU) through PETSc, or GMRES with
 * the field-split BoomerAMG preconditioner (iterative_linear_solver); any
 * number of MPI processes.
 */

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>

#include <deal.II/distributed/tria.h>

#include <deal.II/dofs/dof_handler.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/generic_linear_algebra.h>

#include <shearzone/common/errors.h>
#include <shearzone/continuum/field.h>
#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/rheology/mu_i.h>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace shearzone::continuum
{
  namespace NLA = dealii::LinearAlgebraPETSc;

  /// One material of the nonlocal model, in the solver's units.
  struct NonlocalMaterial
  {
    /// the local law mu(I) (rate dependent: the model needs g_loc)
    rheology::FrictionLaw law;
    /// l = A d / R: the cooperativity length's amplitude over R
    double length = 0.01;
    /// kappa = d sqrt(rho_s / p) V / R: I = kappa |grad w| in these units
    double kappa = 0.01;

    double mu_s() const { return law.static_friction(); }
    /**
     * The local fluidity g_loc(mu) = I(mu) / (mu kappa) and its derivative
     * in mu, with x = (mu - mu_s)_+ smoothed over @p eta ((x + sqrt(x^2 +
     * eta^2)) / 2): for the mu(I) law I = I_0 x / (mu_2 - mu_s - x),
     * continued linearly beyond 90 % of the way to mu_2 (I = 9 I_0; where I
     * diverges); for the power law I = (x / a)^(1/b).
     */
    std::pair<double, double> local_fluidity(double mu, double eta) const;
  };

  /// The regularisations of the model (in the solver's units).
  struct NonlocalRegularisation
  {
    /// delta: the fluidity floor of the stress equation, in V/R
    double fluidity_floor = 1e-6;
    /// eps: the regularisation of the stress's magnitude mu = |tau|
    double stress = 1e-6;
    /// eta: the smoothing of |mu - mu_s| and of (mu - mu_s)_+ in g_loc
    double friction = 1e-4;

    /// g^ = delta + (g + sqrt(g^2 + delta^2)) / 2 >= delta and dg^/dg
    std::pair<double, double> floored(double g) const;
    /// |x|_eta and its derivative
    std::pair<double, double> smooth_abs(double x) const;
  };

  /// One Newton solve.
  struct NonlocalNewtonReport
  {
    unsigned int iterations = 0;
    /// the last update's largest entry of psi (relative to its range) and
    /// of g (relative to the largest g)
    double update_psi = 0., update_g = 0.;
    double residual = 0.;
  };

  /**
   * The nonlocal solver on the split-cylinder disk of radius 1 (lengths in
   * R), psi in p R, g in V/R, w in V. Material ids 1, 2 (material 1 holds
   * A), the wall halves' boundary ids of mesh.h. The state's components:
   * 0 psi, 1 g.
   */
  class NonlocalSolver
  {
  public:
    /**
     * @param geometry the disk with R = 1 (alpha, c / R)
     * @param materials the two materials
     * @param degree the polynomial degree of both fields (Q_p x Q_p)
     */
    NonlocalSolver(const geometry::SplitCylinder &geometry,
                   const std::array<NonlocalMaterial, 2> &materials,
                   const NonlocalRegularisation &regularisation,
                   unsigned int degree,
                   MPI_Comm comm);

    /**
     * The manufactured-solution problem: no point sources, psi fixed to
     * @p exact's at the pinned point, and sources added to both equations:
     * -div(g^ grad psi) = f_psi and -l^2 laplacian(g) + |mu - mu_s|_eta (g
     * - g_loc) = f_g. @p exact is a two-component function (psi, g) with
     * zero normal derivatives on the circle; the sources too.
     */
    void set_manufactured_problem(std::shared_ptr<const dealii::Function<2>> exact,
                                  std::shared_ptr<const dealii::Function<2>> sources);

    /// The coarse mesh of mesh.h (cell size in R), refined globally.
    void make_mesh(double coarse_cell_size, unsigned int refinements);
    /// DOFs, constraints, the matrix; psi = 0 and g = @p g0 where the
    /// state is not kept.
    void setup_system(bool keep_solution = false, double g0 = 1.);
    /// Refine the fraction @p refine_fraction of the cells where psi or g
    /// vary most (Kelly's estimator on both fields, each scaled by its
    /// largest indicator; none beyond @p max_level), coarsen the fraction
    /// @p coarsen_fraction where they vary least, carry the solution over.
    void adapt_mesh(double refine_fraction, double coarsen_fraction,
                    unsigned int max_level);
    /**
     * The continuation's refinement: refine, in passes until none is
     * flagged, every cell larger than continuation_cell_size times its
     * material's cooperative length l at the amplitude factor @p factor
     * (cell size = diameter / sqrt 2) where the fluidity is not
     * negligible (g above 1e-2 of the disk's mean fluidity at a
     * quadrature point; in the rigid blocks g decays exponentially and
     * the mesh is
     * kept) and changes by more than half its value over the cell (the
     * boundary layers of decay length l / sqrt(mu_s - mu) at the zone's
     * edges and the fans; inside the zone g varies over its width), up to
     * the level @p max_level; carries the solution over. A pass that
     * would refine fewer than @p min_fraction of the cells refines
     * nothing (the refinement waits for the next step). Returns the
     * number of passes.
     */
    unsigned int refine_for_length(double factor, unsigned int max_level,
                                   double min_fraction = 0.);
    /// The finest level the continuation's refinement reached (the
    /// initial mesh's level where it refined nothing).
    unsigned int continuation_level() const { return finest_continuation_level; }

    /**
     * A starting state: g = g0 + the cut points' fans (g = 1 / (pi mu* r)
     * near A and B, where the unit flux leaves and enters; mu* midway
     * between the static and dense-flow frictions), then psi with g
     * frozen and g with psi frozen (each by Newton on its own equation,
     * staggered_sweeps times), from the state set up.
     */
    void initialise();

    /// Newton at the current amplitude scale to the relative @p tolerance
    /// (on the largest update of g, and of psi or the residual's norm at
    /// 1e-3 of the tolerance); throws NumericalFailure.
    NonlocalNewtonReport solve_newton(double tolerance,
                                      unsigned int max_iterations = 50);
    /**
     * The continuation in A: Newton at l = f l_m for f from
     * @p first_factor down to 1, each factor @p reduction times the one
     * before (or the last successful step's ratio, if that was shorter),
     * from the state before; a step whose Newton fails is retried from
     * the last converged state at the geometric middle of the step, until
     * the step would be below 2 %; a first step that fails is retried from
     * the start at twice its factor (up to 64 times @p first_factor).
     * Returns the Newton iterations.
     */
    unsigned int solve_continuation(double first_factor,
                                    double reduction,
                                    double tolerance);

    /**
     * The continuation in the rate scale: Newton with every material's
     * kappa times f for f from @p first_factor down to 1, as
     * solve_continuation (at the amplitude factor set): a larger kappa is
     * a faster flow, where mu stays further above mu_s in the zone.
     */
    unsigned int solve_rate_continuation(double first_factor,
                                         double reduction,
                                         double tolerance);
    /// Scale every material's kappa by @p factor (the rate continuation's
    /// state).
    void set_rate_factor(double factor) { rate_factor = factor; }
    double get_rate_factor() const { return rate_factor; }

    /// Scale every material's l by @p factor (the continuation's state).
    void set_amplitude_factor(double factor) { amplitude_factor = factor; }
    double get_amplitude_factor() const { return amplitude_factor; }

    /// The residual (both equations) at @p state (ghosted).
    void assemble_residual(const NLA::MPI::Vector &state, NLA::MPI::Vector &residual);
    /// The Jacobian at @p state into jacobian() (and the residual into
    /// @p residual).
    void assemble_system(const NLA::MPI::Vector &state, NLA::MPI::Vector &residual);

    /// L2 norms of psi - psi_exact and g - g_exact, and the H1 seminorms.
    std::array<double, 4> errors_against(const dealii::Function<2> &exact) const;

    /**
     * The velocity w from grad w = g^ curl psi: the least-squares fit in
     * Q_p with w = +-1/2 on the wall halves (integral grad w . grad v =
     * integral g^ curl psi . grad v).
     */
    void compute_velocity();
    /// The velocity's L2 norm of w - the scalar field @p other of
    /// @p other_dofs (one process: the local model's solution on a
    /// triangulation of its own).
    double w_difference(const dealii::DoFHandler<2> &other_dofs,
                        const NLA::MPI::Vector &other,
                        const dealii::Mapping<2> &other_mapping) const;

    /// The velocity w as last computed (compute_velocity()), as the
    /// measurements of field.h take it (lengths in R, w in V).
    ScalarField velocity_field() const { return {dofs_w, velocity, map, geom}; }
    const dealii::DoFHandler<2> &velocity_dof_handler() const { return dofs_w; }

    /// The dissipation integral of tau . grad w = integral g^ |grad psi|^2
    /// (units of p V R).
    double dissipation() const;
    /// The smallest cell's diameter / sqrt 2 (units of R).
    double min_cell_size() const;
    /// The disk (R = 1).
    const geometry::SplitCylinder &geometry() const { return geom; }

    /// w, psi and g at a point (on every process; NaN outside the disk;
    /// w as last computed).
    std::array<double, 3> point_value(const dealii::Point<2> &p) const;

    const dealii::DoFHandler<2> &dof_handler() const { return dofs; }
    const dealii::Mapping<2> &mapping() const { return map; }
    const dealii::parallel::distributed::Triangulation<2> &triangulation() const
    {
      return tria;
    }
    const NLA::MPI::Vector &solution() const { return state_ghosted; }
    NLA::MPI::Vector &owned_solution() { return state; }
    void update_ghosts() { state_ghosted = state; }
    NLA::MPI::SparseMatrix &jacobian() { return matrix; }
    const dealii::IndexSet &owned_dofs() const { return owned; }
    const dealii::IndexSet &relevant_dofs() const { return relevant; }
    const dealii::AffineConstraints<double> &update_constraints() const
    {
      return zero_constraints;
    }
    unsigned int n_active_cells() const;
    dealii::types::global_dof_index n_dofs() const { return dofs.n_dofs(); }
    const NonlocalMaterial &material(unsigned int m) const { return mats[m - 1]; }
    const NonlocalRegularisation &regularisation() const { return reg; }

    dealii::ConditionalOStream pcout;
    /// 1: a line per Newton iteration
    unsigned int verbosity = 0;
    /**
     * The adaptive continuation: where > 0, after each converged step of
     * the continuations the mesh is refined (refine_for_length) so that
     * the cells where g is not negligible are at most this many
     * cooperative lengths at the next step's amplitude factor, up to
     * continuation_max_level; 0: the continuations run on the mesh they
     * start on.
     */
    double continuation_cell_size = 0.;
    unsigned int continuation_max_level = 12;
    /// sweeps of the staggered start (initialise())
    unsigned int staggered_sweeps = 1;
    /**
     * Newton's linear systems: false, MUMPS's LU; true, GMRES (restart
     * 200, relative residual 1e-10, at most 1000 iterations) preconditioned
     * by PETSc's field split of psi and g, multiplicative (block
     * Gauss-Seidel: the lower block triangle), each diagonal block by one
     * V-cycle of BoomerAMG. A GMRES that does not converge is a
     * NumericalFailure.
     */
    bool iterative_linear_solver = false;
    /// GMRES iterations of every Newton solve's linear systems so far (0
    /// with MUMPS)
    unsigned int linear_iterations = 0;

  private:
    MPI_Comm comm;
    geometry::SplitCylinder geom;
    std::array<NonlocalMaterial, 2> mats;
    NonlocalRegularisation reg;
    double amplitude_factor = 1.;
    double rate_factor = 1.;
    unsigned int finest_continuation_level = 0;

    dealii::parallel::distributed::Triangulation<2> tria;
    dealii::FESystem<2> fe;
    dealii::MappingQ<2> map;
    dealii::DoFHandler<2> dofs;
    dealii::IndexSet owned, relevant;
    dealii::AffineConstraints<double> value_constraints, zero_constraints;
    NLA::MPI::SparseMatrix matrix;
    NLA::MPI::Vector state, state_ghosted;
    /// the stress function's DOFs at A and B (the point sources; none in
    /// the manufactured problem), on the process that owns them
    std::vector<std::pair<dealii::types::global_dof_index, double>> point_sources;

    /// the velocity: its scalar element, DOFs and field (ghosted)
    dealii::FE_Q<2> fe_w;
    dealii::DoFHandler<2> dofs_w;
    NLA::MPI::Vector velocity;

    std::shared_ptr<const dealii::Function<2>> boundary_function, sources;
    bool manufactured = false;

    void make_constraints();
    /// Solve matrix delta = rhs by GMRES with the field-split BoomerAMG
    /// preconditioner (iterative_linear_solver); returns its iterations.
    unsigned int solve_iteratively(NLA::MPI::Vector &delta,
                                   const NLA::MPI::Vector &rhs);
    /// Execute the refinement and coarsening flagged, carrying the state
    /// over (hanging nodes' values from the constraints).
    void execute_refinement();
    /// Which equations a solve updates: both (Newton on the coupled
    /// system) or one with the other field frozen (the staggered start).
    enum class Fields
    {
      both,
      stress,
      fluidity
    };
    /// The residual, and with @p matrix_too the Jacobian, of @p fields.
    void assemble(const NLA::MPI::Vector &state, NLA::MPI::Vector &residual,
                  bool matrix_too, Fields fields);
    NonlocalNewtonReport solve_newton(double tolerance,
                                      unsigned int max_iterations, Fields fields);
    /// The continuation of solve_continuation in @p factor (a member),
    /// named @p name in the progress lines.
    unsigned int continuation(double &factor, const std::string &name,
                              double first_factor, double reduction,
                              double tolerance);
  };
} // namespace shearzone::continuum
