// The contact law's parts (contact_models.h) against independent values:
// the linear and Hertz springs against their formulas, the restitution of
// both dashpots recovered from an integrated binary collision, the Coulomb
// limit reached in sliding, the friction mixing rules; and every composed
// ContactLaw against the single law it replaced, bitwise, on random
// contact states.
#include <shearzone/particles/contact_models.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <random>
#include <string>

using namespace shearzone::particles;

namespace
{
  /**
   * The contact law before it was split into parts, kept verbatim as the
   * reference of the bitwise comparison: one function with the normal law,
   * the damping mode and friction as template switches.
   */
  template <NormalLaw law, DampingMode damping, bool friction, typename Model>
  inline void previous_pair_force(const Model &m, const PairState &s,
                                  const double rsq, const double dt,
                                  const double update, Vec3 &shear,
                                  Vec3 &f, Vec3 &tor)
  {
    const double r = std::sqrt(rsq);
    const double rinv = 1. / r;
    const double rsqinv = rinv * rinv;
    const double radsum = s.radi + s.radj;
    const double overlap = radsum - r;
    const Vec3 &d = s.del;

    const double vnnr = dot(s.vr, d);
    double kn, cn, kt = 0., ct = 0.;
    if constexpr (law == NormalLaw::linear)
      {
        kn = m.kn;
        if constexpr (damping == DampingMode::restitution)
          cn = m.damping_factor * std::sqrt(m.kn * s.meff);
        else
          cn = s.meff * m.gamma_n;
        if constexpr (friction)
          kt = m.kt_ratio * kn;
      }
    else
      {
        const double reff = s.radi * s.radj / radsum;
        const double poly = std::sqrt(reff * overlap);
        kn = m.kn * poly;
        if constexpr (damping == DampingMode::restitution)
          cn = m.damping_factor *
               std::sqrt(s.meff * m.kn * std::sqrt(reff) * std::sqrt(overlap));
        else
          cn = s.meff * m.gamma_n * poly;
        if constexpr (friction)
          kt = m.kt_ratio * kn;
      }
    const double ccel = kn * overlap * rinv - cn * vnnr * rsqinv;
    // outputs and history are written component by component (no
    // aggregate copies), so that the flat pair loop vectorises
    f.x = ccel * d.x;
    f.y = ccel * d.y;
    f.z = ccel * d.z;
    if constexpr (!friction)
      {
        (void)shear;
        (void)dt;
        (void)update;
        tor.x = tor.y = tor.z = 0.;
      }
    else
      {
        ct = m.ct_ratio * cn;
        const Vec3 vt = s.vr - (vnnr * rsqinv) * d;
        const Vec3 wr = rinv * (s.radi * s.wi + s.radj * s.wj);
        const Vec3 vtr{vt.x - (d.z * wr.y - d.y * wr.z),
                       vt.y - (d.x * wr.z - d.z * wr.x),
                       vt.z - (d.y * wr.x - d.x * wr.y)};
        // the history in a local, so that the kernel has no conditional
        // stores and the flat pair loop vectorises (if-converted)
        Vec3 sh{shear.x, shear.y, shear.z};
        const double du = update * dt;
        sh.x += du * vtr.x;
        sh.y += du * vtr.y;
        sh.z += du * vtr.z;
        // LAMMPS tests |shear| != 0 before the projection; the squared
        // magnitude is zero exactly when its square root is
        const bool sheared = dot(sh, sh) != 0.;
        const double rsht = update * (dot(sh, d) * rsqinv);
        sh.x -= rsht * d.x;
        sh.y -= rsht * d.y;
        sh.z -= rsht * d.z;
        Vec3 fs{-(kt * sh.x + ct * vtr.x), -(kt * sh.y + ct * vtr.y),
                -(kt * sh.z + ct * vtr.z)};
        // Coulomb test on the squares (both sides are non-negative): the
        // square root is taken only for a sliding contact
        const double fn = s.mu * std::fabs(ccel * r);
        const double fs2 = dot(fs, fs);
        if (fs2 > fn * fn)
          {
            if (sheared && kt > 0.)
              {
                const double ratio = fn / std::sqrt(fs2);
                const double g = ct / kt;
                sh.x = ratio * (sh.x + g * vtr.x) - g * vtr.x;
                sh.y = ratio * (sh.y + g * vtr.y) - g * vtr.y;
                sh.z = ratio * (sh.z + g * vtr.z) - g * vtr.z;
                fs *= ratio;
              }
            else
              fs.x = fs.y = fs.z = 0.;
          }
        shear.x = sh.x;
        shear.y = sh.y;
        shear.z = sh.z;
        f.x += fs.x;
        f.y += fs.y;
        f.z += fs.z;
        tor.x = rinv * (d.y * fs.z - d.z * fs.y);
        tor.y = rinv * (d.z * fs.x - d.x * fs.z);
        tor.z = rinv * (d.x * fs.y - d.y * fs.x);
      }
  }

