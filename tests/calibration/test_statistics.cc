// Statistics and fits of the calibration, against series and
// data with known answers.
#include <gtest/gtest.h>

#include <shearzone/calibration/fit.h>
#include <shearzone/calibration/statistics.h>

#include <cmath>
#include <random>

using namespace shearzone::calibration;

namespace
{
  /// AR(1) series x_{k+1} = a x_k + s e_k, e ~ N(0, 1), started stationary.
  std::vector<double> ar1(const std::size_t n, const double a, const double s,
                          std::mt19937_64 &rng)
  {
    std::normal_distribution<double> e(0., 1.);
    std::vector<double> x(n);
    double v = e(rng) * s / std::sqrt(1. - a * a);
    for (auto &y : x)
      {
        y = v;
        v = a * v + s * e(rng);
      }
    return x;
  }
} // namespace

// The standard error of the mean of an AR(1) series is known exactly:
// sigma^2 (1 + a) / ((1 - a) n) with sigma^2 = s^2 / (1 - a^2).
TEST(Blocking, ErrorOfCorrelatedSeries)
{
  std::mt19937_64 rng(7);
  for (const double a : {0., 0.5, 0.9, 0.98})
    {
      const std::size_t n = 1 << 16;
      const double exact =
        std::sqrt(1. / (1. - a * a) * (1. + a) / (1. - a) / n);
      double sum = 0.;
      const int reps = 40;
      for (int r = 0; r < reps; ++r)
        {
          const BlockAverage b = block_average(ar1(n, a, 1., rng));
          EXPECT_TRUE(b.converged) << "a = " << a;
          sum += b.error;
        }
      // the mean estimate over 40 series: its own scatter is a few percent
      EXPECT_NEAR(sum / reps / exact, 1., 0.08) << "a = " << a;
    }
}

// The error bars cover: |mean| < error in about 68 % of independent series.
TEST(Blocking, Coverage)
{
  std::mt19937_64 rng(11);
  int inside = 0;
  const int reps = 400;
  for (int r = 0; r < reps; ++r)
    {
      const BlockAverage b = block_average(ar1(1 << 13, 0.9, 1., rng));
      inside += std::fabs(b.mean) < b.error;
    }
  // binomial standard deviation of the fraction: 0.023
  EXPECT_NEAR(inside / double(reps), 0.683, 0.07);
}

// The same known error from the integrated autocorrelation time, and its
// coverage.
TEST(Autocorrelation, ErrorAndCoverage)
{
  std::mt19937_64 rng(13);
  for (const double a : {0., 0.5, 0.9, 0.98})
    {
      const std::size_t n = 1 << 15;
      const double exact =
        std::sqrt(1. / (1. - a * a) * (1. + a) / (1. - a) / n);
      double sum = 0.;
      const int reps = 40;
      for (int r = 0; r < reps; ++r)
        {
          const AutocorrelationAverage b =
            autocorrelation_average(ar1(n, a, 1., rng));
          EXPECT_TRUE(b.converged) << "a = " << a;
          sum += b.error;
        }
      EXPECT_NEAR(sum / reps / exact, 1., 0.06) << "a = " << a;
    }
  int inside = 0;
  const int reps = 400;
  for (int r = 0; r < reps; ++r)
    {
      // 1000 samples, tau_int = 9.5: the size of a calibration window
      const AutocorrelationAverage b =
        autocorrelation_average(ar1(1000, 0.9, 1., rng));
      inside += std::fabs(b.mean) < b.error;
    }
  EXPECT_NEAR(inside / double(reps), 0.683, 0.07);
  // too short for its correlation time: flagged
  EXPECT_FALSE(autocorrelation_average(ar1(400, 0.99, 1., rng)).converged);
}

// A series much shorter than its correlation time is flagged.
TEST(Blocking, TooShortIsFlagged)
{
  std::mt19937_64 rng(3);
  const BlockAverage b = block_average(ar1(256, 0.999, 1., rng));
  EXPECT_FALSE(b.converged);
  EXPECT_THROW(block_average(std::vector<double>(10, 1.)),
               std::invalid_argument);
}

