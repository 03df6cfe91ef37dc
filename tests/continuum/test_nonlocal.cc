// The nonlocal granular fluidity solver: its Jacobian against finite
// differences of its residual, and a manufactured solution of both fields
// with the convergence rates of the Q_p elements.
#include <gtest/gtest.h>

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>

#include <deal.II/numerics/vector_tools.h>

#include <shearzone/continuum/nonlocal.h>
#include <shearzone/continuum/parameters.h>
#include <shearzone/continuum/solver.h>

#include <cmath>
#include <memory>
#include <random>

using namespace shearzone;
using namespace shearzone::continuum;

namespace
{
  NonlocalMaterial test_material(const double length)
  {
    NonlocalMaterial m;
    rheology::MuI law;
    law.mu_s = 0.3;
    law.mu_2 = 0.6;
    law.I_0 = 0.3;
    m.law = rheology::FrictionLaw(law);
    m.length = length;
    m.kappa = 0.1;
    return m;
  }

  /// A smooth state (psi, g) with both branches of g_loc (mu = |grad
  /// psi| above and below mu_s) and zero normal derivatives on the unit
  /// circle: psi = (0.4 x + 0.25 y) (1 - r^2 / 3), g = 2 + cos(pi r^2) / 2.
  class ExactState : public dealii::Function<2>
  {
  public:
    ExactState()
      : dealii::Function<2>(2)
    {}
    double value(const dealii::Point<2> &p, const unsigned int c) const override
    {
      if (c == 0)
        return (0.4 * p[0] + 0.25 * p[1]) * (1. - p.square() / 3.);
      return 2. + 0.5 * std::cos(M_PI * p.square());
    }
    dealii::Tensor<1, 2> gradient(const dealii::Point<2> &p,
                                  const unsigned int c) const override
    {
      dealii::Tensor<1, 2> t;
      if (c == 0)
        {
          const double a = 0.4 * p[0] + 0.25 * p[1], b = 1. - p.square() / 3.;
          t[0] = 0.4 * b - a * 2. * p[0] / 3.;
          t[1] = 0.25 * b - a * 2. * p[1] / 3.;
        }
      else
        {
          const double s = -0.5 * std::sin(M_PI * p.square()) * 2. * M_PI;
          t[0] = s * p[0];
          t[1] = s * p[1];
        }
      return t;
    }
  };

  /**
   * The sources that make ExactState solve the model: f_psi =
   * -div(g^ grad psi), f_g = -l^2 laplacian(g) + |mu - mu_s|_eta (g -
   * g_loc(mu)) with mu = |grad psi|_eps, the divergence and the laplacian
   * by central differences of the exact gradients (step 1e-5: errors of
   * about 1e-10, far below the discretisation's).
   */
  class Sources : public dealii::Function<2>
  {
  public:
    Sources(const NonlocalMaterial &m, const NonlocalRegularisation &r)
      : dealii::Function<2>(2)
      , mat(m)
      , reg(r)
    {}
    double value(const dealii::Point<2> &p, const unsigned int c) const override
    {
      const double h = 1e-5;
      if (c == 0)
        {
          const auto flux = [&](const dealii::Point<2> &x, const unsigned int k) {
            return exact.gradient(x, 0)[k] * reg.floored(exact.value(x, 1)).first;
          };
          double div = 0.;
          for (unsigned int k = 0; k < 2; ++k)
            {
              dealii::Point<2> a = p, b = p;
              a[k] += h;
              b[k] -= h;
              div += (flux(a, k) - flux(b, k)) / (2. * h);
            }
          return -div;
        }
      double lap = 0.;
      for (unsigned int k = 0; k < 2; ++k)
        {
          dealii::Point<2> a = p, b = p;
          a[k] += h;
          b[k] -= h;
          lap += (exact.gradient(a, 1)[k] - exact.gradient(b, 1)[k]) / (2. * h);
        }
      const double g = exact.value(p, 1);
      const double mu = std::sqrt(exact.gradient(p, 0).norm_square() +
                                  reg.stress * reg.stress);
      return -mat.length * mat.length * lap +
             reg.smooth_abs(mu - mat.mu_s()).first *
               (g - mat.local_fluidity(mu, reg.friction).first);
    }

  private:
    ExactState exact;
    NonlocalMaterial mat;
    NonlocalRegularisation reg;
  };

  std::unique_ptr<NonlocalSolver> manufactured_solver(const unsigned int degree,
                                                      const unsigned int refinements)
  {
    const NonlocalMaterial m = test_material(0.3);
    const NonlocalRegularisation reg;
    auto s = std::make_unique<NonlocalSolver>(
      geometry::SplitCylinder(1., M_PI / 6., 0.), std::array<NonlocalMaterial, 2>{m, m},
      reg, degree, MPI_COMM_WORLD);
    s->set_manufactured_problem(std::make_shared<ExactState>(),
                                std::make_shared<Sources>(m, reg));
    s->make_mesh(0.5, refinements);
    s->setup_system(false, 2.);
    return s;
  }
} // namespace

