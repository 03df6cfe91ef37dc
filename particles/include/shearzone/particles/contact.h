#pragma once
/**
 * @file contact.h
 * The contact law between two spheres, composed of small parts: a normal
 * elastic law (linear spring or Hertz), a normal dashpot (from a
 * restitution coefficient or from a constant damping rate), and a
 * tangential spring with history and Coulomb limit (Cundall-Strack).
 *
 * The arithmetic follows LAMMPS `pair gran/hooke/history` term by term
 * (README, "Contact law"): with del = x_i - x_j, r = |del|, overlap
 * delta = R_i + R_j - r, v_n the normal relative velocity and v_t the
 * tangential relative velocity at the contact point,
 *   F_n = k_n delta n - c_n v_n,
 *   s  <- s + v_t dt, then s <- s - (s.n) n,
 *   F_t = -(k_t s + c_t v_t), |F_t| <= mu |F_n| (s rescaled at the limit).
 * The coefficients (k_n, c_n, k_t, c_t) of a pair come from the parts
 * below; the loop is a template over the parts, so that the inner loop has
 * no virtual call and no branch on the model.
 */

#include <shearzone/particles/vec3.h>

#include <cmath>
#include <string>
#include <vector>

namespace shearzone::particles
{
  /// Normal elastic law.
  enum class NormalLaw
  {
    /// F = k_n delta, k_n in N/m (LAMMPS gran/hooke)
    linear,
    /// F = k_n sqrt(R* delta) delta, k_n in Pa, R* = R_i R_j/(R_i + R_j)
    /// (LAMMPS gran/hertz convention; k_n = 4 E* / 3)
    hertz
  };

  /// How the normal dashpot coefficient c_n of a pair is set.
  enum class DampingMode
  {
    /// c_n such that every pair has the given restitution coefficient e
    /// (linear: c_n = 2 beta sqrt(k_n m*), beta = -ln e / sqrt(pi^2 + ln^2 e);
    /// Hertz: c_n = alpha(e) sqrt(m* k_n sqrt(R*)) delta^(1/4), Tsuji's form,
    /// for which e does not depend on the impact velocity)
    restitution,
    /// c_n = m* gamma_n with a constant rate gamma_n in 1/s (LAMMPS
    /// convention; for Hertz multiplied by sqrt(R* delta) as in LAMMPS)
    constant_rate
  };

  /// Rule for the microscopic friction of a contact between two materials.
  enum class FrictionMixing
  {
    /// mu_ij = min(mu_i, mu_j): the smoother surface governs
    minimum,
    /// mu_ij = (mu_i + mu_j) / 2
    arithmetic_mean,
    /// mu_ij = sqrt(mu_i mu_j)
    geometric_mean
  };

  /// Parameters of the contact law (README, "Contact law").
  struct ContactParameters
  {
    /// normal elastic law
    NormalLaw normal_law = NormalLaw::linear;
    /// k_n: N/m for the linear law, Pa for Hertz
    double normal_stiffness = 2e5;
    /// k_t / k_n (dimensionless); for Hertz k_t = ratio k_n sqrt(R* delta)
    double tangential_stiffness_ratio = 2. / 7.;
    /// how c_n is set
    DampingMode damping = DampingMode::restitution;
    /// restitution coefficient e of a normal collision, 0 < e <= 1
    /// (DampingMode::restitution)
    double restitution = 0.5;
    /// gamma_n (1/s), DampingMode::constant_rate
    double normal_damping_rate = 0.;
    /// c_t / c_n (dimensionless); LAMMPS's default 0.5
    double tangential_damping_ratio = 0.5;
    /// microscopic friction mu of each material (dimensionless, >= 0)
    std::vector<double> friction{0.5};
    /// rule for contacts between two materials
    FrictionMixing mixing = FrictionMixing::minimum;

    /// Friction of a contact between materials @p a and @p b.
    double mixed_friction(unsigned int a, unsigned int b) const;
    /// True if every friction coefficient is zero (no tangential force,
    /// no rotation).
    bool frictionless() const;
  };

  /**
   * Dimensionless damping alpha of Tsuji's Hertz dashpot for restitution
   * @p e: x'' = -x^(3/2) - alpha x^(1/4) x', x(0) = 0, x'(0) = 1 ends with
   * x' = -e. Found by bisection on hertz_restitution().
   */
  double hertz_damping_for_restitution(double e);

