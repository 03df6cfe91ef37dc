// Verification of the DEM engine against analytic results: two-particle
// collisions, Coulomb sliding, energy and momentum conservation, the stress
// tensor of a static configuration, Lees-Edwards images.
#include <shearzone/particles/engine.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace shearzone::particles;

namespace
{
  const double rho = 2500.;

  Box open_box(const double L)
  {
    Box b;
    b.length = {L, L, L};
    b.periodic = {{false, false, false}};
    return b;
  }

  /// Measured restitution and contact duration of a head-on collision of
  /// two spheres of radius r approaching at speed v0, time step dt.
  void collide(const ContactParameters &cp, const double r, const double v0,
               const double dt, double &e, double &tc)
  {
    Particles p;
    const double L = 40. * r;
    // 50.37 steps of approach: the same phase of the onset within a step
    // for every dt, so that the error is a smooth function of dt
    const double gap = 50.37 * dt * v0;
    p.add({0.5 * L - r - 0.5 * gap, 0.5 * L, 0.5 * L}, r, rho, 0, 0,
          {0.5 * v0, 0., 0.});
    p.add({0.5 * L + r + 0.5 * gap, 0.5 * L, 0.5 * L}, r, rho, 0, 0,
          {-0.5 * v0, 0., 0.});
    EngineParameters ep;
    ep.time_step = dt;
    ep.skin = 0.2 * r;
    Engine eng(open_box(L), p, ContactModel(cp), ep);
    eng.setup();
    const auto overlap = [&]() {
      const auto &q = eng.particles();
      return 2. * r - std::fabs(q.x[1].x - q.x[0].x);
    };
    double t_start = -1., t_end = -1., prev = overlap(), t_prev = 0.;
    while (t_end < 0.)
      {
        eng.step();
        const double ov = overlap();
        const double t = eng.time();
        if (prev <= 0. && ov > 0. && t_start < 0.)
          t_start = t_prev + (t - t_prev) * (-prev) / (ov - prev);
        if (prev > 0. && ov <= 0. && t_start >= 0.)
          t_end = t_prev + (t - t_prev) * prev / (prev - ov);
        prev = ov;
        t_prev = t;
        ASSERT_LT(t, 1.) << "the collision does not end";
      }
    eng.step();
    const auto &q = eng.particles();
    // particle order may change with spatial sorting: use the x order
    const double vrel = q.x[0].x < q.x[1].x ? q.v[1].x - q.v[0].x :
                                              q.v[0].x - q.v[1].x;
    e = vrel / v0;
    tc = t_end - t_start;
  }

  ContactParameters frictionless(const NormalLaw law, const double kn,
                                 const double e)
  {
    ContactParameters cp;
    cp.normal_law = law;
    cp.normal_stiffness = kn;
    cp.restitution = e;
    cp.friction = {0.};
    return cp;
  }

  /**
   * The collision at dt = t_c/1000 and t_c/2000. The damping force of the
   * LAMMPS scheme uses the half-step velocity, so restitution and duration
   * converge at first order in dt: the first-order Richardson extrapolation
   * 2 X(dt/2) - X(dt) must match the analytic value to 2e-5, and the error
   * at t_c/2000 must be below 5e-3.
   */
  void check_collision(const ContactParameters &cp, const double r,
                       const double v0, const double e_ref,
                       const double tc_ref, const std::string &label)
  {
    double e1, tc1, e2, tc2;
    collide(cp, r, v0, tc_ref / 1000., e1, tc1);
    collide(cp, r, v0, tc_ref / 2000., e2, tc2);
    EXPECT_NEAR(2. * e2 - e1, e_ref, 2e-5 * e_ref) << label;
    EXPECT_NEAR(2. * tc2 - tc1, tc_ref, 2e-5 * tc_ref) << label;
    EXPECT_NEAR(e2, e_ref, 5e-3 * e_ref) << label;
    EXPECT_NEAR(tc2, tc_ref, 5e-3 * tc_ref) << label;
    std::cout << label << ": relative errors at t_c/2000: restitution "
              << (e2 - e_ref) / e_ref << ", duration "
              << (tc2 - tc_ref) / tc_ref << "; extrapolated: restitution "
              << (2. * e2 - e1 - e_ref) / e_ref << ", duration "
              << (2. * tc2 - tc1 - tc_ref) / tc_ref << "\n";
  }
} // namespace