// MSER-5 removes a start-up transient: the mean of what is kept is
// unbiased, while the mean of the whole series is not.
TEST(Mser, RemovesTransient)
{
  std::mt19937_64 rng(5);
  std::vector<double> x = ar1(8000, 0.8, 0.05, rng);
  for (std::size_t k = 0; k < x.size(); ++k)
    x[k] += 0.5 * std::exp(-double(k) / 300.);
  const std::size_t d = mser_truncation(x);
  // the transient (0.5 exp(-k/300)) falls below the noise (standard
  // deviation 0.083) after about 550 samples
  EXPECT_GT(d, 400u);
  EXPECT_LT(d, 4000u);
  const BlockAverage kept =
    block_average(std::vector<double>(x.begin() + d, x.end()));
  const BlockAverage whole = block_average(x);
  EXPECT_LT(std::fabs(kept.mean), 3. * kept.error);
  EXPECT_GT(std::fabs(whole.mean), 5. * kept.error);
}

// The drift test: a stationary series passes, a trend of a few standard
// errors does not.
TEST(Drift, StationaryAndTrend)
{
  std::mt19937_64 rng(9);
  std::vector<double> x = ar1(1 << 14, 0.9, 1., rng);
  EXPECT_LT(drift(x).z, 3.);
  const double e = block_average(x).error;
  for (std::size_t k = 0; k < x.size(); ++k)
    x[k] += 40. * e * k / double(x.size());
  EXPECT_GT(drift(x).z, 5.);
}

namespace
{
  const std::vector<double> sweep{1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1};

  std::vector<FrictionPoint> synthetic(const LawForm form,
                                       const std::array<double, 3> &c,
                                       const double noise,
                                       std::mt19937_64 &rng)
  {
    std::normal_distribution<double> e(0., 1.);
    std::vector<FrictionPoint> pts;
    for (const double I : sweep)
      {
        const double g =
          form == LawForm::mu_i ? I / (c[2] + I) : std::pow(I, c[2]);
        pts.push_back({I, c[0] + c[1] * g + noise * e(rng), noise});
      }
    return pts;
  }
} // namespace

// Noise-free data of each law are fitted exactly.
TEST(Fit, ExactData)
{
  std::mt19937_64 rng(1);
  const std::array<double, 3> mu_i{0.38, 0.26, 0.279}, power{0.1, 0.6, 0.5};
  std::vector<FrictionPoint> exact_mu_i = synthetic(LawForm::mu_i, mu_i, 0., rng);
  for (auto &q : exact_mu_i)
    q.error = 1e-3;
  const LawFit a = fit_law(exact_mu_i, LawForm::mu_i);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(a.parameters[k], mu_i[k], 1e-6 * (1. + mu_i[k]));
  EXPECT_NEAR(a.mu_i().mu_2, 0.64, 1e-6);
  std::vector<FrictionPoint> exact = synthetic(LawForm::power_law, power, 0., rng);
  for (auto &q : exact)
    q.error = 1e-3;
  const LawFit b = fit_law(exact, LawForm::power_law);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(b.parameters[k], power[k], 1e-6);
  EXPECT_LT(b.chi2, 1e-12);
}

// Identity test of the pipeline with noise: over many synthetic data sets
// the fitted quasi-static friction lies within its error bar about 68 % of
// the time, and the parameters are unbiased.
TEST(Fit, NoisyDataCoverage)
{
  std::mt19937_64 rng(2);
  for (const LawForm form : {LawForm::mu_i, LawForm::power_law})
    {
      const std::array<double, 3> c = form == LawForm::mu_i ?
                                        std::array<double, 3>{0.1, 0.4, 0.05} :
                                        std::array<double, 3>{0.1, 0.6, 0.5};
      int inside = 0;
      double bias = 0.;
      const int reps = 300;
      for (int r = 0; r < reps; ++r)
        {
          const LawFit f = fit_law(synthetic(form, c, 0.005, rng), form);
          inside += std::fabs(f.parameters[0] - c[0]) < f.error(0);
          bias += f.parameters[0] - c[0];
        }
      // the error bars are scaled up when chi2/dof > 1, never down, so
      // the coverage is at least the nominal one, within the binomial
      // scatter (0.027)
      EXPECT_GT(inside / double(reps), 0.62) << static_cast<int>(form);
      EXPECT_LT(inside / double(reps), 0.92) << static_cast<int>(form);
      EXPECT_LT(std::fabs(bias / reps), 0.002) << static_cast<int>(form);
    }
}

// Fewer than three points or a zero error bar is refused.
TEST(Fit, BadInput)
{
  EXPECT_THROW(fit_law({{1e-2, 0.3, 0.01}, {1e-1, 0.4, 0.01}}, LawForm::mu_i),
               std::invalid_argument);
  EXPECT_THROW(fit_law({{1e-2, 0.3, 0.01}, {3e-2, 0.35, 0.}, {1e-1, 0.4, 0.01}},
                       LawForm::mu_i),
               std::invalid_argument);
}