  /**
   * Restitution of the dimensionless Hertz collision with damping @p alpha,
   * and its duration @p duration in units of tau = delta_s / v_0,
   * delta_s = (m* v_0^2 / (k_n sqrt(R*)))^(2/5). Classical RK4 integration
   * with a step of 1e-4 (independent of the DEM integrator).
   */
  double hertz_restitution(double alpha, double &duration);

  /// Undamped dimensionless Hertz contact duration, exactly
  /// 2 (5/4)^(2/5) sqrt(pi) Gamma(7/5) / Gamma(9/10) = 3.2181...
  double hertz_undamped_duration();

  /**
   * The per-pair coefficients of the contact law, computed once per run
   * from ContactParameters; the force kernel is a template over its parts.
   */
  class ContactModel
  {
  public:
    /// Prepare the coefficients; @p n_materials rows of the friction table.
    explicit ContactModel(const ContactParameters &parameters);

    /// The parameters this model was made from.
    const ContactParameters &parameters() const { return prm; }

    /// Friction of a contact between materials a and b (table look-up).
    double friction(const unsigned int a, const unsigned int b) const
    {
      return mu_table[a * n_mat + b];
    }

    /// True if no contact has friction.
    bool frictionless() const { return no_friction; }

    /**
     * Undamped-spring contact duration (s) of a pair of effective mass
     * @p m_eff and effective radius @p r_eff: linear pi sqrt(m_eff / k_n); Hertz
     * at the linearised stiffness (3/2) k_n sqrt(R* delta_max) at the
     * overlap @p overlap_limit (m).
     */
    double contact_duration(double m_eff, double r_eff,
                            double overlap_limit) const;

    /**
     * Analytic collision of two spheres of effective mass @p m_eff and
     * effective radius @p r_eff at normal impact speed @p v0: restitution
     * coefficient and contact duration (s), for both normal laws, under the
     * damping of this model (linear: exact; Hertz: the dimensionless
     * reference of hertz_restitution()).
     */
    void analytic_collision(double m_eff, double r_eff, double v0,
                            double &restitution, double &duration) const;

    /// linear: beta factor of c_n = beta sqrt(k_n m*); Hertz: alpha(e)
    double damping_factor = 0.;
    /// k_n (N/m or Pa)
    double kn = 0.;
    /// k_t / k_n
    double kt_ratio = 0.;
    /// c_t / c_n
    double ct_ratio = 0.;
    /// gamma_n (1/s) for DampingMode::constant_rate
    double gamma_n = 0.;

  private:
    ContactParameters prm;
    unsigned int n_mat;
    std::vector<double> mu_table;
    bool no_friction;
  };

  /// Inputs of one pair for the force kernel.
  struct PairState
  {
    /// x_i - x_j at the nearest image (m)
    Vec3 del;
    /// v_i - v_j at that image (m/s)
    Vec3 vr;
    /// angular velocities (1/s)
    Vec3 wi, wj;
    /// radii (m)
    double radi, radj;
    /// effective mass m_i m_j / (m_i + m_j), or the free particle's mass
    /// against a frozen one (kg)
    double meff;
    /// friction of the pair
    double mu;
  };

  /**
   * The force on particle i from j, @p f, and the vector @p tor such that
   * the torques are -R_i tor on i and -R_j tor on j (as in LAMMPS), for a
   * pair in contact (r < R_i + R_j). @p shear is the tangential
   * displacement history, updated if @p update (it is not in the first
   * force evaluation of a run, as in LAMMPS): @p update is 1 or 0, a
   * factor of the increments, so that the kernel has no branch on it.
   * @p m is a ContactModel or any object with its coefficients kn,
   * damping_factor, gamma_n, kt_ratio and ct_ratio (the pair loop passes
   * a thread-local copy, whose loads the vectoriser may speculate).
   */
  template <NormalLaw law, DampingMode damping, bool friction, typename Model>
  inline void pair_force(const Model &m, const PairState &s,
                         const double rsq, const double dt,
                         const double update, Vec3 &shear, Vec3 &f,
                         Vec3 &tor)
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

  /**
   * Elastic energy stored in a contact of overlap @p overlap (J):
   * linear k_n delta^2 / 2, Hertz (2/5) k_n sqrt(R*) delta^(5/2); the
   * tangential spring adds k_t |s|^2 / 2.
   */
  double elastic_energy(const ContactModel &m, double overlap, double r_eff,
                        const Vec3 &shear);
} // namespace shearzone::particles
