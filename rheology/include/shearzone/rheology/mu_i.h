#pragma once
/**
 * @file mu_i.h
 * The friction laws of a material, mu(I): the mu(I) law (Jop, Forterre,
 * Pouliquen 2006) and the power law of frictionless packings (Salerno et
 * al. 2018), and the dissipation potential they derive from. One law is
 * shared by the continuum solver and the calibration fits, so that what is
 * calibrated is what is solved. No deal.II dependency.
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
   * mu(I) = mu_0 + a I^b, the power law that fits frictionless packings
   * (the quasi-static friction mu_0 is reached with an infinite slope when
   * b < 1).
   */
  struct PowerLaw
  {
    /// quasi-static friction mu_0 (dimensionless, >= 0)
    double mu_0 = 0.1;
    /// amplitude a >= 0 (dimensionless)
    double a = 0.;
    /// exponent b > 0 (dimensionless)
    double b = 0.5;

    /// Friction at inertial number I >= 0.
    double mu(const double I) const
    {
      return mu_0 + a * std::pow(I, b);
    }

    /// d mu / d I (I > 0).
    double dmu_dI(const double I) const
    {
      return a * b * std::pow(I, b - 1.);
    }
  };

  /// The forms a calibrated friction law takes.
  enum class LawForm
  {
    /// mu = mu_s + (mu_2 - mu_s) / (I_0 / I + 1) (Jop, Forterre,
    /// Pouliquen 2006): c_0 = mu_s, c_1 = mu_2 - mu_s, theta = I_0
    mu_i,
    /// mu = mu_0 + a I^b (the power law of frictionless packings, Salerno
    /// et al. 2018): c_0 = mu_0, c_1 = a, theta = b
    power_law
  };

  /// The name of a form as the calibration table writes it: "mu(I)" or
  /// "power law".
  inline const char *form_name(const LawForm form)
  {
    return form == LawForm::power_law ? "power law" : "mu(I)";
  }

  /// A material's friction law: one of the forms with its parameters.
  struct FrictionLaw
  {
    /// which form
    LawForm form = LawForm::mu_i;
    /// the parameters of the mu(I) form
    MuI mu_i;
    /// the parameters of the power-law form
    PowerLaw power;

    FrictionLaw() = default;
    /// The mu(I) law @p law.
    FrictionLaw(const MuI &law)
      : mu_i(law)
    {}
    /// The power law @p law.
    FrictionLaw(const PowerLaw &law)
      : form(LawForm::power_law)
      , power(law)
    {}

    /// Friction at inertial number I >= 0.
    double mu(const double I) const
    {
      return form == LawForm::mu_i ? mu_i.mu(I) : power.mu(I);
    }
    /// d mu / d I.
    double dmu_dI(const double I) const
    {
      return form == LawForm::mu_i ? mu_i.dmu_dI(I) : power.dmu_dI(I);
    }
    /// The quasi-static friction mu(0).
    double static_friction() const
    {
      return form == LawForm::mu_i ? mu_i.mu_s : power.mu_0;
    }
    /**
     * The friction at the end of dense flow, the scale of the largest
     * friction a solution reaches: mu_2 for the mu(I) law (its bound), the
     * power law at I = 1.
     */
    double dense_flow_friction() const
    {
      return form == LawForm::mu_i ? mu_i.mu_2 : power.mu_0 + power.a;
    }
    /// True when the friction does not depend on I.
    bool rate_independent() const
    {
      return form == LawForm::mu_i ? mu_i.mu_2 == mu_i.mu_s : power.a == 0.;
    }
  };

  /**
   * Dissipation potential Phi(gamma) per unit pressure of a material with
   * friction law mu(I), I = k gamma with k = d / sqrt(p / rho_s) (time
   * units): Phi'(gamma) = mu(k gamma), Phi(0) = 0. For the mu(I) law
   *   Phi(gamma) = mu_2 gamma - (mu_2 - mu_s) (I_0 / k) ln(1 + k gamma / I_0),
   * for the power law
   *   Phi(gamma) = mu_0 gamma + a k^b gamma^(b+1) / (b + 1).
   * With k = 0 (quasi-static) Phi(gamma) = mu(0) gamma.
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
    DissipationPotential(const FrictionLaw &law, const double k)
      : law(law)
      , k(k)
    {}

    /// Phi(gamma), gamma >= 0 (shear-rate units).
    double value(const double gamma) const
    {
      if (rate_independent())
        return law.static_friction() * gamma;
      if (law.form == LawForm::power_law)
        {
          const PowerLaw &pl = law.power;
          return pl.mu_0 * gamma +
                 pl.a * std::pow(k, pl.b) * std::pow(gamma, pl.b + 1.) /
                   (pl.b + 1.);
        }
      const MuI &mi = law.mu_i;
      const double x = k * gamma / mi.I_0;
      return mi.mu_2 * gamma - (mi.mu_2 - mi.mu_s) * (mi.I_0 / k) * std::log1p(x);
    }

    /// Phi'(gamma) = mu(k gamma).
    double first_derivative(const double gamma) const
    {
      return law.mu(k * gamma);
    }

    /// Phi''(gamma) = k mu'(k gamma) >= 0 (for the power law with b < 1,
    /// finite for gamma > 0: the solver's regularised rates are).
    double second_derivative(const double gamma) const
    {
      return k == 0. ? 0. : k * law.dmu_dI(k * gamma);
    }

    /// True when the friction does not depend on the shear rate.
    bool rate_independent() const
    {
      return k == 0. || law.rate_independent();
    }

    const FrictionLaw &friction_law() const { return law; }
    double inertial_time() const { return k; }

  private:
    FrictionLaw law;
    double k = 0.;
  };
} // namespace shearzone::rheology
