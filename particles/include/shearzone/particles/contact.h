#pragma once
/**
 * @file contact.h
 * The contact law between two spheres: its parameters, the per-run
 * coefficients (ContactModel) and the inputs of one pair (PairState). The
 * law itself is composed at compile time from small parts in
 * contact_models.h: a normal elastic model (linear spring or Hertz), a
 * normal damping model (from a restitution coefficient or a constant
 * damping rate) and a tangential model (linear spring with history and
 * Coulomb limit, Cundall-Strack), as ContactLaw<Normal, Damping,
 * Tangential>.
 *
 * The arithmetic follows LAMMPS `pair gran/hooke/history` term by term
 * (README, "Contact law"): with del = x_i - x_j, r = |del|, overlap
 * delta = R_i + R_j - r, v_n the normal relative velocity and v_t the
 * tangential relative velocity at the contact point,
 *   F_n = k_n delta n - c_n v_n,
 *   s  <- s + v_t dt, then s <- s - (s.n) n,
 *   F_t = -(k_t s + c_t v_t), |F_t| <= mu |F_n| (s rescaled at the limit).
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
    geometric_mean,
    /// mu_ij = max(mu_i, mu_j): the rougher surface governs
    maximum
  };

  /// Kinematics of the tangential spring: how its history follows the
  /// contact's rotation and where the tangential force acts.
  enum class TangentialConvention
  {
    /// LAMMPS `pair gran/hooke/history`: s <- s + v_t dt, then projected on
    /// the tangent plane; torque -R_i n x F_t (the force at the distance
    /// R_i from the centre)
    gran_hooke_history,
    /// LAMMPS `pair granular`: s rotated onto the tangent plane at its
    /// length (when its normal part exceeds 1e-10 of the Coulomb limit),
    /// then s <- s + v_t dt; torque -(R_i - delta/2) n x F_t (the force at
    /// the contact point)
    pair_granular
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
    /// kinematics of the tangential spring
    TangentialConvention tangential_convention =
      TangentialConvention::gran_hooke_history;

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

  /// The coefficients the contact law's parts read in the pair loop (a
  /// copy per force evaluation, so that the vectoriser may speculate its
  /// loads).
  struct ContactCoefficients
  {
    /// k_n (N/m or Pa)
    double kn;
    /// linear: 2 beta of c_n = 2 beta sqrt(k_n m*); Hertz: alpha(e)
    double damping_factor;
    /// gamma_n (1/s)
    double gamma_n;
    /// k_t / k_n
    double kt_ratio;
    /// c_t / c_n
    double ct_ratio;
  };

  /**
   * The per-pair coefficients of the contact law, computed once per run
   * from ContactParameters; the force kernel is ContactLaw over the parts
   * of contact_models.h.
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

    /// The coefficients of the pair loop.
    ContactCoefficients coefficients() const
    {
      return {kn, damping_factor, gamma_n, kt_ratio, ct_ratio};
    }

    /// linear: factor 2 beta of c_n = 2 beta sqrt(k_n m*); Hertz: alpha(e)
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
   * Elastic energy stored in a contact of overlap @p overlap (J):
   * linear k_n delta^2 / 2, Hertz (2/5) k_n sqrt(R*) delta^(5/2); the
   * tangential spring adds k_t |s|^2 / 2.
   */
  double elastic_energy(const ContactModel &m, double overlap, double r_eff,
                        const Vec3 &shear);
} // namespace shearzone::particles
