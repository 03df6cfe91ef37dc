#pragma once
/**
 * @file contact_models.h
 * The contact law composed at compile time from small parts, in the manner
 * of LAMMPS `pair granular`: a normal elastic model (NormalLinear,
 * NormalHertz), a normal damping model (DampingRestitution,
 * DampingConstantRate) and a tangential model (TangentialNone,
 * TangentialLinearHistory). Each part is a struct of static functions with
 * the common interface of its kind (below); ContactLaw<Normal, Damping,
 * Tangential> composes them, and its force() is what the pair loop calls.
 * The engine picks one instantiation at set-up (with_contact_law()), so
 * the loop has no virtual call and no branch on the model.
 *
 * The arithmetic is LAMMPS `pair gran/hooke/history` term by term
 * (README, "Contact law"); TangentialGranularHistory is the tangential
 * part of LAMMPS `pair granular` instead. The parts keep the exact expression trees of
 * the single law they replace (the same IEEE operations in the same
 * order; the library has no FMA contraction), so that every instantiation
 * gives the same bits as before and in every pair-kernel variant.
 *
 * Every function the pair loop reaches is always inlined: it is then
 * compiled for the instruction set of the calling kernel variant, and the
 * flat pair loop stays vectorisable. Results are written field by field
 * (no aggregate copies of the lane-private locals, which stop the
 * vectoriser).
 */

#include <shearzone/particles/contact.h>
#include <shearzone/particles/vec3.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#define SZ_CONTACT_INLINE [[gnu::always_inline]] inline

namespace shearzone::particles
{
  /// The geometry of one pair in contact, shared by the parts.
  struct ContactGeometry
  {
    /// r = |del| (m), 1/r, 1/r^2
    double r, rinv, rsqinv;
    /// R_i + R_j (m)
    double radsum;
    /// delta = R_i + R_j - r (m)
    double overlap;
    /// v_r . del (m^2/s)
    double vnnr;
  };

  /// What the normal model hands to the damping and tangential models.
  struct NormalTerms
  {
    /// the pair's normal stiffness k: elastic force k delta (N/m); the
    /// tangential spring is k_t = (k_t/k_n) k
    double k;
    /// effective radius R* = R_i R_j / (R_i + R_j) (m); Hertz only
    double reff;
    /// sqrt(R* delta) (m), the Hertz stiffness factor; Hertz only
    double poly;
  };

  // ------------------------------------------------------------------
  // Normal elastic models. Interface:
  //   law                           the NormalLaw it implements
  //   terms(c, s, g, n)             the pair's NormalTerms
  //   restitution_mass_stiffness(c, s, g, n)
  //                                 (c_n / damping_factor)^2 of the
  //                                 restitution dashpot
  //   scale_rate_dashpot(cn, n)     c_n of the constant-rate dashpot from
  //                                 m* gamma_n
  //   restitution_damping_factor(e) damping_factor for restitution e
  //   stiffness_scale(reff, ov)     k / k_n at overlap ov (run-time uses)
  //   elastic_energy(kn, reff, ov)  energy of the normal spring (J)
  //   linearised_stiffness(kn, reff, ov)
  //                                 stiffness of the stability limit (N/m)
  // ------------------------------------------------------------------

  /// Linear spring F = k_n delta, k_n in N/m (LAMMPS gran/hooke).
  struct NormalLinear
  {
    static constexpr NormalLaw law = NormalLaw::linear;

    template <typename C>
    SZ_CONTACT_INLINE static void terms(const C &c, const PairState &,
                                        const ContactGeometry &,
                                        NormalTerms &n)
    {
      n.k = c.kn;
      n.reff = 0.;
      n.poly = 1.;
    }

    /// m* k_n: c_n = 2 beta sqrt(k_n m*)
    template <typename C>
    SZ_CONTACT_INLINE static double
    restitution_mass_stiffness(const C &c, const PairState &s,
                               const ContactGeometry &, const NormalTerms &)
    {
      return c.kn * s.meff;
    }

    /// c_n = m* gamma_n (LAMMPS's gamma_n)
    SZ_CONTACT_INLINE static double scale_rate_dashpot(const double cn,
                                                       const NormalTerms &)
    {
      return cn;
    }

