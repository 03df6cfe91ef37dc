// Verification of the nonlinear solver: the analytic Jacobian and residual
// against finite differences, and a manufactured solution of the
// regularised operator converging at the rates of Q1 elements.
#include <deal.II/base/function.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/lac/dynamic_sparsity_pattern.h>

#include <gtest/gtest.h>
#include <shearzone/continuum/solver.h>

#include <array>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <random>

using namespace dealii;
using namespace shearzone;
using namespace shearzone::continuum;

namespace
{
  RunParameters parameters_from(const std::string &text)
  {
    ParameterHandler prm;
    RunParameters p;
    read_parameters(text, prm, p, true);
    return p;
  }

  /// The default scene's two materials (mu_s 0.1 and 0.37).
  const std::string default_materials = R"(
subsection Material 1
  set Static friction = 0.1
end
subsection Material 2
  set Static friction = 0.37
end
)";

  const std::string rate_dependent = R"(
subsection Geometry
  set Interface angle = 40
  set Interface offset = 0.2
end
subsection Material 1
  set Static friction = 0.2
  set Grain diameter = 0.1
  set Grain density = 1000
end
subsection Material 2
  set Static friction = 0.45
  set Friction increment = 0.4
  set Grain diameter = 0.1
  set Grain density = 1000
end
subsection Rheology
  set Model = mu(I)
end
subsection Loading
  set Pressure = 1
  set Wall speed = 1
end
subsection Mesh refinement
  set Initial refinements = 1
end
)";

  /// Refine the cells at the walls (u varies over them), not the
  /// interior: hanging nodes where the levels meet.
  void add_hanging_nodes(AntiplaneSolver &s)
  {
    s.adapt_mesh(2, 1);
    ASSERT_GT(s.update_constraints().n_constraints(),
              s.triangulation().n_vertices() / 20);
  }

  /// The coarse mesh refined once and the system set up; with
  /// @p hanging_nodes the wall cells refined once more.
  void set_up(AntiplaneSolver &s, const bool hanging_nodes)
  {
    s.make_mesh();
    s.refine_globally(1);
    s.setup_system();
    if (hanging_nodes)
      ASSERT_NO_FATAL_FAILURE(add_hanging_nodes(s));
  }

  /// Set u to random values (wall data kept) and check J v against central
  /// differences of the residual, and the residual against central
  /// differences of the energy.
  void check_derivatives(const std::string &text,
                         const double eps,
                         const bool hanging_nodes = false)
  {
    AntiplaneSolver s(parameters_from(text), MPI_COMM_WORLD);
    ASSERT_NO_FATAL_FAILURE(set_up(s, hanging_nodes));
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    LA::MPI::Vector &u = s.owned_solution();
    LA::MPI::Vector v(u), Jv(u), r_plus(u), r_minus(u);
    for (const auto i : u.locally_owned_elements())
      if (!s.update_constraints().is_constrained(i))
        {
          u[i] = U(rng);
          v[i] = U(rng);
        }
      else
        v[i] = 0.;
    u.compress(VectorOperation::insert);
    v.compress(VectorOperation::insert);
    // hanging values follow their parents (walls set to 0, which is as
    // good a state as any for this check)
    s.update_constraints().distribute(u);
    s.update_constraints().distribute(v);
    s.update_ghosts();
    const LA::MPI::Vector u0(u);

    s.assemble_system(eps);
    s.jacobian().vmult(Jv, v);
    // rows of constrained degrees of freedom hold the condensation's
    // diagonal, not the derivative of the (zero) residual there
    s.update_constraints().set_zero(Jv);
    const LA::MPI::Vector minus_r0(s.minus_residual());
    const double h = 1e-6;
    u.add(h, v);
    s.update_ghosts();
    s.assemble_system(eps);
    r_plus = s.minus_residual();
    const double e_plus = s.energy(s.solution(), eps);
    u = u0;
    u.add(-h, v);
    s.update_ghosts();
    s.assemble_system(eps);
    r_minus = s.minus_residual();
    const double e_minus = s.energy(s.solution(), eps);

    // -(r_plus - r_minus) / 2h approximates J v
    LA::MPI::Vector fd(r_minus);
    fd.add(-1., r_plus);
    fd /= 2 * h;
    LA::MPI::Vector diff(fd);
    diff.add(-1., Jv);
    EXPECT_LT(diff.l2_norm(), 1e-6 * Jv.l2_norm());

    // dE/dv = R . v
    const double dE = (e_plus - e_minus) / (2 * h);
    const double Rv = -(minus_r0 * v);
    EXPECT_NEAR(dE, Rv, 1e-6 * std::abs(Rv));

    // The primal-dual tangent with its dual variable at w = grad u / s is
    // the Jacobian, and its residual is the primal one.
    u = u0;
    s.update_ghosts();
    s.initialise_dual(eps);
    s.assemble_system(eps);
    LA::MPI::Vector Jv_pd(Jv);
    s.jacobian().vmult(Jv_pd, v);
    s.update_constraints().set_zero(Jv_pd);
    Jv_pd.add(-1., Jv);
    EXPECT_LT(Jv_pd.l2_norm(), 1e-12 * Jv.l2_norm());
    LA::MPI::Vector r_pd(s.minus_residual());
    r_pd.add(-1., minus_r0);
    EXPECT_LT(r_pd.l2_norm(), 1e-13 * minus_r0.l2_norm());

    // With w no longer grad u / s (u moved, w kept) the primal-dual tangent
    // differs from the Jacobian but stays symmetric positive definite.
    u.add(0.3, v);
    s.update_ghosts();
    s.assemble_system(eps);
    LA::MPI::Vector w2(v), Av(v), Aw(v);
    for (const auto i : w2.locally_owned_elements())
      w2[i] = s.update_constraints().is_constrained(i) ? 0. : U(rng);
    w2.compress(VectorOperation::insert);
    s.update_constraints().distribute(w2);
    s.jacobian().vmult(Av, v);
    s.jacobian().vmult(Aw, w2);
    EXPECT_NEAR(w2 * Av, v * Aw, 1e-12 * std::abs(v * Av));
    EXPECT_GT(v * Av, 0.);
    EXPECT_GT(w2 * Aw, 0.);
  }
} // namespace

