#include <shearzone/particles/contact.h>
#include <shearzone/particles/contact_models.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shearzone::particles
{
  double ContactParameters::mixed_friction(const unsigned int a,
                                           const unsigned int b) const
  {
    return mix_friction(mixing, friction.at(a), friction.at(b));
  }

  bool ContactParameters::frictionless() const
  {
    return std::all_of(friction.begin(), friction.end(),
                       [](const double m) { return m == 0.; });
  }

  double hertz_restitution(const double alpha, double &duration)
  {
    // x'' = -x^(3/2) - alpha x^(1/4) x' from x = 0, x' = 1 until x < 0.
    const auto acc = [alpha](const double x, const double v) {
      const double xp = x > 0. ? x : 0.;
      return -xp * std::sqrt(xp) - alpha * std::sqrt(std::sqrt(xp)) * v;
    };
    const double h = 1e-4;
    double x = 0., v = 1., t = 0.;
    for (int n = 0; n < 10000000; ++n)
      {
        const double k1x = v, k1v = acc(x, v);
        const double k2x = v + 0.5 * h * k1v,
                     k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v,
                     k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
        const double xn = x + h / 6. * (k1x + 2. * k2x + 2. * k3x + k4x);
        const double vn = v + h / 6. * (k1v + 2. * k2v + 2. * k3v + k4v);
        if (n > 0 && xn <= 0.)
          {
            // linear interpolation of the crossing within the step
            const double s = x / (x - xn);
            duration = t + s * h;
            return -(v + s * (vn - v));
          }
        x = xn;
        v = vn;
        t += h;
      }
    throw std::runtime_error("hertz_restitution: the collision does not end");
  }

  double hertz_undamped_duration()
  {
    return 2. * std::pow(1.25, 0.4) * 0.4 * std::tgamma(0.4) *
           std::sqrt(M_PI) / std::tgamma(0.9);
  }

  double hertz_damping_for_restitution(const double e)
  {
    if (!(e > 0. && e <= 1.))
      throw std::invalid_argument("restitution must lie in (0, 1]");
    if (e == 1.)
      return 0.;
    double lo = 0., hi = 1., d;
    while (hertz_restitution(hi, d) > e)
      hi *= 2.;
    for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it)
      {
        const double mid = 0.5 * (lo + hi);
        (hertz_restitution(mid, d) > e ? lo : hi) = mid;
      }
    return 0.5 * (lo + hi);
  }

  ContactModel::ContactModel(const ContactParameters &parameters)
    : prm(parameters)
    , n_mat(static_cast<unsigned int>(parameters.friction.size()))
  {
    kn = prm.normal_stiffness;
    kt_ratio = prm.tangential_stiffness_ratio;
    ct_ratio = prm.tangential_damping_ratio;
    gamma_n = prm.normal_damping_rate;
    // the damping model's factor for the normal model (0 for a constant
    // rate)
    with_normal_model(prm.normal_law, [&](auto normal) {
      using N = decltype(normal);
      damping_factor =
        prm.damping == DampingMode::restitution ?
          DampingRestitution::damping_factor<N>(prm) :
          DampingConstantRate::damping_factor<N>(prm);
    });
    mu_table.resize(n_mat * n_mat);
    for (unsigned int a = 0; a < n_mat; ++a)
      for (unsigned int b = 0; b < n_mat; ++b)
        mu_table[a * n_mat + b] = prm.mixed_friction(a, b);
    no_friction = prm.frictionless();
  }

  double ContactModel::contact_duration(const double m_eff,
                                        const double r_eff,
                                        const double overlap_limit) const
  {
    const double k = with_normal_model(prm.normal_law, [&](auto normal) {
      return decltype(normal)::linearised_stiffness(kn, r_eff, overlap_limit);
    });
    return M_PI * std::sqrt(m_eff / k);
  }

  void ContactModel::analytic_collision(const double m_eff,
                                        const double r_eff,
                                        const double v0,
                                        double &restitution,
                                        double &duration) const
  {
    if (prm.normal_law == NormalLaw::linear)
      {
        const double cn = prm.damping == DampingMode::restitution ?
                            damping_factor * std::sqrt(kn * m_eff) :
                            m_eff * gamma_n;
        const double w0sq = kn / m_eff, g = cn / (2. * m_eff);
        const double wd = std::sqrt(w0sq - g * g);
        duration = M_PI / wd;
        restitution = std::exp(-g * duration);
        return;
      }
    if (prm.damping != DampingMode::restitution && gamma_n != 0.)
      throw std::invalid_argument(
        "analytic_collision: Hertz with a constant damping rate has no "
        "velocity-independent reference");
    const double K = kn * std::sqrt(r_eff);
    const double ds = std::pow(m_eff * v0 * v0 / K, 0.4);
    double s;
    restitution = hertz_restitution(damping_factor, s);
    duration = s * ds / v0;
  }

  double elastic_energy(const ContactModel &m, const double overlap,
                        const double r_eff, const Vec3 &shear)
  {
    if (overlap <= 0.)
      return 0.;
    return with_normal_model(m.parameters().normal_law, [&](auto normal) {
      using N = decltype(normal);
      const double e = N::elastic_energy(m.kn, r_eff, overlap);
      // (k_t/k_n) k_n times the normal model's k / k_n (1 for the linear
      // spring: the product is exact)
      const double kt = m.kt_ratio * m.kn * N::stiffness_scale(r_eff, overlap);
      return e + 0.5 * kt * dot(shear, shear);
    });
  }
} // namespace shearzone::particles
