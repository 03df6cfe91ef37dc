// Manufactured solutions of the regularised antiplane operator beyond the
// quasi-static eps = 0.7 case of test_newton.cc: the mu(I) rheology (its
// potential Phi of rheology/mu_i.h, Phi'' > 0) at eps = 1e-3 V/R, and the
// quasi-static rheology at eps = 1e-2 V/R, with Q1 and Q2 elements. The
// chosen u has |grad u| >= 0.6 on the disk, so that at these eps the
// operator is the unregularised one to O(eps^2) and the source term stays
// smooth; the Newton solve is reached by the solver's continuation over eps.
// continuum/README.md: Q_p converges at p + 1 in L2 and p in H1.
#include <deal.II/base/function.h>

#include <gtest/gtest.h>
#include <shearzone/continuum/solver.h>

#include <cctype>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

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

  /// u = x + 0.3 sin(1.3 x + 0.4) cos(0.9 y) + 0.2 x y on the unit disk:
  /// du/dx >= 1 - 0.39 - 0.2 = 0.41, |grad u| bounded away from 0.
  class Exact : public Function<2>
  {
  public:
    double value(const Point<2> &p, const unsigned int = 0) const override
    {
      return p[0] + 0.3 * std::sin(1.3 * p[0] + 0.4) * std::cos(0.9 * p[1]) +
             0.2 * p[0] * p[1];
    }
    Tensor<1, 2> gradient(const Point<2> &p,
                          const unsigned int = 0) const override
    {
      const double a = 1.3 * p[0] + 0.4, b = 0.9 * p[1];
      return Tensor<1, 2>(
        {1. + 0.39 * std::cos(a) * std::cos(b) + 0.2 * p[1],
         -0.27 * std::sin(a) * std::sin(b) + 0.2 * p[0]});
    }
    Tensor<2, 2> hessian(const Point<2> &p) const
    {
      const double a = 1.3 * p[0] + 0.4, b = 0.9 * p[1];
      Tensor<2, 2> H;
      H[0][0] = -0.507 * std::sin(a) * std::cos(b);
      H[1][1] = -0.243 * std::sin(a) * std::cos(b);
      H[0][1] = H[1][0] = -0.351 * std::cos(a) * std::sin(b) + 0.2;
      return H;
    }
  };

  /**
   * f = -div(p Phi'(s) grad u / s), s = sqrt(|grad u|^2 + eps^2):
   * with grad s = H g / s,
   *   f = -p [Phi'(s)/s tr H + (Phi''(s) - Phi'(s)/s) (g . H g) / s^2].
   */
  class Source : public Function<2>
  {
  public:
    Source(const rheology::DissipationPotential &phi, double p, double eps)
      : phi(phi)
      , p(p)
      , eps(eps)
    {}
    double value(const Point<2> &x, const unsigned int = 0) const override
    {
      const Tensor<1, 2> g = exact.gradient(x);
      const Tensor<2, 2> H = exact.hessian(x);
      const double s = std::sqrt(g.norm_square() + eps * eps);
      const double d1 = phi.first_derivative(s), d2 = phi.second_derivative(s);
      return -p * (d1 / s * trace(H) + (d2 - d1 / s) * (g * (H * g)) / (s * s));
    }

  private:
    Exact exact;
    rheology::DissipationPotential phi;
    double p, eps;
  };

  struct Case
  {
    const char *name;
    bool mu_i;
    double eps; // V/R, V = R = 1
    unsigned int degree;
  };

  std::ostream &operator<<(std::ostream &os, const Case &c)
  {
    return os << c.name << "_Q" << c.degree;
  }

  /// Both materials alike (the source is one function): mu_s 0.3; for
  /// mu(I) mu_2 - mu_s = 0.4, I_0 = 0.3, k = d sqrt(rho/p) = 0.2 s, so
  /// I = k |grad u| spans about 0.1 to 0.35, around I_0.
  RunParameters parameters(const Case &c)
  {
    std::string material = "  set Static friction = 0.3\n";
    if (c.mu_i)
      material += "  set Friction increment = 0.4\n"
                  "  set Reference inertial number = 0.3\n"
                  "  set Grain diameter = 0.01\n"
                  "  set Grain density = 1600\n";
    return parameters_from(
      "subsection Mesh refinement\n  set Polynomial degree = " +
      std::to_string(c.degree) + "\nend\n" + "subsection Material 1\n" +
      material + "end\nsubsection Material 2\n" + material + "end\n" +
      "subsection Rheology\n  set Model = " +
      std::string(c.mu_i ? "mu(I)" : "quasi-static") + "\nend\n" + R"(
subsection Loading
  set Pressure = 4
  set Wall speed = 1
end
subsection Nonlinear solver
  # far below the discretisation error (Q2 reaches about 1e-6 in L2)
  set Tolerance = 1e-13
  set Intermediate tolerance = 1e-6
end
subsection Output
  set Verbosity = 0
end
)");
  }
} // namespace