    /// beta = -ln e / sqrt(pi^2 + ln^2 e), times 2: the exact restitution
    /// of the linear spring-dashpot
    static double restitution_damping_factor(const double e)
    {
      const double L = -std::log(e);
      return 2. * L / std::sqrt(M_PI * M_PI + L * L);
    }

    static double stiffness_scale(const double, const double) { return 1.; }

    static double elastic_energy(const double kn, const double,
                                 const double overlap)
    {
      return 0.5 * kn * overlap * overlap;
    }

    static double linearised_stiffness(const double kn, const double,
                                       const double)
    {
      return kn;
    }
  };

  /// Hertz F = k_n sqrt(R* delta) delta, k_n in Pa (= 4 E*/3; LAMMPS
  /// gran/hertz convention).
  struct NormalHertz
  {
    static constexpr NormalLaw law = NormalLaw::hertz;

    template <typename C>
    SZ_CONTACT_INLINE static void terms(const C &c, const PairState &s,
                                        const ContactGeometry &g,
                                        NormalTerms &n)
    {
      n.reff = s.radi * s.radj / g.radsum;
      n.poly = std::sqrt(n.reff * g.overlap);
      n.k = c.kn * n.poly;
    }

    /// m* k_n sqrt(R*) delta^(1/2): Tsuji's c_n = alpha(e) sqrt(m* k_n
    /// sqrt(R*)) delta^(1/4), for which e does not depend on the impact
    /// speed
    template <typename C>
    SZ_CONTACT_INLINE static double
    restitution_mass_stiffness(const C &c, const PairState &s,
                               const ContactGeometry &g, const NormalTerms &n)
    {
      return s.meff * c.kn * std::sqrt(n.reff) * std::sqrt(g.overlap);
    }

    /// c_n = m* gamma_n sqrt(R* delta), as LAMMPS gran/hertz
    SZ_CONTACT_INLINE static double scale_rate_dashpot(const double cn,
                                                       const NormalTerms &n)
    {
      return cn * n.poly;
    }

    /// alpha(e) of the dimensionless damped Hertz collision
    static double restitution_damping_factor(const double e)
    {
      return hertz_damping_for_restitution(e);
    }

    static double stiffness_scale(const double reff, const double overlap)
    {
      return std::sqrt(reff * overlap);
    }

    static double elastic_energy(const double kn, const double reff,
                                 const double overlap)
    {
      return 0.4 * kn * std::sqrt(reff) * std::pow(overlap, 2.5);
    }

    /// the tangent stiffness (3/2) k_n sqrt(R* delta)
    static double linearised_stiffness(const double kn, const double reff,
                                       const double overlap)
    {
      return 1.5 * kn * std::sqrt(reff * overlap);
    }
  };

  // ------------------------------------------------------------------
  // Normal damping models. Interface:
  //   mode                                  the DampingMode it implements
  //   coefficient<Normal>(c, s, g, n)       the pair's c_n (kg/s)
  //   damping_factor<Normal>(prm)           ContactModel::damping_factor
  // ------------------------------------------------------------------

  /// c_n from a restitution coefficient e, the same for every pair.
  struct DampingRestitution
  {
    static constexpr DampingMode mode = DampingMode::restitution;

    template <typename Normal, typename C>
    SZ_CONTACT_INLINE static double coefficient(const C &c,
                                                const PairState &s,
                                                const ContactGeometry &g,
                                                const NormalTerms &n)
    {
      return c.damping_factor *
             std::sqrt(Normal::restitution_mass_stiffness(c, s, g, n));
    }

    template <typename Normal>
    static double damping_factor(const ContactParameters &prm)
    {
      return Normal::restitution_damping_factor(prm.restitution);
    }
  };

  /// c_n = m* gamma_n with a constant rate gamma_n (1/s), LAMMPS's
  /// convention (times sqrt(R* delta) for Hertz).
  struct DampingConstantRate
  {
    static constexpr DampingMode mode = DampingMode::constant_rate;

