// Friction laws, their dissipation potential, and the calibration table:
// derivatives against finite differences, the table written and read back,
// strict reading, standard errors against sampling.
#include <shearzone/common/errors.h>
#include <shearzone/rheology/calibration_table.h>
#include <shearzone/rheology/mu_i.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

using namespace shearzone;
using namespace shearzone::rheology;

namespace
{
  /// A material of each form, with a covariance of its fit.
  CalibratedMaterial material(const LawForm form)
  {
    CalibratedMaterial m;
    m.form = form;
    m.mu = form == LawForm::power_law ? 0. : 0.5;
    m.mu_i = {0.36, 0.8, 0.4};
    m.power = {0.1, 0.4, 0.45};
    m.mu_s_error = 0.003;
    m.mu_2_error = 0.05;
    m.I_0_error = 0.1;
    m.mu_0_error = 0.004;
    m.a_error = 0.02;
    m.b_error = 0.03;
    // positive definite, correlated (as fits are: c_0 and c_1 against theta)
    const Covariance c = {{{1.6e-5, -2e-5, 1e-5},
                           {-2e-5, 4e-4, 3e-4},
                           {1e-5, 3e-4, 9e-4}}};
    m.mu_i_covariance = m.power_covariance = c;
    m.chi2_mu_i = 1.5;
    m.chi2_power = 0.7;
    m.points = 5;
    m.I_min = 1e-3;
    m.I_max = 0.1;
    return m;
  }