  std::uint64_t bits(const double x)
  {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  }

  bool same_bits(const Vec3 &a, const Vec3 &b)
  {
    return bits(a.x) == bits(b.x) && bits(a.y) == bits(b.y) &&
           bits(a.z) == bits(b.z);
  }

  ContactParameters parameters(const NormalLaw law, const DampingMode damping)
  {
    ContactParameters cp;
    cp.normal_law = law;
    cp.normal_stiffness = law == NormalLaw::linear ? 2e5 : 1e8;
    cp.damping = damping;
    cp.restitution = 0.5;
    cp.normal_damping_rate = 300.;
    cp.friction = {0.5};
    return cp;
  }

  /// A random state of a pair in contact, sticking or sliding: overlaps
  /// up to 5 % of the radius, shear histories up to 2 % or 20 % of it.
  PairState random_state(std::mt19937_64 &rng, double &rsq, Vec3 &shear)
  {
    std::uniform_real_distribution<double> u(-1., 1.), r01(0., 1.);
    PairState s;
    s.radi = 1e-3 * (1. + 0.3 * r01(rng));
    s.radj = 1e-3 * (1. + 0.3 * r01(rng));
    Vec3 n{u(rng), u(rng), u(rng)};
    n *= 1. / std::sqrt(dot(n, n));
    const double r = (s.radi + s.radj) * (1. - 0.05 * r01(rng));
    s.del = r * n;
    rsq = dot(s.del, s.del);
    s.vr = Vec3{u(rng), u(rng), u(rng)};
    s.wi = Vec3{1e3 * u(rng), 1e3 * u(rng), 1e3 * u(rng)};
    s.wj = Vec3{1e3 * u(rng), 1e3 * u(rng), 1e3 * u(rng)};
    const double mi = 1e-5 * (1. + r01(rng)), mj = 1e-5 * (1. + r01(rng));
    s.meff = r01(rng) < 0.1 ? mi : 1. / (1. / mi + 1. / mj);
    const double q = r01(rng);
    s.mu = q < 0.1 ? 0. : (q < 0.2 ? 10. : r01(rng));
    const double h = r01(rng) < 0.5 ? 2e-5 : 2e-4;
    shear = Vec3{h * u(rng), h * u(rng), h * u(rng)};
    if (r01(rng) < 0.05)
      shear = Vec3{0., 0., 0.};
    return s;
  }