    template <typename Normal, typename C>
    SZ_CONTACT_INLINE static double coefficient(const C &c,
                                                const PairState &s,
                                                const ContactGeometry &,
                                                const NormalTerms &n)
    {
      return Normal::scale_rate_dashpot(s.meff * c.gamma_n, n);
    }

    template <typename Normal>
    static double damping_factor(const ContactParameters &)
    {
      return 0.;
    }
  };

  // ------------------------------------------------------------------
  // Tangential models. Interface:
  //   friction       true if the model has a tangential force (rotation
  //                  is integrated)
  //   contact_point_lever
  //                  true if the torque's lever arm is R - delta/2 (the
  //                  force at the contact point), false for R
  //   force(c, s, g, n, cn, ccel, dt, update, shear, f, tor)
  //                  adds the tangential force to f (f holds the normal
  //                  force ccel del), writes tor and the history shear
  // ------------------------------------------------------------------

  /// The friction of a contact between materials of frictions @p a and
  /// @p b under the rule @p mixing.
  inline double mix_friction(const FrictionMixing mixing, const double a,
                             const double b)
  {
    switch (mixing)
      {
        case FrictionMixing::minimum:
          return std::min(a, b);
        case FrictionMixing::arithmetic_mean:
          return 0.5 * (a + b);
        case FrictionMixing::geometric_mean:
          return std::sqrt(a * b);
        case FrictionMixing::maximum:
          return std::max(a, b);
      }
    return std::min(a, b);
  }

  /// No tangential force: every friction is zero.
  struct TangentialNone
  {
    static constexpr bool friction = false;
    static constexpr bool contact_point_lever = false;

    template <typename C>
    SZ_CONTACT_INLINE static void
    force(const C &, const PairState &, const ContactGeometry &,
          const NormalTerms &, double, double, double, double, Vec3 &,
          Vec3 &, Vec3 &tor)
    {
      tor.x = tor.y = tor.z = 0.;
    }
  };

  /// The tangential relative velocity at the contact point, v_t = v_r -
  /// v_n - ((R_i w_i + R_j w_j) / r) x del, the same for both tangential
  /// conventions (LAMMPS's expression tree).
  SZ_CONTACT_INLINE Vec3 contact_point_velocity(const PairState &s,
                                                const ContactGeometry &g)
  {
    const Vec3 &d = s.del;
    const Vec3 vt = s.vr - (g.vnnr * g.rsqinv) * d;
    const Vec3 wr = g.rinv * (s.radi * s.wi + s.radj * s.wj);
    return Vec3{vt.x - (d.z * wr.y - d.y * wr.z),
                vt.y - (d.x * wr.z - d.z * wr.x),
                vt.z - (d.y * wr.x - d.x * wr.y)};
  }

  /**
   * Linear spring with history and a dashpot, Coulomb limit (Cundall-Strack
   * as LAMMPS gran/hooke/history): s <- s + v_t dt, projected on the
   * tangent plane; F_t = -(k_t s + c_t v_t) with k_t = (k_t/k_n) k and
   * c_t = (c_t/c_n) c_n; at |F_t| > mu |F_n| the force is scaled to the
   * limit and s rescaled to match. mu is the pair's mixed friction
   * (PairState::mu, from ContactModel's table).
   */
  struct TangentialLinearHistory
  {
    static constexpr bool friction = true;
    static constexpr bool contact_point_lever = false;