// J v against (R(u + h v) - R(u - h v)) / 2h at a smooth state with mu on
// both sides of mu_s, on a mesh with both materials of different lengths.
TEST(Nonlocal, JacobianMatchesFiniteDifferences)
{
  const std::array<NonlocalMaterial, 2> mats{test_material(0.2), test_material(0.05)};
  NonlocalSolver s(geometry::SplitCylinder(1., M_PI / 6., 0.1), mats,
                   NonlocalRegularisation(), 2, MPI_COMM_WORLD);
  s.make_mesh(0.5, 1);
  s.setup_system();
  dealii::VectorTools::interpolate(s.mapping(), s.dof_handler(), ExactState(),
                                   s.owned_solution());
  s.update_ghosts();
  NLA::MPI::Vector r0, rp, rm;
  s.assemble_system(s.solution(), r0);
  // a random direction, zero where the update is constrained
  NLA::MPI::Vector v(s.owned_dofs(), MPI_COMM_WORLD);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1., 1.);
  for (const auto i : s.owned_dofs())
    v[i] = uni(rng);
  v.compress(dealii::VectorOperation::insert);
  s.update_constraints().set_zero(v);
  NLA::MPI::Vector jv(s.owned_dofs(), MPI_COMM_WORLD);
  s.jacobian().vmult(jv, v);
  const double h = 1e-6;
  NLA::MPI::Vector up(s.owned_dofs(), s.relevant_dofs(), MPI_COMM_WORLD),
    um(s.owned_dofs(), s.relevant_dofs(), MPI_COMM_WORLD), tmp(s.owned_dofs(), MPI_COMM_WORLD);
  tmp = s.owned_solution();
  tmp.add(h, v);
  up = tmp;
  tmp = s.owned_solution();
  tmp.add(-h, v);
  um = tmp;
  s.assemble_residual(up, rp);
  s.assemble_residual(um, rm);
  NLA::MPI::Vector fd(rp);
  fd -= rm;
  fd /= 2. * h;
  NLA::MPI::Vector diff(fd);
  diff -= jv;
  std::cout << "|J v| = " << jv.l2_norm() << ", |J v - FD| = " << diff.l2_norm() << "\n";
  EXPECT_GT(jv.l2_norm(), 1.);
  EXPECT_LT(diff.l2_norm(), 1e-6 * jv.l2_norm());
}

// The manufactured solution at three resolutions: L2 errors of both
// fields fall at the rate p + 1 and H1 errors at p (at least p + 1/2 and
// p - 1/2 are required) for Q2.
TEST(Nonlocal, ManufacturedSolutionConverges)
{
  const ExactState exact;
  std::vector<std::array<double, 4>> e;
  for (const unsigned int k : {1u, 2u, 3u})
    {
      auto s = manufactured_solver(2, k);
      s->initialise();
      const auto rep = s->solve_newton(1e-11, 30);
      e.push_back(s->errors_against(exact));
      std::cout << "refinements " << k << ": " << s->n_active_cells() << " cells, "
                << rep.iterations << " Newton iterations, L2 w " << e.back()[0]
                << ", L2 g " << e.back()[1] << ", H1 psi " << e.back()[2] << ", H1 g "
                << e.back()[3] << "\n";
    }
  for (std::size_t k = 1; k < e.size(); ++k)
    {
      const double lw = std::log2(e[k - 1][0] / e[k][0]),
                   lg = std::log2(e[k - 1][1] / e[k][1]),
                   hw = std::log2(e[k - 1][2] / e[k][2]),
                   hg = std::log2(e[k - 1][3] / e[k][3]);
      std::cout << "rates: L2 psi " << lw << ", L2 g " << lg << ", H1 psi " << hw
                << ", H1 g " << hg << "\n";
      EXPECT_GT(lw, 2.5);
      EXPECT_GT(lg, 2.5);
      EXPECT_GT(hw, 1.5);
      EXPECT_GT(hg, 1.5);
    }
}

namespace
{
  /// The scene of the A -> 0 test: the default geometry (alpha = 30, R =
  /// 1) with two mu(I) materials, p = rho = V = 1 and d = kappa.
  const double limit_kappa = 0.02;
  const std::string limit_scene = R"(
subsection Geometry
  set Radius = 1
  set Interface angle = 30
end
subsection Rheology
  set Model = mu(I)
end
subsection Loading
  set Pressure = 1
  set Wall speed = 1
end
subsection Material 1
  set Static friction = 0.1
  set Friction increment = 0.2
  set Reference inertial number = 0.3
  set Grain diameter = 0.02
  set Grain density = 1
end
subsection Material 2
  set Static friction = 0.37
  set Friction increment = 0.23
  set Reference inertial number = 0.3
  set Grain diameter = 0.02
  set Grain density = 1
end
subsection Nonlinear solver
  set Final regularisation = 1e-5
  set Tolerance = 1e-9
end
subsection Output
  set Verbosity = 0
end
)";

  NonlocalMaterial limit_material(const RunParameters &p, const unsigned int m,
                                  const double length)
  {
    NonlocalMaterial x;
    x.law = p.material[m].law;
    x.length = length;
    x.kappa = limit_kappa;
    return x;
  }
} // namespace