  template <NormalLaw law, DampingMode damping, bool friction, typename Law>
  void expect_previous_bits(const std::string &name)
  {
    const ContactModel model(parameters(law, damping));
    const ContactCoefficients c = model.coefficients();
    std::mt19937_64 rng(12345);
    int compared = 0, differing = 0, sticking = 0, sliding = 0;
    for (int n = 0; n < 400; ++n)
      {
        double rsq;
        Vec3 shear0;
        const PairState s = random_state(rng, rsq, shear0);
        const double dt = 1e-6;
        for (const double update : {0., 1.})
          {
            Vec3 sh_a = shear0, sh_b = shear0, fa, fb, ta, tb;
            previous_pair_force<law, damping, friction>(c, s, rsq, dt, update,
                                                        sh_a, fa, ta);
            Law::force(c, s, rsq, dt, update, sh_b, fb, tb);
            ++compared;
            if (!same_bits(fa, fb) || !same_bits(ta, tb) ||
                !same_bits(sh_a, sh_b))
              ++differing;
            if constexpr (friction)
              {
                // sticking or sliding: |F_t| below or at mu |F_n|
                const double fn = dot(fa, s.del) / std::sqrt(rsq);
                const Vec3 ft = fa - (fn / std::sqrt(rsq)) * s.del;
                const double t = std::sqrt(dot(ft, ft)),
                             lim = s.mu * std::fabs(fn);
                if (t > 0. && t < (1. - 1e-9) * lim)
                  ++sticking;
                else if (t > 0. && std::fabs(t - lim) <= 1e-9 * lim)
                  ++sliding;
              }
          }
      }
    EXPECT_EQ(differing, 0) << name << ": " << differing << " of " << compared
                            << " states differ";
    if constexpr (friction)
      {
        // both branches of the Coulomb test are compared
        EXPECT_GT(sticking, 100) << name;
        EXPECT_GT(sliding, 100) << name;
        std::cout << name << ": " << sticking << " sticking, " << sliding
                  << " sliding of " << compared << "\n";
      }
  }

  /// The overlap a contact placed at distance R_i + R_j - @p delta has
  /// in floating point (the subtraction cancels digits at small overlaps).
  double realised_overlap(const double ri, const double rj,
                          const double delta)
  {
    return (ri + rj) - (ri + rj - delta);
  }

  /// Normal force of a static contact of overlap @p overlap (relative
  /// velocity zero, no damping): |f| along del.
  template <typename Normal>
  double static_normal_force(const double kn, const double ri,
                             const double rj, const double overlap)
  {
    ContactCoefficients c{kn, 0., 0., 2. / 7., 0.5};
    PairState s{};
    s.radi = ri;
    s.radj = rj;
    s.meff = 1e-5;
    s.del = Vec3{ri + rj - overlap, 0., 0.};
    Vec3 shear{0., 0., 0.}, f, tor;
    ContactLaw<Normal, DampingConstantRate, TangentialNone>::force(
      c, s, dot(s.del, s.del), 1e-6, 0., shear, f, tor);
    EXPECT_EQ(f.y, 0.);
    EXPECT_EQ(f.z, 0.);
    return f.x;
  }

  /**
   * Head-on collision of two spheres of radius @p r and mass @p m at
   * approach speed @p v0 under @p Law, integrated with classical RK4 in the
   * separation (relative acceleration f / m*), independently of the
   * engine's integrator: the restitution v_out / v0, the exit found by
   * refined steps and a linear interpolation within the last one.
   */
  template <typename Law>
  double integrated_restitution(const ContactCoefficients &c, const double r,
                                const double m, const double v0,
                                const double h0)
  {
    const double meff = 0.5 * m;
    double h = h0;
    const auto acc = [&](const double x, const double v) {
      // out of contact (an RK4 stage past the exit): no force; the start,
      // x = 2 r, is in contact (the dashpot acts from the first instant)
      if (x > 2. * r)
        return 0.;
      PairState s{};
      s.radi = s.radj = r;
      s.meff = meff;
      s.del = Vec3{x, 0., 0.};
      s.vr = Vec3{v, 0., 0.};
      Vec3 shear{0., 0., 0.}, f, tor;
      Law::force(c, s, x * x, h0, 0., shear, f, tor);
      return f.x / meff;
    };
    double x = 2. * r, v = -v0;
    for (long n = 0; n < 100000000; ++n)
      {
        const double k1x = v, k1v = acc(x, v);
        const double k2x = v + 0.5 * h * k1v,
                     k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v,
                     k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
        const double xn = x + h / 6. * (k1x + 2. * k2x + 2. * k3x + k4x);
        const double vn = v + h / 6. * (k1v + 2. * k2v + 2. * k3v + k4v);
        if (n > 0 && xn >= 2. * r)
          {
            // the force jumps at the exit (the dashpot's -c_n v): the
            // step across it is retaken with steps of a tenth until they
            // are 1e-5 of the first, then the exit is interpolated
            if (h > 1e-5 * h0)
              {
                h *= 0.1;
                continue;
              }
            const double q = (2. * r - x) / (xn - x);
            return (v + q * (vn - v)) / v0;
          }
        x = xn;
        v = vn;
      }
    return -1.;
  }
} // namespace

