#include <shearzone/calibration/fit.h>

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

namespace shearzone::calibration
{
  namespace
  {
    /// g(I; theta) and dg/dtheta of each form.
    double basis(const LawForm form, const double I, const double theta,
                 double &derivative)
    {
      if (form == LawForm::mu_i)
        {
          derivative = -I / ((theta + I) * (theta + I));
          return I / (theta + I);
        }
      const double g = std::pow(I, theta);
      derivative = std::log(I) * g;
      return g;
    }

    /// Search interval of theta; the mu(I) law's I_0 is searched in log.
    void theta_interval(const LawForm form, double &lo, double &hi, bool &log)
    {
      if (form == LawForm::mu_i)
        {
          lo = 1e-5;
          hi = 1e3;
          log = true;
        }
      else
        {
          lo = 0.02;
          hi = 3.;
          log = false;
        }
    }

    /// chi^2 of the best (c_0, c_1) at @p theta.
    double profile(const std::vector<FrictionPoint> &pts, const LawForm form,
                   const double theta, double &c0, double &c1)
    {
      Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      for (const auto &q : pts)
        {
          double dg;
          const double g = basis(form, q.I, theta, dg);
          const double w = 1. / (q.error * q.error);
          a(0, 0) += w;
          a(0, 1) += w * g;
          a(1, 1) += w * g * g;
          b(0) += w * q.mu;
          b(1) += w * g * q.mu;
        }
      a(1, 0) = a(0, 1);
      const Eigen::Vector2d c = a.ldlt().solve(b);
      c0 = c(0);
      c1 = c(1);
      double chi2 = 0.;
      for (const auto &q : pts)
        {
          double dg;
          const double r = (q.mu - c0 - c1 * basis(form, q.I, theta, dg)) /
                           q.error;
          chi2 += r * r;
        }
      return chi2;
    }
  } // namespace

  LawFit fit_law(const std::vector<FrictionPoint> &points, const LawForm form)
  {
    if (points.size() < 3)
      throw std::invalid_argument(
        "a friction law has 3 parameters and needs at least 3 points, got " +
        std::to_string(points.size()));
    for (const auto &q : points)
      if (!(q.error > 0.) || !(q.I > 0.) || !std::isfinite(q.mu))
        throw std::invalid_argument(
          "every point needs I > 0, a finite mu and an error > 0");
    double lo, hi;
    bool log;
    theta_interval(form, lo, hi, log);
    const auto at = [&](const double s) {
      return log ? std::exp(std::log(lo) + s * (std::log(hi) - std::log(lo))) :
                   lo + s * (hi - lo);
    };
    // grid, then golden sections around the best grid point
    const int n_grid = 400;
    double c0, c1, best = HUGE_VAL;
    int k_best = 0;
    for (int k = 0; k <= n_grid; ++k)
      {
        const double chi2 = profile(points, form, at(k / double(n_grid)), c0, c1);
        if (chi2 < best)
          {
            best = chi2;
            k_best = k;
          }
      }
    double a = std::max(0, k_best - 1) / double(n_grid);
    double b = std::min(n_grid, k_best + 1) / double(n_grid);
    const double golden = 0.5 * (std::sqrt(5.) - 1.);
    double s1 = b - golden * (b - a), s2 = a + golden * (b - a);
    double f1 = profile(points, form, at(s1), c0, c1);
    double f2 = profile(points, form, at(s2), c0, c1);
    for (int it = 0; it < 100 && b - a > 1e-12; ++it)
      if (f1 < f2)
        {
          b = s2;
          s2 = s1;
          f2 = f1;
          s1 = b - golden * (b - a);
          f1 = profile(points, form, at(s1), c0, c1);
        }
      else
        {
          a = s1;
          s1 = s2;
          f1 = f2;
          s2 = a + golden * (b - a);
          f2 = profile(points, form, at(s2), c0, c1);
        }
    const double s = 0.5 * (a + b);
    LawFit fit;
    fit.form = form;
    const double theta = at(s);
    fit.chi2 = profile(points, form, theta, c0, c1);
    fit.parameters = {c0, c1, theta};
    fit.theta_at_bound = s < 1e-3 || s > 1. - 1e-3;
    fit.dof = static_cast<int>(points.size()) - 3;
    fit.scale = fit.dof > 0 ? std::max(1., fit.chi2 / fit.dof) : 1.;
    Eigen::MatrixXd j(points.size(), 3);
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        const auto &q = points[i];
        double dg;
        const double g = basis(form, q.I, theta, dg);
        j(i, 0) = 1. / q.error;
        j(i, 1) = g / q.error;
        j(i, 2) = c1 * dg / q.error;
        fit.residuals.push_back((q.mu - c0 - c1 * g) / q.error);
      }
    const Eigen::Matrix3d jtj = j.transpose() * j;
    Eigen::FullPivLU<Eigen::Matrix3d> lu(jtj);
    if (lu.isInvertible())
      {
        const Eigen::Matrix3d cov = lu.inverse() * fit.scale;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            fit.covariance[r][c] = cov(r, c);
      }
    else
      for (int r = 0; r < 3; ++r)
        fit.covariance[r][r] = HUGE_VAL;
    return fit;
  }

  double LawFit::error(const unsigned int k) const
  {
    return std::sqrt(std::max(0., covariance[k][k]));
  }

  double LawFit::operator()(const double I) const
  {
    double dg;
    return parameters[0] + parameters[1] * basis(form, I, parameters[2], dg);
  }

  rheology::MuI LawFit::mu_i() const
  {
    if (form != LawForm::mu_i)
      throw std::logic_error("LawFit::mu_i() of a power-law fit");
    rheology::MuI law;
    law.mu_s = parameters[0];
    law.mu_2 = parameters[0] + parameters[1];
    law.I_0 = parameters[2];
    return law;
  }

  double LawFit::mu_2_error() const
  {
    return std::sqrt(std::max(
      0., covariance[0][0] + covariance[1][1] + 2. * covariance[0][1]));
  }

  std::string LawFit::name() const
  {
    return rheology::form_name(form);
  }
} // namespace shearzone::calibration