class ManufacturedSmallEps : public ::testing::TestWithParam<Case>
{};

TEST_P(ManufacturedSmallEps, ConvergeAtTheOptimalRates)
{
  const Case c = GetParam();
  const RunParameters p = parameters(c);
  const double pressure = p.loading.pressure;
  const rheology::DissipationPotential phi = p.potential(0);
  if (c.mu_i)
    {
      // the rate-dependent law is in force: Phi'' > 0 at |grad u| ~ 1
      ASSERT_FALSE(phi.rate_independent());
      ASSERT_GT(phi.second_derivative(1.), 0.05);
      ASSERT_NEAR(phi.first_derivative(1.), 0.3 + 0.4 * 0.2 / (0.3 + 0.2),
                  1e-12);
    }
  else
    ASSERT_TRUE(phi.rate_independent());
  std::vector<double> l2, h1, h;
  const unsigned int first = c.degree == 1 ? 1 : 0;
  for (unsigned int level = first; level <= first + 3; ++level)
    {
      AntiplaneSolver s(p, MPI_COMM_WORLD);
      s.set_manufactured_problem(std::make_shared<Exact>(),
                                 std::make_shared<Source>(phi, pressure,
                                                          c.eps));
      s.make_mesh();
      s.refine_globally(level);
      s.setup_system();
      s.solve_continuation(0.7, c.eps, p.solver.tolerance);
      const auto [e0, e1] = s.errors_against(Exact());
      l2.push_back(e0);
      h1.push_back(e1);
      h.push_back(s.min_cell_size());
    }
  for (std::size_t k = 1; k < l2.size(); ++k)
    {
      // uniform refinement halves every cell
      const double rate_l2 = std::log2(l2[k - 1] / l2[k]);
      const double rate_h1 = std::log2(h1[k - 1] / h1[k]);
      std::cout << std::defaultfloat << std::setprecision(4) << c
                << " refinement " << k << ": h " << h[k] << ", L2 " << l2[k]
                << " (rate " << rate_l2 << "), H1 " << h1[k] << " (rate "
                << rate_h1 << ")" << std::endl;
      // the theory of the element: H1 p +- 0.2, L2 p + 1 +- 0.2. Measured:
      // mu(I) Q1 L2 1.98 .. 2.00, H1 1.00; Q2 3.01 .. 3.03, 2.00 .. 2.01;
      // quasi-static Q1 H1 0.99 .. 1.00, Q2 1.94 .. 2.12.
      EXPECT_NEAR(rate_h1, double(c.degree), 0.2) << c << " refinement " << k;
      if (c.mu_i)
        EXPECT_NEAR(rate_l2, c.degree + 1., 0.2) << c << " refinement " << k;
      else
        {
          // Quasi-static at eps = 1e-2: the linearised operator's stiffness
          // along grad u is eps^2 / s^2 ~ 1e-4 of the transverse one (Phi''
          // = 0), so the duality (Aubin-Nitsche) constant grows like
          // s^2 / eps^2 and L2 is not yet at p + 1 on these meshes:
          // measured Q1 1.65, 1.50, 1.46; Q2 2.58, 2.33, 2.96 (the same
          // with Tolerance 1e-15: not the Newton stopping). Asserted: above
          // p + 0.3, at most p + 1.2.
          EXPECT_GT(rate_l2, c.degree + 0.3) << c << " refinement " << k;
          EXPECT_LT(rate_l2, c.degree + 1.2) << c << " refinement " << k;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(
  SmallEps,
  ManufacturedSmallEps,
  ::testing::Values(Case{"muI_eps1e-3", true, 1e-3, 1},
                    Case{"muI_eps1e-3", true, 1e-3, 2},
                    Case{"quasistatic_eps1e-2", false, 1e-2, 1},
                    Case{"quasistatic_eps1e-2", false, 1e-2, 2}),
  [](const ::testing::TestParamInfo<Case> &info) {
    std::string n = info.param.name;
    for (char &ch : n)
      if (!std::isalnum(static_cast<unsigned char>(ch)))
        ch = '_';
    return n + "_Q" + std::to_string(info.param.degree);
  });