// Every instantiation against the previous law, on 400 random states with
// and without the history update: force, torque vector and history
// bitwise equal.
TEST(Contact, ComposedLawGivesThePreviousLawsBits)
{
  using LR = DampingRestitution;
  using LC = DampingConstantRate;
  using TH = TangentialLinearHistory;
  using TN = TangentialNone;
  constexpr NormalLaw lin = NormalLaw::linear, hz = NormalLaw::hertz;
  constexpr DampingMode res = DampingMode::restitution,
                        rate = DampingMode::constant_rate;
  expect_previous_bits<lin, res, true, ContactLaw<NormalLinear, LR, TH>>(
    "linear, restitution, friction");
  expect_previous_bits<lin, res, false, ContactLaw<NormalLinear, LR, TN>>(
    "linear, restitution, frictionless");
  expect_previous_bits<lin, rate, true, ContactLaw<NormalLinear, LC, TH>>(
    "linear, constant rate, friction");
  expect_previous_bits<lin, rate, false, ContactLaw<NormalLinear, LC, TN>>(
    "linear, constant rate, frictionless");
  expect_previous_bits<hz, res, true, ContactLaw<NormalHertz, LR, TH>>(
    "Hertz, restitution, friction");
  expect_previous_bits<hz, res, false, ContactLaw<NormalHertz, LR, TN>>(
    "Hertz, restitution, frictionless");
  expect_previous_bits<hz, rate, true, ContactLaw<NormalHertz, LC, TH>>(
    "Hertz, constant rate, friction");
  expect_previous_bits<hz, rate, false, ContactLaw<NormalHertz, LC, TN>>(
    "Hertz, constant rate, frictionless");
}

// The set-up dispatch picks the parts named by the parameters.
TEST(Contact, DispatchPicksTheNamedParts)
{
  for (const NormalLaw law : {NormalLaw::linear, NormalLaw::hertz})
    for (const DampingMode d :
         {DampingMode::restitution, DampingMode::constant_rate})
      for (const bool friction : {false, true})
        for (const TangentialConvention tc :
             {TangentialConvention::gran_hooke_history,
              TangentialConvention::pair_granular})
          with_contact_law(law, d, friction, tc, [&](auto l) {
            using L = decltype(l);
            EXPECT_EQ(L::normal::law, law);
            EXPECT_EQ(L::damping::mode, d);
            EXPECT_EQ(L::friction, friction);
            EXPECT_EQ(L::contact_point_lever,
                      friction && tc == TangentialConvention::pair_granular);
          });
}

// Linear spring: F = k_n delta (k_n in N/m).
TEST(Contact, LinearSpringForce)
{
  const double kn = 2e5, ri = 1e-3, rj = 1.2e-3, delta = 3e-5;
  const double d = realised_overlap(ri, rj, delta);
  const double f = static_normal_force<NormalLinear>(kn, ri, rj, delta);
  EXPECT_NEAR(f, kn * d, 1e-14 * kn * d);
}