TEST(Newton, JacobianMatchesFiniteDifferencesQuasiStatic)
{
  check_derivatives(default_materials,
                    0.3e-2 /* eps = 0.3 V/R with V = 0.01, R = 1 */);
}

TEST(Newton, JacobianMatchesFiniteDifferencesRateDependent)
{
  check_derivatives(rate_dependent, 0.2);
}

TEST(Newton, JacobianMatchesFiniteDifferencesWithHangingNodes)
{
  check_derivatives(rate_dependent, 0.2, true);
}

TEST(Newton, DirectAssemblyEqualsDistributeLocalToGlobal)
{
  // hanging nodes and wall DOFs, a random state: the matrix and right-hand
  // side added straight into PETSc's arrays equal deal.II's condensation,
  // the diagonals of the constrained rows included
  AntiplaneSolver s(parameters_from(rate_dependent), MPI_COMM_WORLD);
  ASSERT_NO_FATAL_FAILURE(set_up(s, true));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  LA::MPI::Vector &u = s.owned_solution();
  for (const auto i : u.locally_owned_elements())
    u[i] = U(rng);
  u.compress(VectorOperation::insert);
  s.update_constraints().distribute(u);
  s.update_ghosts();
  std::vector<LA::MPI::Vector> probes(3, u);
  for (auto &v : probes)
    {
      for (const auto i : v.locally_owned_elements())
        v[i] = U(rng);
      v.compress(VectorOperation::insert);
    }
  std::vector<std::vector<LA::MPI::Vector>> products(2);
  std::vector<LA::MPI::Vector> rhs;
  for (const bool direct : {true, false})
    {
      s.set_direct_assembly(direct);
      s.assemble_system(0.2);
      rhs.push_back(s.minus_residual());
      for (const auto &v : probes)
        {
          LA::MPI::Vector Jv(v);
          s.jacobian().vmult(Jv, v);
          products[direct ? 0 : 1].push_back(Jv);
        }
    }
  for (std::size_t k = 0; k < probes.size(); ++k)
    {
      LA::MPI::Vector diff(products[0][k]);
      diff.add(-1., products[1][k]);
      EXPECT_LE(diff.linfty_norm(), 1e-13 * products[1][k].linfty_norm());
    }
  LA::MPI::Vector diff(rhs[0]);
  diff.add(-1., rhs[1]);
  EXPECT_LE(diff.linfty_norm(), 1e-13 * rhs[1].linfty_norm());
  EXPECT_GT(rhs[1].l2_norm(), 0.);
}

