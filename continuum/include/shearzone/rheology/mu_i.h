#pragma once
/**
 * @file mu_i.h
 * The mu(I) friction law (Jop, Forterre, Pouliquen 2006) and the
 * dissipation potential it derives from. One law is shared by the continuum
 * solver and the calibration fits, so that what is calibrated is what is
 * solved. No deal.II dependency.
 */

#include <cmath>

namespace shearzone::rheology
{
  /**
   * mu(I) = mu_s + (mu_2 - mu_s) / (I_0 / I + 1).
   * The quasi-static limit is mu_2 = mu_s (or I -> 0).
   */
  struct MuI
  {
    /// static friction mu_s (dimensionless, >= 0)
    double mu_s = 0.38;
    /// limiting friction at large I, mu_2 >= mu_s (dimensionless)
    double mu_2 = 0.64;
    /// reference inertial number I_0 (dimensionless, > 0)
    double I_0 = 0.279;

    /// Friction at inertial number I >= 0.
    double mu(const double I) const
    {
      return mu_s + (mu_2 - mu_s) * I / (I_0 + I);
    }

    /// d mu / d I.
    double dmu_dI(const double I) const
    {
      return (mu_2 - mu_s) * I_0 / ((I_0 + I) * (I_0 + I));
    }
  };

  /**
   * Dissipation potential Phi(gamma) per unit pressure of a material with the
   * mu(I) law, I = k gamma with k = d / sqrt(p / rho_s) (time units):
   * Phi'(gamma) = mu(k gamma), Phi(0) = 0,
   *   Phi(gamma) = mu_2 gamma - (mu_2 - mu_s) (I_0 / k) ln(1 + k gamma / I_0).
   * With k = 0 (quasi-static) Phi(gamma) = mu_s gamma.
   * Phi is convex and increasing, so the dissipation integral of
   * p Phi(|grad u|) is a convex functional of u.
   */
  class DissipationPotential
  {
  public:
    DissipationPotential() = default;

    /**
     * @param law the mu(I) law
     * @param k inertial time scale d sqrt(rho_s / p) (seconds); 0 gives the
     *        rate-independent quasi-static limit mu = mu_s
     */
    DissipationPotential(const MuI &law, const double k)
      : law(law)
      , k(k)
    {}

    /// Phi(gamma), gamma >= 0 (shear-rate units).
    double value(const double gamma) const
    {
      if (k == 0. || law.mu_2 == law.mu_s)
        return law.mu_s * gamma;
      const double x = k * gamma / law.I_0;
      return law.mu_2 * gamma -
             (law.mu_2 - law.mu_s) * (law.I_0 / k) * std::log1p(x);
    }

    /// Phi'(gamma) = mu(k gamma).
    double first_derivative(const double gamma) const
    {
      return law.mu(k * gamma);
    }

    /// Phi''(gamma) = k mu'(k gamma) >= 0.
    double second_derivative(const double gamma) const
    {
      return k == 0. ? 0. : k * law.dmu_dI(k * gamma);
    }

    /// True when the friction does not depend on the shear rate.
    bool rate_independent() const
    {
      return k == 0. || law.mu_2 == law.mu_s;
    }

    const MuI &friction_law() const { return law; }
    double inertial_time() const { return k; }

  private:
    MuI law;
    double k = 0.;
  };
} // namespace shearzone::rheology