// Hertz: F = (4/3) E* sqrt(R*) delta^(3/2) with the project's convention
// k_n = 4 E*/3 (LAMMPS gran/hertz), E* = E / (2 (1 - nu^2)) for two
// spheres of one material, R* = R_i R_j / (R_i + R_j).
TEST(Contact, HertzSpringForce)
{
  const double E = 7e10, nu = 0.25;
  const double e_star = E / (2. * (1. - nu * nu));
  const double kn = 4. * e_star / 3.;
  const double ri = 1e-3, rj = 1.25e-3, r_star = ri * rj / (ri + rj);
  for (const double delta : {1e-7, 4e-6, 2e-5})
    {
      const double d = realised_overlap(ri, rj, delta);
      const double ref =
        4. / 3. * e_star * std::sqrt(r_star) * std::pow(d, 1.5);
      const double f = static_normal_force<NormalHertz>(kn, ri, rj, delta);
      EXPECT_NEAR(f, ref, 1e-13 * ref) << "delta " << delta;
    }
  // the stored energy is the integral of the force: (2/5) k_n sqrt(R*)
  // delta^(5/2), and d/d delta of it is the force
  const double delta = 2e-5, h = 1e-9;
  const double dE = (NormalHertz::elastic_energy(kn, r_star, delta + h) -
                     NormalHertz::elastic_energy(kn, r_star, delta - h)) /
                    (2. * h);
  EXPECT_NEAR(dE, static_normal_force<NormalHertz>(kn, ri, rj, delta),
              1e-6 * dE);
}

// The dashpots: a binary collision integrated with RK4 recovers the
// restitution; for Tsuji's Hertz dashpot at two impact speeds (speed
// independent), for the constant rate of the linear law the analytic
// exp(-g pi / sqrt(omega_0^2 - g^2)), g = gamma_n / 2.
TEST(Contact, RestitutionOfIntegratedCollisions)
{
  const double r = 1e-3, m = 2500. * 4. / 3. * M_PI * r * r * r;
  for (const double e : {0.9, 0.5, 0.1})
    {
      ContactParameters cp = parameters(NormalLaw::linear,
                                        DampingMode::restitution);
      cp.restitution = e;
      const ContactCoefficients c = ContactModel(cp).coefficients();
      const double tc = M_PI * std::sqrt(0.5 * m / c.kn);
      const double got = integrated_restitution<
        ContactLaw<NormalLinear, DampingRestitution, TangentialNone>>(
        c, r, m, 0.5, tc / 20000.);
      EXPECT_NEAR(got, e, 1e-9) << "linear, e " << e;
      std::cout << "linear, e = " << e << ": error " << got - e << "\n";
    }
  for (const double e : {0.9, 0.5})
    {
      ContactParameters cp = parameters(NormalLaw::hertz,
                                        DampingMode::restitution);
      cp.restitution = e;
      const ContactCoefficients c = ContactModel(cp).coefficients();
      double e_first = 0.;
      for (const double v0 : {0.1, 2.})
        {
          const double ms = 0.5 * m, K = c.kn * std::sqrt(0.5 * r);
          const double tc =
            hertz_undamped_duration() * std::pow(ms * ms / (K * K * v0), 0.2);
          const double got = integrated_restitution<
            ContactLaw<NormalHertz, DampingRestitution, TangentialNone>>(
            c, r, m, v0, tc / 50000.);
          // the reference alpha(e) comes from its own RK4 solution of the
          // dimensionless collision (step 1e-4): a few 1e-7
          EXPECT_NEAR(got, e, 2e-6) << "Hertz, e " << e << ", v0 " << v0;
          // Tsuji's dashpot: e independent of the impact speed
          if (v0 == 0.1)
            e_first = got;
          else
            EXPECT_NEAR(got, e_first, 1e-9) << "Hertz, e " << e;
          std::cout << "Hertz, e = " << e << ", v0 = " << v0 << ": error "
                    << got - e << "\n";
        }
    }
  {
    ContactParameters cp =
      parameters(NormalLaw::linear, DampingMode::constant_rate);
    cp.normal_damping_rate = 5e4;
    const ContactCoefficients c = ContactModel(cp).coefficients();
    const double ms = 0.5 * m, g = 0.5 * c.gamma_n;
    const double wd = std::sqrt(c.kn / ms - g * g);
    const double ref = std::exp(-g * M_PI / wd);
    const double got = integrated_restitution<
      ContactLaw<NormalLinear, DampingConstantRate, TangentialNone>>(
      c, r, m, 0.5, M_PI / wd / 20000.);
    EXPECT_NEAR(got, ref, 1e-9) << "constant rate";
    std::cout << "linear, constant rate, e = " << ref << ": error "
              << got - ref << "\n";
  }
}