TEST(Newton, SerialMatrixHasDealIIsSparsityPattern)
{
  // on one process the matrix is created from the pattern's compressed
  // rows in place: row by row the same columns as deal.II's pattern with
  // hanging nodes and wall DOFs condensed, and no value before assembly
  AntiplaneSolver s(parameters_from(rate_dependent), MPI_COMM_WORLD);
  ASSERT_NO_FATAL_FAILURE(set_up(s, true));
  ASSERT_EQ(Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 1u);
  DynamicSparsityPattern dsp(s.n_dofs());
  DoFTools::make_sparsity_pattern(s.dof_handler(), dsp, s.update_constraints(),
                                  false);
  Mat A = s.jacobian().petsc_matrix();
  PetscInt rows = 0, columns = 0;
  ASSERT_EQ(MatGetSize(A, &rows, &columns), 0);
  ASSERT_EQ(static_cast<std::size_t>(rows), dsp.n_rows());
  ASSERT_EQ(static_cast<std::size_t>(columns), dsp.n_cols());
  std::size_t mismatched_rows = 0, nonzero_values = 0;
  for (PetscInt row = 0; row < rows; ++row)
    {
      PetscInt length = 0;
      const PetscInt *cols = nullptr;
      const PetscScalar *values = nullptr;
      ASSERT_EQ(MatGetRow(A, row, &length, &cols, &values), 0);
      std::vector<PetscInt> expected;
      for (std::size_t e = 0; e < dsp.row_length(row); ++e)
        expected.push_back(dsp.column_number(row, e));
      if (std::vector<PetscInt>(cols, cols + length) != expected)
        ++mismatched_rows;
      for (PetscInt e = 0; e < length; ++e)
        nonzero_values += values[e] != 0.;
      ASSERT_EQ(MatRestoreRow(A, row, &length, &cols, &values), 0);
    }
  EXPECT_EQ(mismatched_rows, 0u);
  EXPECT_EQ(nonzero_values, 0u);
  // an entry outside the pattern is refused, not silently allocated
  PetscInt outside = -1;
  for (PetscInt c = 0; c < columns && outside < 0; ++c)
    if (!dsp.exists(0, c))
      outside = c;
  ASSERT_GE(outside, 0);
  PetscPushErrorHandler(PetscIgnoreErrorHandler, nullptr);
  const PetscScalar one = 1.;
  const PetscInt first_row = 0;
  const PetscErrorCode refused =
    MatSetValues(A, 1, &first_row, 1, &outside, &one, ADD_VALUES);
  PetscPopErrorHandler();
  EXPECT_NE(refused, 0);
}

TEST(Newton, PrimalAndPrimalDualReachTheSameMinimiser)
{
  std::vector<double> phi1, dissipation;
  for (const char *variant : {"primal", "primal-dual"})
    {
      const RunParameters p = parameters_from(default_materials + R"(
subsection Mesh refinement
  set Adaptive cycles = 1
  set Target angle accuracy = 0
end
subsection Output
  set Verbosity = 0
end
subsection Nonlinear solver
  set Final regularisation = 0.01
  set Tolerance = 1e-10
  set Intermediate tolerance = 1e-7
  set Newton variant = )" + variant + "\nend\n");
      AntiplaneSolver s(p, MPI_COMM_WORLD);
      const auto records = s.run();
      phi1.push_back(records.back().zone.phi1);
      dissipation.push_back(records.back().dissipation);
    }
  EXPECT_NEAR(phi1[0], phi1[1], 1e-6);
  EXPECT_NEAR(dissipation[0], dissipation[1], 1e-8 * dissipation[0]);
}

TEST(Newton, DualVariableCarriedThroughRefinement)
{
  // The primal-dual Newton keeps its dual variable (the stress direction)
  // through each refinement (adapt_mesh). Against a restart from
  // grad u / s_eps of the interpolated u (initialise_dual, what the solver
  // did before), on the default scene's first two refinements.
  const RunParameters p = parameters_from(default_materials + R"(
subsection Output
  set Verbosity = 0
end
)");
  const double eps = p.solver.final_regularisation * p.loading.wall_speed /
                     p.geometry.radius;
  const unsigned int level = p.refinement.initial_refinements;
  std::array<unsigned int, 2> iterations{};
  for (int restart = 0; restart < 2; ++restart)
    {
      AntiplaneSolver s(p, MPI_COMM_WORLD);
      s.make_mesh();
      s.refine_globally(level);
      s.setup_system();
      s.solve_continuation(p.solver.initial_regularisation,
                           p.solver.final_regularisation, p.solver.tolerance);
      for (unsigned int c = 1; c <= 2; ++c)
        {
          s.adapt_mesh(level + c, level);
          if (restart)
            s.initialise_dual(eps);
          iterations[restart] += s.solve_newton(eps).iterations;
        }
    }
  std::cout << "Newton iterations on two refined meshes: " << iterations[0]
            << " with the dual carried, " << iterations[1]
            << " restarted\n";
  EXPECT_LT(iterations[0], iterations[1]);
}