TEST(Collision, LinearRestitutionAndDuration)
{
  const double r = 1e-3, v0 = 0.1, kn = 1e4;
  const double m = rho * 4. / 3. * M_PI * r * r * r;
  for (const double e_in : {1.0, 0.9, 0.5, 0.1})
    {
      const ContactParameters cp = frictionless(NormalLaw::linear, kn, e_in);
      double e_ref, tc_ref;
      ContactModel(cp).analytic_collision(0.5 * m, 0.5 * r, v0, e_ref, tc_ref);
      // the exact linear result: t_c = pi / omega_d, e = exp(-g t_c), so
      // ln e = -pi g / omega_d and, with omega_d^2 = omega_0^2 - g^2,
      // t_c = sqrt(pi^2 + ln^2 e) / omega_0 for every e (not the code's
      // beta = -ln e / sqrt(pi^2 + ln^2 e) route)
      const double L = std::log(e_in);
      EXPECT_NEAR(tc_ref, std::sqrt(M_PI * M_PI + L * L) * std::sqrt(0.5 * m / kn),
                  1e-13 * tc_ref);
      if (e_in == 1.)
        EXPECT_NEAR(tc_ref, M_PI * std::sqrt(0.5 * m / kn), 1e-15);
      EXPECT_NEAR(e_ref, e_in, 1e-12);
      check_collision(cp, r, v0, e_ref, tc_ref,
                      "linear e=" + std::to_string(e_in));
    }
}

TEST(Collision, LinearConstantDampingRate)
{
  // LAMMPS's convention: c_n = m* gamma_n
  const double r = 1e-3, v0 = 0.1, kn = 1e4;
  const double m = rho * 4. / 3. * M_PI * r * r * r;
  ContactParameters cp = frictionless(NormalLaw::linear, kn, 1.);
  cp.damping = DampingMode::constant_rate;
  cp.normal_damping_rate = 0.3 * std::sqrt(kn / (0.5 * m));
  const double w0 = std::sqrt(kn / (0.5 * m)), g = 0.5 * cp.normal_damping_rate;
  const double tc_ref = M_PI / std::sqrt(w0 * w0 - g * g);
  const double e_ref = std::exp(-g * tc_ref);
  check_collision(cp, r, v0, e_ref, tc_ref, "linear gamma_n");
}

namespace
{
  /**
   * Undamped Hertz contact time from energy conservation, independent of
   * the code's Gamma-function constant and of its RK4 reference:
   * m* v^2 / 2 + (2/5) K delta^(5/2) = m* v0^2 / 2 gives
   * t_c = 2 int_0^dm d delta / v = (2 dm / v0) int_0^1 dy / sqrt(1 - y^(5/2)),
   * dm = (5 m* v0^2 / (4 K))^(2/5); with y = 1 - w^2 the integrand
   * 2 w / sqrt(1 - (1 - w^2)^(5/2)) is finite at w = 0 (composite Simpson).
   */
  double hertz_duration_by_quadrature(const double m_eff, const double K,
                                      const double v0)
  {
    const auto f = [](const double w) {
      if (w == 0.)
        return 2. / std::sqrt(2.5);
      return 2. * w / std::sqrt(1. - std::pow(1. - w * w, 2.5));
    };
    const int n = 200000;
    const double h = 1. / n;
    double sum = f(0.) + f(1.);
    for (int i = 1; i < n; ++i)
      sum += (i % 2 ? 4. : 2.) * f(i * h);
    const double integral = sum * h / 3.;
    const double dm = std::pow(1.25 * m_eff * v0 * v0 / K, 0.4);
    return 2. * dm / v0 * integral;
  }
} // namespace