  std::string input_error(const std::string &file)
  {
    try
      {
        CalibrationTable::read(file);
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  void write(const std::string &file, const std::string &text)
  {
    std::ofstream out(file);
    out << text;
  }
} // namespace

// Phi' and Phi'' of both forms against central differences of Phi and Phi'.
TEST(Potential, DerivativesMatchFiniteDifferences)
{
  const double k = 1.15e-3 * std::sqrt(2500. / 100.);
  for (const FrictionLaw law :
       {FrictionLaw(MuI{0.36, 0.8, 0.4}), FrictionLaw(PowerLaw{0.1, 0.4, 0.45}),
        FrictionLaw(PowerLaw{0.2, 0.3, 1.7})})
    {
      const DissipationPotential phi(law, k);
      EXPECT_FALSE(phi.rate_independent());
      EXPECT_EQ(phi.value(0.), 0.);
      for (const double g : {1e-3, 0.1, 2., 50.})
        {
          // central differences: truncation O(h^2), round-off eps f / h
          const double h = 1e-4 * g, eps = 1e-16;
          EXPECT_NEAR(phi.first_derivative(g),
                      (phi.value(g + h) - phi.value(g - h)) / (2. * h),
                      1e-6 * phi.first_derivative(g) +
                        10. * eps * phi.value(g) / h);
          EXPECT_NEAR(phi.second_derivative(g),
                      (phi.first_derivative(g + h) -
                       phi.first_derivative(g - h)) / (2. * h),
                      1e-6 * std::fabs(phi.second_derivative(g)) +
                        10. * eps * phi.first_derivative(g) / h);
          EXPECT_DOUBLE_EQ(phi.first_derivative(g), law.mu(k * g));
        }
      // convex and increasing
      EXPECT_GT(phi.second_derivative(1.), 0.);
      // quasi-static: the friction at I = 0
      const DissipationPotential qs(law, 0.);
      EXPECT_TRUE(qs.rate_independent());
      EXPECT_DOUBLE_EQ(qs.value(3.), 3. * law.static_friction());
      EXPECT_EQ(qs.second_derivative(3.), 0.);
    }
  EXPECT_DOUBLE_EQ(FrictionLaw(PowerLaw{0.1, 0.4, 0.45}).dense_flow_friction(),
                   0.5);
  EXPECT_DOUBLE_EQ(FrictionLaw(MuI{0.36, 0.8, 0.4}).dense_flow_friction(), 0.8);
}

TEST(Table, WrittenAndReadBack)
{
  CalibrationTable t;
  t.materials = {material(LawForm::power_law), material(LawForm::mu_i)};
  t.materials[1].I_0_error = HUGE_VAL;
  t.write("rheology-table.csv");
  const CalibrationTable r = CalibrationTable::read("rheology-table.csv");
  ASSERT_EQ(r.materials.size(), 2u);
  EXPECT_TRUE(r.has_covariances);
  EXPECT_EQ(r.text(), t.text());
  const CalibratedMaterial &p = r.find(0., "test");
  EXPECT_EQ(p.form, LawForm::power_law);
  EXPECT_NEAR(p.power.b, 0.45, 1e-12);
  EXPECT_NEAR(p.mu_eff(), 0.1, 1e-12);
  EXPECT_NEAR(p.mu_eff_error(), 0.004, 1e-12);
  EXPECT_NEAR(p.evaluate(0.01), 0.1 + 0.4 * std::pow(0.01, 0.45), 1e-9);
  EXPECT_NEAR(p.power_covariance[1][2], 3e-4, 1e-15);
  EXPECT_TRUE(std::isinf(r.find(0.5, "test").I_0_error));
  EXPECT_TRUE(std::isinf(r.find(0.5, "test").standard_error(0.01)));
  // a friction not in the table is named with the ones that are
  try
    {
      r.find(0.3, "--mu 0.3");
      ADD_FAILURE() << "found mu = 0.3";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("it has mu = 0, 0.5"),
                std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--mu 0.3"), std::string::npos);
    }
}

// A table without the covariance columns reads; its standard errors away
// from I = 0 are unknown, not invented.
TEST(Table, WithoutCovariancesTheErrorsAtFiniteIAreUnknown)
{
  CalibrationTable t;
  t.materials = {material(LawForm::power_law)};
  std::string text = t.text();
  // drop the twelve covariance columns of the header and the row, and the
  // three of the nonlocal amplitude after them
  std::istringstream in(text);
  std::string out, line;
  while (std::getline(in, line))
    {
      std::size_t cut = line.size();
      for (int k = 0; k < 15; ++k)
        cut = line.rfind(',', cut - 1);
      out += line.substr(0, cut) + "\n";
    }
  write("rheology-old.csv", out);
  const CalibrationTable r = CalibrationTable::read("rheology-old.csv");
  EXPECT_FALSE(r.has_covariances);
  const CalibratedMaterial &m = r.materials.at(0);
  EXPECT_NEAR(m.standard_error(0.), 0.004, 1e-12);
  EXPECT_TRUE(std::isnan(m.standard_error(0.01)));
  EXPECT_NEAR(m.evaluate(0.01), material(LawForm::power_law).evaluate(0.01),
              1e-9);
}

// The nonlocal amplitude's fits are pooled into the table: the weighted
// mean of a material's fits, its error scaled by their scatter (Birge
// ratio); one fit keeps its own; a material without fits has none. The
// values below are worked by hand: A = 0.363 +- 0.041 and 0.478 +- 0.024
// give 0.44865 and a chi^2 of 5.86 on one degree of freedom, so the error
// 0.0207 of the mean becomes 0.0501.
TEST(Table, NonlocalAmplitudesArePooledWrittenAndReadBack)
{
  CalibrationTable t;
  t.materials = {material(LawForm::power_law), material(LawForm::mu_i),
                 material(LawForm::mu_i)};
  t.materials[2].mu = 0.7;
  t.file = "the table";
  write("rheology-amplitudes.csv",
        "run,material,A,A_err,A_stations\n"
        "A_alpha0,mu = 0.5,0.363,0.041,0.3 0.4\n"
        "C_alpha0,mu=0.5,0.478,0.024,0.4 0.5\n"
        "A_alpha0,mu = 0,0.4538,0.0484,0.4 0.5\n");
  t.add_nonlocal_amplitudes("rheology-amplitudes.csv");
  t.write("rheology-table-A.csv");
  const CalibrationTable r = CalibrationTable::read("rheology-table-A.csv");
  EXPECT_EQ(r.text(), t.text());
  const CalibratedMaterial &a = r.find(0.5, "test"), &b = r.find(0., "test");
  ASSERT_TRUE(a.has_nonlocal_amplitude());
  EXPECT_NEAR(a.nonlocal_amplitude, 0.44865, 1e-5);
  EXPECT_NEAR(a.nonlocal_amplitude_error, 0.05014, 1e-5);
  EXPECT_EQ(a.nonlocal_amplitude_runs, "A_alpha0;C_alpha0");
  ASSERT_TRUE(b.has_nonlocal_amplitude());
  EXPECT_NEAR(b.nonlocal_amplitude, 0.4538, 1e-12);
  EXPECT_NEAR(b.nonlocal_amplitude_error, 0.0484, 1e-12);
  EXPECT_FALSE(r.find(0.7, "test").has_nonlocal_amplitude());
  // a material the table lacks, a fit without error: named with the line
  const auto error = [&](const std::string &fits) {
    write("rheology-amplitudes-bad.csv", "run,material,A,A_err\n" + fits);
    try
      {
        CalibrationTable u = t;
        u.add_nonlocal_amplitudes("rheology-amplitudes-bad.csv");
      }
    catch (const InputError &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  const std::string unknown = error("x,mu = 0.3,0.4,0.01\n");
  EXPECT_NE(unknown.find("line 2"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("mu = 0.3"), std::string::npos) << unknown;
  const std::string no_error = error("x,mu = 0.5,0.4,0.01\ny,mu = 0.5,0.4,0\n");
  EXPECT_NE(no_error.find("line 3"), std::string::npos) << no_error;
  EXPECT_NE(error("x,mu = 0.5,abc,0.01\n").find("'A'"), std::string::npos);
}

TEST(Table, BadEntriesNameFileLineAndColumn)
{
  CalibrationTable t;
  t.materials = {material(LawForm::power_law), material(LawForm::mu_i)};
  const std::string good = t.text();
  const auto edited = [&](const std::string &from, const std::string &to,
                          const std::size_t start = 0) {
    std::string s = good;
    const auto at = s.find(from, start);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    write("rheology-bad.csv", s);
    return input_error("rheology-bad.csv");
  };
  const std::size_t row3 = good.find('\n', good.find('\n') + 1) + 1;
  // mu_eff of the second material (line 3, column 2)
  const std::string garbage = edited(",0.36,", ",0.36x,", row3);
  EXPECT_NE(garbage.find("'rheology-bad.csv', line 3, column 2 ('mu_eff'): "
                         "'0.36x' is not a number"),
            std::string::npos) << garbage;
  EXPECT_NE(edited("power law", "powr law").find("'powr law' is not a law's "
                                                  "form"),
            std::string::npos);
  EXPECT_NE(edited(",0.36,", ",0.37,", row3).find("is not the quasi-static "
                                                   "value"),
            std::string::npos);
  EXPECT_NE(edited("mu_s_err", "mu_s_error").find("has no column 'mu_s_err'"),
            std::string::npos);
  EXPECT_NE(edited(",5,", ",5,7,").find("fields for"), std::string::npos);
  EXPECT_NE(edited(",0.003,", ",-0.003,").find("is not a standard error"),
            std::string::npos);
  EXPECT_NE(edited(",5,", ",5.5,").find("not a count of points"),
            std::string::npos);
  EXPECT_NE(input_error("rheology-no-such.csv").find("cannot be read"),
            std::string::npos);
  write("rheology-empty.csv", "");
  EXPECT_NE(input_error("rheology-empty.csv").find("is empty"),
            std::string::npos);
}

// The linearised standard error against the spread of the law over
// parameters drawn from the fit's covariance (small errors: the two agree
// to the sampling error).
TEST(Table, StandardErrorAgreesWithSampledParameters)
{
  for (const LawForm form : {LawForm::power_law, LawForm::mu_i})
    {
      CalibratedMaterial m = material(form);
      // a tenth of the errors: the law is linear enough over them
      for (auto &row : m.power_covariance)
        for (double &c : row)
          c *= 0.01;
      m.mu_i_covariance = m.power_covariance;
      const Covariance &c = m.power_covariance;
      // Cholesky factor of the covariance
      double L[3][3] = {};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j <= i; ++j)
          {
            double s = c[i][j];
            for (int k = 0; k < j; ++k)
              s -= L[i][k] * L[j][k];
            L[i][j] = i == j ? std::sqrt(s) : s / L[j][j];
          }
      std::mt19937_64 rng(11);
      std::normal_distribution<double> normal;
      for (const double I : {1e-3, 1e-2, 1e-1})
        {
          const int n = 40000;
          double sum = 0., sum2 = 0.;
          for (int s = 0; s < n; ++s)
            {
              const double z[3] = {normal(rng), normal(rng), normal(rng)};
              double d[3] = {};
              for (int i = 0; i < 3; ++i)
                for (int k = 0; k <= i; ++k)
                  d[i] += L[i][k] * z[k];
              double mu = 0.;
              if (form == LawForm::power_law)
                mu = (m.power.mu_0 + d[0]) +
                     (m.power.a + d[1]) * std::pow(I, m.power.b + d[2]);
              else
                {
                  const double c0 = m.mu_i.mu_s + d[0],
                               c1 = m.mu_i.mu_2 - m.mu_i.mu_s + d[1],
                               I0 = m.mu_i.I_0 + d[2];
                  mu = c0 + c1 * I / (I0 + I);
                }
              sum += mu;
              sum2 += mu * mu;
            }
          const double sampled = std::sqrt(sum2 / n - (sum / n) * (sum / n));
          EXPECT_NEAR(m.standard_error(I), sampled, 0.03 * sampled)
            << form_name(form) << ", I = " << I;
        }
    }
}

TEST(Table, CalibratedNames)
{
  EXPECT_EQ(parse_calibrated_name("mu = 0.5", "Material 1"), 0.5);
  EXPECT_EQ(parse_calibrated_name("mu=0", "Material 1"), 0.);
  for (const std::string bad : {"sand", "mu = ", "mu = 0.5x", "0.5"})
    EXPECT_THROW(parse_calibrated_name(bad, "Material 2"), InputError) << bad;
}
