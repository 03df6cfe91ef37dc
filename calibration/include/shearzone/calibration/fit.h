#pragma once
/**
 * @file fit.h
 * Weighted least-squares fits of a friction law mu(I) to measured points
 * with standard errors, with parameter uncertainties.
 *
 * Both laws are of the separable form mu = c_0 + c_1 g(I; theta), linear in
 * (c_0, c_1) for a fixed theta (variable projection): for each theta the
 * linear parameters solve the 2 x 2 weighted normal equations, and theta
 * minimises chi^2 over a logarithmic grid refined by golden sections.
 * The covariance of (c_0, c_1, theta) is (J^T W J)^-1 at the minimum,
 * scaled by chi^2/dof when that exceeds one (scatter beyond the error bars
 * widens the parameter errors; it never narrows them).
 */

#include <shearzone/rheology/mu_i.h>

#include <array>
#include <string>
#include <vector>

namespace shearzone::calibration
{
  /// A measured point: inertial number, friction and its standard error.
  struct FrictionPoint
  {
    /// inertial number I
    double I = 0.;
    /// mu_eff = sigma_xy / sigma_yy
    double mu = 0.;
    /// standard error of mu
    double error = 0.;
  };

  /// The laws that can be fitted (the forms of rheology::FrictionLaw).
  using rheology::LawForm;

  /// A fitted law.
  struct LawFit
  {
    /// which law
    LawForm form = LawForm::mu_i;
    /// c_0, c_1, theta (see LawForm)
    std::array<double, 3> parameters{};
    /// covariance of the parameters
    std::array<std::array<double, 3>, 3> covariance{};
    /// sum of squared normalised residuals
    double chi2 = 0.;
    /// points minus parameters
    int dof = 0;
    /// factor applied to the covariance: max(1, chi2 / dof) (1 if dof = 0)
    double scale = 1.;
    /// theta at an end of its search interval: the data do not constrain it
    bool theta_at_bound = false;
    /// (mu_i - law(I_i)) / error_i per point, in the input order
    std::vector<double> residuals;

    /// Standard error of parameter k.
    double error(unsigned int k) const;
    /// The law at @p I.
    double operator()(double I) const;
    /// The mu(I) law (LawForm::mu_i only).
    rheology::MuI mu_i() const;
    /// Standard error of mu_2 = c_0 + c_1 (LawForm::mu_i).
    double mu_2_error() const;
    /// Name of the form: "mu(I)" or "power law".
    std::string name() const;
  };

  /**
   * Fit @p form to @p points (at least 3, every error > 0, every I > 0).
   * Throws std::invalid_argument otherwise.
   */
  LawFit fit_law(const std::vector<FrictionPoint> &points, LawForm form);
} // namespace shearzone::calibration