// Tangential spring: a contact of constant overlap sliding at constant
// tangential velocity. While it sticks F_t = -(k_t s + c_t v_t) with
// s = v_t t; it then reaches the Coulomb limit |F_t| = mu |F_n| and stays
// there, opposite to v_t, with the history rescaled so that
// k_t |s| + c_t |v_t| = mu |F_n|.
TEST(Contact, CoulombLimitReachedInSliding)
{
  const ContactParameters cp =
    parameters(NormalLaw::linear, DampingMode::restitution);
  const ContactCoefficients c = ContactModel(cp).coefficients();
  const double r = 1e-3, delta = 2e-5, vt = 0.01, dt = 1e-7;
  PairState s{};
  s.radi = s.radj = r;
  s.meff = 1e-5;
  s.mu = 0.4;
  s.del = Vec3{0., 2. * r - delta, 0.};
  s.vr = Vec3{vt, 0., 0.};
  const double rsq = dot(s.del, s.del);
  using Law = ContactLaw<NormalLinear, DampingRestitution,
                         TangentialLinearHistory>;
  const double kt = c.kt_ratio * c.kn;
  const double ct = c.ct_ratio * c.damping_factor * std::sqrt(c.kn * s.meff);
  const double fn = c.kn * delta, limit = s.mu * fn;
  Vec3 shear{0., 0., 0.}, f, tor;
  bool stuck_checked = false, slid = false;
  for (int n = 1; n <= 200000 && !slid; ++n)
    {
      Law::force(c, s, rsq, dt, 1., shear, f, tor);
      EXPECT_NEAR(f.y, fn, 1e-12 * fn);
      const double ft = -f.x;
      if (kt * n * vt * dt + ct * vt < 0.5 * limit)
        {
          EXPECT_NEAR(ft, kt * n * vt * dt + ct * vt, 1e-9 * limit);
          EXPECT_NEAR(shear.x, n * vt * dt, 1e-9 * n * vt * dt);
          stuck_checked = true;
        }
      if (kt * n * vt * dt + ct * vt > limit)
        {
          // sliding: at the limit, opposite to v_t
          EXPECT_NEAR(ft, limit, 1e-12 * limit);
          EXPECT_NEAR(kt * shear.x + ct * vt, limit, 1e-12 * limit);
          EXPECT_EQ(f.z, 0.);
          // tor = n x F_t (the torques are -R_i tor, -R_j tor)
          EXPECT_NEAR(tor.z, -(s.del.y / std::sqrt(rsq)) * -ft, 1e-12 * ft);
          slid = true;
        }
    }
  EXPECT_TRUE(stuck_checked);
  EXPECT_TRUE(slid);
  // further sliding keeps the force at the limit
  for (int n = 0; n < 1000; ++n)
    Law::force(c, s, rsq, dt, 1., shear, f, tor);
  EXPECT_NEAR(-f.x, limit, 1e-12 * limit);
}