TEST(Collision, HertzUndampedDuration)
{
  // t_c = 2 (5/4)^(2/5) sqrt(pi) Gamma(7/5)/Gamma(9/10) (m*/K)^(2/5) v0^(-1/5)
  // with K = k_n sqrt(R*); restitution 1.
  const double r = 1e-3, kn = 1e8;
  const double m = rho * 4. / 3. * M_PI * r * r * r;
  const double I = 0.4 * std::tgamma(0.4) * std::sqrt(M_PI) / std::tgamma(0.9);
  EXPECT_NEAR(hertz_undamped_duration(), 2. * std::pow(1.25, 0.4) * I, 1e-14);
  double s;
  EXPECT_NEAR(hertz_restitution(0., s), 1., 1e-9);
  EXPECT_NEAR(s, hertz_undamped_duration(), 1e-7);
  const double K = kn * std::sqrt(0.5 * r);
  for (const double v0 : {0.05, 0.5})
    {
      const double tc_ref = hertz_undamped_duration() *
                            std::pow(0.5 * m / K, 0.4) * std::pow(v0, -0.2);
      // independent values: the energy integral (to 1e-9), and the
      // classical t_c = 2.868 (m*^2 / (E*^2 R* v0))^(1/5) (Johnson,
      // Contact Mechanics; the constant's 4 digits: 2e-4), E* = 3 k_n / 4
      // (particles/README.md: k_n = 4 E*/3)
      const double tc_quadrature = hertz_duration_by_quadrature(0.5 * m, K, v0);
      EXPECT_NEAR(tc_ref, tc_quadrature, 1e-9 * tc_quadrature);
      const double E_star = 0.75 * kn, R_star = 0.5 * r;
      const double tc_classical =
        2.868 * std::pow(0.25 * m * m / (E_star * E_star * R_star * v0), 0.2);
      EXPECT_NEAR(tc_ref, tc_classical, 2e-4 * tc_classical);
      double e, tc;
      collide(frictionless(NormalLaw::hertz, kn, 1.), r, v0, tc_ref / 2000.,
              e, tc);
      EXPECT_NEAR(e, 1., 1e-4);
      EXPECT_NEAR(tc, tc_ref, 1e-4 * tc_ref);
      EXPECT_NEAR(tc, tc_quadrature, 1e-4 * tc_quadrature);
      std::cout << "Hertz v0=" << v0 << ": restitution error " << e - 1.
                << ", duration error " << (tc - tc_ref) / tc_ref
                << ", against the energy integral "
                << (tc - tc_quadrature) / tc_quadrature
                << ", the formula against 2.868 (...)^(1/5) "
                << (tc_ref - tc_classical) / tc_classical << "\n";
    }
}

TEST(Collision, HertzRestitutionIndependentOfSpeed)
{
  const double r = 1e-3, kn = 1e8;
  const double m = rho * 4. / 3. * M_PI * r * r * r;
  for (const double e_in : {0.9, 0.5})
    {
      const ContactParameters cp = frictionless(NormalLaw::hertz, kn, e_in);
      const ContactModel model(cp);
      double e_first = 0.;
      for (const double v0 : {0.05, 0.5})
        {
          double e_ref, tc_ref;
          model.analytic_collision(0.5 * m, 0.5 * r, v0, e_ref, tc_ref);
          EXPECT_NEAR(e_ref, e_in, 1e-9);
          // Tsuji's dashpot c ~ delta^(1/4) is not smooth at the onset of
          // contact, so the convergence is not of integer order: the
          // direct errors at t_c/2000 are checked (5e-4), and the
          // independence of the impact speed (1e-4)
          double e, tc;
          collide(cp, r, v0, tc_ref / 2000., e, tc);
          EXPECT_NEAR(e, e_in, 5e-4 * e_in) << "v0 = " << v0;
          EXPECT_NEAR(tc, tc_ref, 5e-4 * tc_ref) << "v0 = " << v0;
          if (v0 == 0.05)
            e_first = e;
          else
            EXPECT_NEAR(e, e_first, 1e-4 * e_in);
          std::cout << "Hertz e=" << e_in << " v0=" << v0
                    << ": relative errors at t_c/2000: restitution "
                    << (e - e_in) / e_in << ", duration "
                    << (tc - tc_ref) / tc_ref << "\n";
        }
    }
}