namespace
{
  // Manufactured solution on the unit disk: u = sin(1.3 x + 0.4) cos(0.9 y)
  // + 0.5 x y, with |grad u| ~ eps so that the operator is truly nonlinear.
  class Exact : public Function<2>
  {
  public:
    double value(const Point<2> &p, const unsigned int = 0) const override
    {
      return std::sin(1.3 * p[0] + 0.4) * std::cos(0.9 * p[1]) +
             0.5 * p[0] * p[1];
    }
    Tensor<1, 2> gradient(const Point<2> &p,
                          const unsigned int = 0) const override
    {
      const double a = 1.3 * p[0] + 0.4, b = 0.9 * p[1];
      return Tensor<1, 2>({1.3 * std::cos(a) * std::cos(b) + 0.5 * p[1],
                           -0.9 * std::sin(a) * std::sin(b) + 0.5 * p[0]});
    }
    Tensor<2, 2> hessian(const Point<2> &p) const
    {
      const double a = 1.3 * p[0] + 0.4, b = 0.9 * p[1];
      Tensor<2, 2> H;
      H[0][0] = -1.69 * std::sin(a) * std::cos(b);
      H[1][1] = -0.81 * std::sin(a) * std::cos(b);
      H[0][1] = H[1][0] = -1.17 * std::cos(a) * std::sin(b) + 0.5;
      return H;
    }
  };

  /// f = -div(p mu grad u / s), s = sqrt(|grad u|^2 + eps^2).
  class Source : public Function<2>
  {
  public:
    Source(double p_mu, double eps)
      : p_mu(p_mu)
      , eps(eps)
    {}
    double value(const Point<2> &x, const unsigned int = 0) const override
    {
      const Tensor<1, 2> g = exact.gradient(x);
      const Tensor<2, 2> H = exact.hessian(x);
      const double s = std::sqrt(g.norm_square() + eps * eps);
      return -p_mu * (trace(H) / s - (g * (H * g)) / (s * s * s));
    }

  private:
    Exact exact;
    double p_mu, eps;
  };
} // namespace

/// Q_p elements converge at rates p + 1 in L2 and p in H1.
class ManufacturedRates : public ::testing::TestWithParam<unsigned int>
{};

TEST_P(ManufacturedRates, ConvergeAtTheOptimalRates)
{
  const unsigned int degree = GetParam();
  const RunParameters p = parameters_from("subsection Mesh refinement\n"
                                          "  set Polynomial degree = " +
                                          std::to_string(degree) +
                                          "\nend\n" + R"(
subsection Material 1
  set Static friction = 0.3
end
subsection Material 2
  set Static friction = 0.3
end
subsection Loading
  set Pressure = 2
  set Wall speed = 1
end
subsection Nonlinear solver
  # the rates need the Newton solve converged far below the discretisation
  # error (Q2 reaches 2e-6 in L2; the default 1e-5 stops near 2e-6)
  set Tolerance = 1e-12
end
subsection Output
  set Verbosity = 0
end
)");
  const double eps = 0.7;
  std::vector<double> l2, h1, h;
  for (unsigned int level = 0; level <= 3; ++level)
    {
      AntiplaneSolver s(p, MPI_COMM_WORLD);
      s.set_manufactured_problem(std::make_shared<Exact>(),
                                 std::make_shared<Source>(2 * 0.3, eps));
      s.make_mesh();
      s.refine_globally(level);
      s.setup_system();
      s.solve_newton(eps);
      const auto [e0, e1] = s.errors_against(Exact());
      l2.push_back(e0);
      h1.push_back(e1);
      h.push_back(s.min_cell_size());
    }
  for (std::size_t k = 1; k < l2.size(); ++k)
    {
      const double rate_l2 = std::log2(l2[k - 1] / l2[k]);
      const double rate_h1 = std::log2(h1[k - 1] / h1[k]);
      std::cout << std::defaultfloat << std::setprecision(4) << "refinement " << k << ": L2 " << l2[k] << " (rate "
                << rate_l2 << "), H1 " << h1[k] << " (rate " << rate_h1
                << ")" << std::endl;
      // measured from the first refinement: Q1 1.97 .. 2.00 and
      // 0.99 .. 1.00, Q2 3.01 .. 3.02 and 2.00 .. 2.01
      EXPECT_GT(rate_l2, degree + 1 - 0.15);
      EXPECT_LT(rate_l2, degree + 1 + 0.2);
      EXPECT_GT(rate_h1, degree - 0.1);
      EXPECT_LT(rate_h1, degree + 0.2);
    }
}

INSTANTIATE_TEST_SUITE_P(Degrees, ManufacturedRates, ::testing::Values(1u, 2u));