// The two tangential conventions on one contact. In a first evaluation
// (no history) their forces agree to round-off. A stuck history carried
// to a normal turned by theta, with no tangential motion: pair granular
// rotates it onto the new tangent plane at its length, gran/hooke/history
// projects it (length cos theta). Sliding: both hold the force at the
// Coulomb limit.
TEST(Contact, TangentialConventionsRotateOrProjectTheHistory)
{
  const ContactParameters cp =
    parameters(NormalLaw::linear, DampingMode::restitution);
  const ContactCoefficients c = ContactModel(cp).coefficients();
  using LH = ContactLaw<NormalLinear, DampingRestitution,
                        TangentialLinearHistory>;
  using GH = ContactLaw<NormalLinear, DampingRestitution,
                        TangentialGranularHistory>;
  static_assert(!LH::contact_point_lever && GH::contact_point_lever);
  const double r = 1e-3, delta = 2e-5, dt = 1e-7, theta = 0.2;
  PairState s{};
  s.radi = s.radj = r;
  s.meff = 1e-5;
  s.mu = 0.4;
  const double d = 2. * r - delta;
  // first evaluation of a moving, spinning contact
  s.del = Vec3{0.3 * d, 0.8 * d, std::sqrt(1. - 0.73) * d};
  s.vr = Vec3{0.01, -0.004, 0.002};
  s.wi = Vec3{3., -1., 2.};
  s.wj = Vec3{-1., 4., 0.5};
  const double rsq = dot(s.del, s.del);
  Vec3 h1{}, h2{}, f1, f2, t1, t2;
  LH::force(c, s, rsq, dt, 0., h1, f1, t1);
  GH::force(c, s, rsq, dt, 0., h2, f2, t2);
  EXPECT_LT(norm(f1 - f2), 1e-14 * norm(f1));
  EXPECT_LT(norm(t1 - t2), 1e-13 * norm(t1));
  EXPECT_GT(norm(t1), 0.);

  // a stuck history along x on the normal y, the normal turned by theta
  // about z
  s.vr = s.wi = s.wj = Vec3{};
  s.del = Vec3{-std::sin(theta) * d, std::cos(theta) * d, 0.};
  const double s0 = 1e-7; // |F_t| = k_t s0, far below the Coulomb limit
  Vec3 hl{s0, 0., 0.}, hg{s0, 0., 0.};
  LH::force(c, s, dot(s.del, s.del), dt, 1., hl, f1, t1);
  GH::force(c, s, dot(s.del, s.del), dt, 1., hg, f2, t2);
  const Vec3 n = (1. / d) * s.del;
  EXPECT_NEAR(norm(hg), s0, 1e-14 * s0);
  EXPECT_NEAR(dot(hg, n), 0., 1e-14 * s0);
  EXPECT_NEAR(norm(hl), s0 * std::cos(theta), 1e-14 * s0);
  EXPECT_NEAR(dot(hl, n), 0., 1e-14 * s0);
  const double kt = c.kt_ratio * c.kn;
  EXPECT_NEAR(norm(f2 - dot(f2, n) * n), kt * s0, 1e-12 * kt * s0);

  // sliding at the limit
  s.del = Vec3{0., d, 0.};
  s.vr = Vec3{0.01, 0., 0.};
  const double limit = s.mu * c.kn * delta;
  Vec3 h{};
  for (int k = 0; k < 200000; ++k)
    GH::force(c, s, dot(s.del, s.del), dt, 1., h, f2, t2);
  EXPECT_NEAR(-f2.x, limit, 1e-12 * limit);
  EXPECT_NEAR(t2.z, limit, 1e-12 * limit); // tor = n x F_t, n = y
}

// Friction mixing: the rules, and the table a ContactModel makes from them.
TEST(Contact, FrictionMixing)
{
  EXPECT_EQ(mix_friction(FrictionMixing::minimum, 0.2, 0.5), 0.2);
  EXPECT_EQ(mix_friction(FrictionMixing::minimum, 0., 0.5), 0.);
  EXPECT_DOUBLE_EQ(mix_friction(FrictionMixing::arithmetic_mean, 0.2, 0.5),
                   0.35);
  EXPECT_DOUBLE_EQ(mix_friction(FrictionMixing::geometric_mean, 0.2, 0.8),
                   0.4);
  EXPECT_EQ(mix_friction(FrictionMixing::maximum, 0.2, 0.5), 0.5);
  EXPECT_EQ(mix_friction(FrictionMixing::maximum, 0.5, 0.), 0.5);
  ContactParameters cp;
  cp.friction = {0., 0.3, 0.6};
  for (const FrictionMixing rule :
       {FrictionMixing::minimum, FrictionMixing::arithmetic_mean,
        FrictionMixing::geometric_mean, FrictionMixing::maximum})
    {
      cp.mixing = rule;
      const ContactModel model(cp);
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int b = 0; b < 3; ++b)
          {
            EXPECT_EQ(model.friction(a, b),
                      mix_friction(rule, cp.friction[a], cp.friction[b]));
            EXPECT_EQ(model.friction(a, b), model.friction(b, a));
          }
    }
}