// A -> 0: the nonlocal solution tends to the local mu(I) solution of the
// same scene (Q2, R/8 refined twice: 5280 cells). The nonlocal solves use
// the adaptive continuation from the unrefined R/8 mesh (cells at most 2 A d
// where g varies). Measured: |w - w_local|_L2 / V = 0.1405, 0.0889,
// 0.0495, 0.0246 at A d / R = 0.04, 0.02, 0.01, 0.005 (735 to 7887 cells),
// rates 0.66, 0.84, 1.01: the difference becomes linear in A d, as from the cut
// points' fans, where w differs by O(V) within about A d of the point.
// At that rate 1e-3 needs A d / R near 2e-4; the continuation stalls
// near 3.6e-3 on this scene (continuum/README.md, "The nonlocal model").
// Checked: the difference falls at each halving, the last halving at a
// rate of at least 0.9.
TEST(Nonlocal, VanishingAmplitudeApproachesTheLocalLaw)
{
  dealii::ParameterHandler prm;
  RunParameters p;
  read_parameters(limit_scene, prm, p, true);
  const unsigned int refinements = 2;
  AntiplaneSolver local(p, MPI_COMM_WORLD);
  local.make_mesh();
  local.refine_globally(refinements);
  local.setup_system();
  local.solve_continuation(p.solver.initial_regularisation,
                           p.solver.final_regularisation, p.solver.tolerance);
  std::vector<double> diff;
  for (const double l : {4e-2, 2e-2, 1e-2, 5e-3})
    {
      NonlocalSolver s(geometry::SplitCylinder(1., M_PI / 6., 0.),
                       {limit_material(p, 0, l), limit_material(p, 1, l)},
                       NonlocalRegularisation(), p.refinement.polynomial_degree,
                       MPI_COMM_WORLD);
      s.make_mesh(p.refinement.coarse_cell_size, 0);
      s.setup_system(false, 1.);
      s.continuation_cell_size = 2.;
      const double first = std::max(0.05 / l, 1.);
      s.set_amplitude_factor(first);
      s.initialise();
      s.solve_continuation(first, 0.5, 1e-9);
      s.compute_velocity();
      diff.push_back(s.w_difference(local.dof_handler(), local.solution(),
                                    local.mapping()));
      std::cout << "A d / R = " << l << " (" << s.n_active_cells()
                << " cells): |w - w_local|_L2 / V = " << diff.back() << "\n";
    }
  for (std::size_t k = 1; k < diff.size(); ++k)
    {
      const double rate = std::log2(diff[k - 1] / diff[k]);
      std::cout << "rate " << rate << "\n";
      EXPECT_GT(rate, 0.5);
    }
  EXPECT_GT(std::log2(diff[2] / diff[3]), 0.9);
  EXPECT_LT(diff.back(), 0.03);
}



// Several processes give the fields of one: the A d / R = 0.04 scene of
// the A -> 0 test solved on all processes and by each alone, compared at
// points across the disk (w, psi, g) to the round-off of the parallel
// linear algebra and Newton's tolerance.
TEST(Mpi, NonlocalTwoProcessesGiveTheFieldsOfOne)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) < 2)
    GTEST_SKIP() << "run with mpirun -np 2";
  dealii::ParameterHandler prm;
  RunParameters p;
  read_parameters(limit_scene, prm, p, true);
  const double l = 0.04;
  const auto solve = [&](const MPI_Comm comm) {
    auto s = std::make_unique<NonlocalSolver>(
      geometry::SplitCylinder(1., M_PI / 6., 0.),
      std::array<NonlocalMaterial, 2>{limit_material(p, 0, l), limit_material(p, 1, l)},
      NonlocalRegularisation(), 2, comm);
    s->make_mesh(p.refinement.coarse_cell_size, 1);
    s->setup_system(false, 1.);
    s->set_amplitude_factor(1.25);
    s->initialise();
    s->solve_continuation(1.25, 0.5, 1e-10);
    s->compute_velocity();
    return s;
  };
  const auto parallel = solve(MPI_COMM_WORLD);
  const auto serial = solve(MPI_COMM_SELF);
  double largest = 0.;
  unsigned int compared = 0;
  for (double x = -0.9; x <= 0.9; x += 0.15)
    for (double y = -0.9; y <= 0.9; y += 0.15)
      {
        if (std::hypot(x, y) > 0.95)
          continue;
        const auto a = parallel->point_value(dealii::Point<2>(x, y));
        const auto b = serial->point_value(dealii::Point<2>(x, y));
        for (unsigned int k = 0; k < 3; ++k)
          {
            ASSERT_TRUE(std::isfinite(a[k]) && std::isfinite(b[k])) << x << " " << y;
            largest = std::max(largest, std::abs(a[k] - b[k]) / std::max(1., std::abs(b[k])));
          }
        ++compared;
      }
  std::cout << compared << " points, largest difference " << largest << "\n";
  EXPECT_GT(compared, 100u);
  EXPECT_LT(largest, 1e-7);
}