    template <typename C>
    SZ_CONTACT_INLINE static void
    force(const C &c, const PairState &s, const ContactGeometry &g,
          const NormalTerms &n, const double cn, const double ccel,
          const double dt, const double update, Vec3 &shear, Vec3 &f,
          Vec3 &tor)
    {
      const Vec3 &d = s.del;
      const double rinv = g.rinv, rsqinv = g.rsqinv;
      const double kt = c.kt_ratio * n.k;
      const double ct = c.ct_ratio * cn;
      const Vec3 vtr = contact_point_velocity(s, g);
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
      const double fn = s.mu * std::fabs(ccel * g.r);
      const double fs2 = dot(fs, fs);
      if (fs2 > fn * fn)
        {
          if (sheared && kt > 0.)
            {
              const double ratio = fn / std::sqrt(fs2);
              const double gr = ct / kt;
              sh.x = ratio * (sh.x + gr * vtr.x) - gr * vtr.x;
              sh.y = ratio * (sh.y + gr * vtr.y) - gr * vtr.y;
              sh.z = ratio * (sh.z + gr * vtr.z) - gr * vtr.z;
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
  };

  /**
   * The tangential part of LAMMPS `pair granular` with `tangential
   * linear_history` (TangentialConvention::pair_granular), in its order of
   * operations: with n = del / r, the history s is first rotated onto the
   * tangent plane at its length, s <- |s| (s - (s.n) n) / |s - (s.n) n|,
   * where |s.n| k_t exceeds 1e-10 of the Coulomb limit mu |F_n|; then s <-
   * s + v_t dt; F_t = -(k_t s + c_t v_t); at |F_t| > mu |F_n| the history
   * becomes -(mu |F_n| F_t / |F_t| + c_t v_t) / k_t and F_t is scaled to
   * the limit. The torque acts at the contact point (contact_point_lever):
   * -(R_i - delta/2) n x F_t on i. The same force as
   * TangentialLinearHistory in a first force evaluation (no history), and
   * different by the history's rotation and the lever arm afterwards.
   */
  struct TangentialGranularHistory
  {
    static constexpr bool friction = true;
    static constexpr bool contact_point_lever = true;

    template <typename C>
    SZ_CONTACT_INLINE static void
    force(const C &c, const PairState &s, const ContactGeometry &g,
          const NormalTerms &n, const double cn, const double ccel,
          const double dt, const double update, Vec3 &shear, Vec3 &f,
          Vec3 &tor)
    {
      const Vec3 &d = s.del;
      const double rinv = g.rinv;
      const double kt = c.kt_ratio * n.k;
      const double ct = c.ct_ratio * cn;
      const Vec3 vtr = contact_point_velocity(s, g);
      const double nx = d.x * rinv, ny = d.y * rinv, nz = d.z * rinv;
      const double fscrit = s.mu * std::fabs(ccel * g.r);
      Vec3 sh{shear.x, shear.y, shear.z};
      // the rotation onto the tangent plane, at the history's length
      const double rsht = sh.x * nx + sh.y * ny + sh.z * nz;
      const bool frame = update != 0. && std::fabs(rsht) * kt > 1e-10 * fscrit;
      const double shrmag = std::sqrt(dot(sh, sh));
      const Vec3 pr{sh.x - rsht * nx, sh.y - rsht * ny, sh.z - rsht * nz};
      const double prjmag = std::sqrt(dot(pr, pr));
      const double scale = prjmag > 0. ? shrmag / prjmag : 0.;
      sh.x = frame ? pr.x * scale : sh.x;
      sh.y = frame ? pr.y * scale : sh.y;
      sh.z = frame ? pr.z * scale : sh.z;
      const double du = update * dt;
      sh.x += vtr.x * du;
      sh.y += vtr.y * du;
      sh.z += vtr.z * du;
      Vec3 fs{-kt * sh.x - ct * vtr.x, -kt * sh.y - ct * vtr.y,
              -kt * sh.z - ct * vtr.z};
      const double fsm = std::sqrt(dot(fs, fs));
      if (fsm > fscrit)
        {
          if (dot(sh, sh) != 0.)
            {
              const double a = -1. / kt;
              sh.x = a * (fscrit * fs.x / fsm + ct * vtr.x);
              sh.y = a * (fscrit * fs.y / fsm + ct * vtr.y);
              sh.z = a * (fscrit * fs.z / fsm + ct * vtr.z);
              const double ratio = fscrit / fsm;
              fs.x *= ratio;
              fs.y *= ratio;
              fs.z *= ratio;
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
      tor.x = ny * fs.z - nz * fs.y;
      tor.y = nz * fs.x - nx * fs.z;
      tor.z = nx * fs.y - ny * fs.x;
    }
  };

  // ------------------------------------------------------------------
  // The composition.
  // ------------------------------------------------------------------

  /**
   * The contact law of the parts @p Normal, @p Damping, @p Tangential:
   * F_n = (k delta / r - c_n (v_r . del) / r^2) del with k and c_n from the
   * normal and damping models, then the tangential model's force and
   * torque.
   */
  template <typename Normal, typename Damping, typename Tangential>
  struct ContactLaw
  {
    using normal = Normal;
    using damping = Damping;
    using tangential = Tangential;
    /// the force loop integrates rotation and carries history
    static constexpr bool friction = Tangential::friction;
    /// the torques are -(R_i - delta/2) tor and -(R_j - delta/2) tor
    static constexpr bool contact_point_lever = Tangential::contact_point_lever;

    /**
     * The force on particle i from j, @p f, and the vector @p tor such that
     * the torques are -R_i tor on i and -R_j tor on j (as in LAMMPS; R -
     * delta/2 in place of R where contact_point_lever), for a
     * pair in contact (@p rsq = r^2 < (R_i + R_j)^2). @p shear is the
     * tangential displacement history, updated if @p update (it is not in
     * the first force evaluation of a run, as in LAMMPS): @p update is 1
     * or 0, a factor of the increments, so that the kernel has no branch
     * on it. @p c is a ContactCoefficients or any object with its fields
     * (the pair loop passes a thread-local copy, whose loads the
     * vectoriser may speculate).
     */
    template <typename C>
    SZ_CONTACT_INLINE static void
    force(const C &c, const PairState &s, const double rsq, const double dt,
          const double update, Vec3 &shear, Vec3 &f, Vec3 &tor)
    {
      ContactGeometry g;
      g.r = std::sqrt(rsq);
      g.rinv = 1. / g.r;
      g.rsqinv = g.rinv * g.rinv;
      g.radsum = s.radi + s.radj;
      g.overlap = g.radsum - g.r;
      g.vnnr = dot(s.vr, s.del);
      NormalTerms n;
      Normal::terms(c, s, g, n);
      const double cn =
        Damping::template coefficient<Normal>(c, s, g, n);
      const double ccel =
        n.k * g.overlap * g.rinv - cn * g.vnnr * g.rsqinv;
      f.x = ccel * s.del.x;
      f.y = ccel * s.del.y;
      f.z = ccel * s.del.z;
      Tangential::force(c, s, g, n, cn, ccel, dt, update, shear, f, tor);
    }
  };

  /**
   * Calls @p f with a value of the ContactLaw type of @p law, @p damping and
   * @p friction (TangentialLinearHistory, or TangentialGranularHistory
   * under TangentialConvention::pair_granular, or TangentialNone without
   * friction): the one run-time dispatch, at set-up; @p f instantiates
   * what it needs for that type.
   */
  template <typename F>
  decltype(auto) with_contact_law(const NormalLaw law,
                                  const DampingMode damping,
                                  const bool friction,
                                  const TangentialConvention convention,
                                  F &&f)
  {
    const auto by_tangential = [&](auto normal, auto damp) -> decltype(auto) {
      using N = decltype(normal);
      using D = decltype(damp);
      if (friction && convention == TangentialConvention::pair_granular)
        return f(ContactLaw<N, D, TangentialGranularHistory>{});
      if (friction)
        return f(ContactLaw<N, D, TangentialLinearHistory>{});
      return f(ContactLaw<N, D, TangentialNone>{});
    };
    const auto by_damping = [&](auto normal) -> decltype(auto) {
      if (damping == DampingMode::restitution)
        return by_tangential(normal, DampingRestitution{});
      return by_tangential(normal, DampingConstantRate{});
    };
    if (law == NormalLaw::linear)
      return by_damping(NormalLinear{});
    return by_damping(NormalHertz{});
  }

  /// Calls @p f with a value of the normal model of @p law (run-time
  /// uses: energies, stability limit, damping factor).
  template <typename F>
  decltype(auto) with_normal_model(const NormalLaw law, F &&f)
  {
    if (law == NormalLaw::linear)
      return f(NormalLinear{});
    return f(NormalHertz{});
  }
} // namespace shearzone::particles

#undef SZ_CONTACT_INLINE
