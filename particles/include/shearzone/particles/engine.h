#pragma once
/**
 * @file engine.h
 * The DEM engine: velocity-Verlet integration of translation and rotation
 * (the scheme of LAMMPS fix nve/sphere), the contact forces over a Verlet
 * list, periodic and Lees-Edwards boundaries, walls of frozen spheres with
 * prescribed velocities and a pressure servo, and the measurements.
 *
 * Determinism: forces are first computed per pair (in parallel over
 * spheres, each pair written by one thread), then summed per sphere in the
 * fixed order of the list and its reverse rows. No floating-point atomics
 * are used, so a run gives bitwise the same trajectory for any number of
 * threads.
 */

#include <shearzone/common/errors.h>
#include <shearzone/particles/balance.h>
#include <shearzone/particles/box.h>
#include <shearzone/particles/contact.h>
#include <shearzone/particles/neighbours.h>
#include <shearzone/particles/particles.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace shearzone::particles
{
  /// The run cannot go on: NaN or exploding kinetic energy; the message
  /// says where and what to change.
  class NumericalBlowUp : public NumericalFailure
  {
  public:
    using NumericalFailure::NumericalFailure;
  };

  /// Bad engine set-up (time step, box, overlaps); the message names the
  /// parameter and the fix.
  class SetupError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * Instruction-set variant of the pair loop. Every variant computes the
   * same bits (the same IEEE operations in the same order, no FMA); the
   * wider ones process 4 or 8 list entries at once. automatic, the
   * default, picks the widest this processor has.
   */
  enum class PairKernel
  {
    automatic,
    generic,
    avx2,
    avx512
  };

  /// The widest variant this processor runs.
  PairKernel best_pair_kernel();
  /// Choose the variant for every engine of the process (tests, benchmark);
  /// throws SetupError if the processor lacks its instructions.
  void set_pair_kernel(PairKernel kernel);
  /// The variant in use (automatic resolved).
  PairKernel pair_kernel();
  /// "automatic", "generic", "avx2" or "avx512".
  const char *pair_kernel_name(PairKernel kernel);

  /// A wall: the frozen spheres of one group.
  struct Wall
  {
    /// prescribed velocity of every sphere of the wall (m/s)
    Vec3 velocity;
    /// force on the wall from the free spheres, at the last step (N)
    Vec3 force;
    /// pressure servo on this wall: its velocity along @p normal follows
    /// servo_velocity (sigma - p) / p with sigma = force . normal / area
    bool servo = false;
    /// outward unit normal of the wall (servo)
    Vec3 normal;
    /// area over which the force is spread (m^2) (servo)
    double area = 1.;
    /// target normal stress p (Pa) (servo)
    double target_stress = 0.;
    /// servo velocity scale (m/s) (servo)
    double servo_velocity = 0.;
  };

  /// Pressure servo on the box edge L_y (Lees-Edwards box at given pressure).
  struct BoxServo
  {
    /// on or off
    bool active = false;
    /// target sigma_yy (Pa)
    double target_stress = 0.;
    /// rate gain g: dL_y / dt = g L_y (sigma_yy - p) / p (1/s)
    double rate = 0.;
  };

  /// Engine settings.
  struct EngineParameters
  {
    /// time step (s)
    double time_step = 1e-5;
    /// Verlet skin (m)
    double skin = 0.;
    /// largest initial overlap, as a fraction of the smaller radius of the
    /// pair (dimensionless); also the overlap at which the Hertz stiffness
    /// is taken for the time-step check
    double overlap_limit = 0.05;
    /// stop when the kinetic energy exceeds this many times its largest
    /// value so far plus the elastic energy scale (dimensionless)
    double blow_up_factor = 1e3;
    /// steps between the checks for NaN and exploding energy
    unsigned int check_interval = 100;
    /// gravitational acceleration on the free spheres (m/s^2)
    Vec3 gravity;
    /// advance the Lees-Edwards offset after the force computation instead
    /// of before it, so that the forces of step n+1 see the offset of step
    /// n: the order of LAMMPS's fix deform (end_of_step), for the
    /// cross-check only (it lags by one step)
    bool lammps_offset_lag = false;
  };

  /// Measured quantities (Measurement of the README).
  struct Measurement
  {
    /// simulated time (s)
    double time = 0.;
    /// step count
    std::uint64_t step = 0;
    /// Love-Weber stress, compression positive: contact part
    /// (1/V) sum f_i l_j and kinetic part (1/V) sum m v'_i v'_j (Pa),
    /// row-major 3x3
    std::array<double, 9> stress_contact{}, stress_kinetic{};
    /// translational kinetic energy of the free spheres (J)
    double kinetic_energy = 0.;
    /// the same with the velocity fluctuation v' = v - u(y) (J)
    double fluctuating_kinetic_energy = 0.;
    /// rotational kinetic energy (J)
    double rotational_energy = 0.;
    /// elastic energy of the contacts (J)
    double elastic_energy = 0.;
    /// mean contacts per free sphere
    double coordination = 0.;
    /// solid volume of the free spheres over the region volume
    double volume_fraction = 0.;
    /// total momentum of the free spheres (kg m/s)
    Vec3 momentum;
    /// number of contacts
    std::size_t n_contacts = 0;
  };

  /// An axis-aligned region [lo, hi) (m) for measurements.
  struct Region
  {
    /// lower corner (m)
    Vec3 lo;
    /// upper corner (m)
    Vec3 hi;
  };

  /// The inputs of the engine's pair loop (engine.cc).
  struct PairArgs;

  /**
   * The DEM system and its integrator.
   */
  class Engine
  {
  public:
    /**
     * Take the box, spheres, contact model and settings; @p walls holds one
     * entry per group g >= 1 of the spheres.
     */
    Engine(const Box &box, const Particles &particles,
           const ContactModel &model, const EngineParameters &parameters,
           const std::vector<Wall> &walls = {});

    /**
     * Check the set-up (time step against the contact duration, box edges
     * against the cut-off, initial overlaps against the limit), build the
     * neighbour list and compute the initial forces (no history update).
     * Throws SetupError naming the parameter and the fix.
     */
    void setup();

    /// One velocity-Verlet step. Throws NumericalBlowUp.
    void step();

    /**
     * @p n steps: the same bits as @p n calls of step(), faster. Without
     * a servo (of the box or a wall) the steps between two list builds and
     * health checks run in one parallel region, and each thread follows the
     * force sums and second half kick of its spheres with their first half
     * kick and drift of the next step, without waiting for the other
     * threads: two barriers a step instead of a fork, a join and two
     * barriers. The state between two of the steps is never formed in
     * memory, only at the end of the @p n steps.
     */
    void run(std::uint64_t n);

    /**
     * Largest time step accepted (s): t_c / 10 with t_c the contact
     * duration of the lightest pair (ContactModel::contact_duration()).
     * One tenth keeps omega dt below 2 for a sphere held by up to twelve
     * contacts, the stability limit of velocity Verlet (README).
     */
    double largest_stable_time_step() const;

    /// Measurements over the whole box, or over @p region.
    Measurement measure() const;
    /// Measurements over @p region (contacts weighted by the share of
    /// their two spheres inside).
    Measurement measure(const Region &region) const;

    /**
     * The contact stress carried by each sphere, compression positive: half
     * of sym(f (x) l) of each of its contacts (f the contact force, l the
     * branch vector between the centres), so that the sum over the spheres
     * is the contact part of the Love-Weber stress times the volume (N m).
     * Components in Voigt order xx, yy, zz, yz, xz, xy. Contacts between
     * two wall spheres carry nothing.
     */
    std::vector<std::array<double, 6>> sphere_stresses() const;

    /// The spheres (positions may lie up to half the skin outside the box
    /// between list builds).
    const Particles &particles() const { return p; }
    /// Mutable access, for tests and scenes (call setup() again after).
    Particles &particles() { return p; }
    /// The box.
    const Box &box() const { return bx; }
    /// The walls.
    const std::vector<Wall> &walls() const { return wall; }
    /// Mutable walls (velocity changes take effect at the next step).
    std::vector<Wall> &walls() { return wall; }
    /// The box servo.
    BoxServo &box_servo() { return servo; }
    /// The contact model.
    const ContactModel &model() const { return cm; }
    /// The settings.
    const EngineParameters &parameters() const { return prm; }
    /// The current neighbour list.
    const NeighbourList &neighbour_list() const { return list; }
    /// Tangential history of each list entry (m).
    const std::vector<Vec3> &shear_history() const { return shear; }

    /// Simulated time (s).
    double time() const { return t_now; }
    /// Steps done.
    std::uint64_t steps() const { return n_steps; }
    /// Set the clock of a state that another engine advanced (the spheres
    /// of a LAMMPS run read into this engine for its outputs): simulated
    /// time @p time (s) after @p steps steps.
    void set_clock(const double time, const std::uint64_t steps)
    {
      t_now = time;
      n_steps = steps;
    }
    /// Neighbour-list builds done.
    std::uint64_t n_builds() const { return builds; }
    /// Accumulated shear strain: integral of gamma_dot dt (Lees-Edwards)
    double strain() const { return strain_now; }

    /**
     * Switch Lees-Edwards shear on (rate != 0) or off (rate = 0) from the
     * next step on, with the offset kept; the neighbour list is rebuilt at
     * that step. The velocities are not changed (add the streaming profile
     * u_x = rate (y - L_y/2) if the shear is to start without a transient
     * of its own). Throws SetupError unless x and y are periodic.
     */
    void set_shear_rate(double rate);

    /**
     * Scale the box edges and every position by @p factor (component-wise,
     * about the origin): an affine compression or expansion, e.g. to
     * prepare a dense packing.
     */
    void deform(const Vec3 &factor);

    /// Bytes held by the particle arrays, the neighbour list and the pair
    /// arrays (capacities).
    std::size_t memory_bytes() const;

    /// Append the complete state to @p out (checkpoint payload).
    void serialize(std::string &out) const;
    /// Restore the state written by serialize() from @p in at @p pos;
    /// throws std::runtime_error if the sizes do not match.
    void deserialize(const std::string &in, std::size_t &pos);

    /// Accumulated wall seconds of the force computation (with the first
    /// half kick and the drift of the steps without a list build, which
    /// share its parallel region) and of the list builds.
    double seconds_forces = 0., seconds_builds = 0.;

    /**
     * Fixed shares of the spheres per thread (for tests: the results are the
     * same bits for any shares); empty restores the ranges that adapt to
     * the threads' speeds (ThreadBalance).
     */
    void set_thread_shares(const std::vector<double> &shares)
    {
      for (auto &b : balance)
        b.fix_shares(shares);
    }

  private:
    void rebuild();
    /// pair forces and their sums; with @p kick also the second half kick
    /// of velocity Verlet, in the same pass over the spheres
    void compute_forces(bool update_history, bool kick = false);
    /// What a force_pass did.
    struct Pass
    {
      /// steps completed (forces, sums and kick of each)
      std::uint64_t steps = 0;
      /// the step after them drifted and needs a list build before its
      /// forces
      bool rebuild = false;
    };
    /**
     * One parallel region: with @p with_drift first the first half kick
     * and the drift, then (unless the list must be rebuilt) the pair loop
     * and the sums. With @p max_steps > 1 (with drift, kick and history
     * update; no servo) up to that many steps: each thread drifts its
     * spheres for the next step right after their sums, and the region
     * ends at a list build. The
     * caller has applied begin_step() of the first step; the region
     * applies begin_step() and end_step_offset() of the later ones to its
     * own copies, and the caller replays them on the engine's (the same
     * arithmetic, the same bits).
     */
    template <typename Law, bool le>
    Pass force_pass(bool update_history, bool kick, bool with_drift,
                    std::uint64_t max_steps);
    /// force_pass for the contact law and rotation of the run (chosen at
    /// set-up) and its shear
    Pass force_evaluation(bool update_history, bool kick, bool with_drift,
                          std::uint64_t max_steps = 1);
    /// rotation and force_passes for the contact model: the one run-time
    /// choice of the ContactLaw<Normal, Damping, Tangential> instantiation
    /// (contact_models.h), made at set-up and after deserialisation
    void choose_contact_law();
    void fill_pair_args(PairArgs &a, bool update_history);
    /// the Lees-Edwards offset (unless it lags), image drift and strain of
    /// the step about to start, on @p b, @p drift and @p strain
    void begin_step(Box &b, double &drift, double &strain) const;
    /// the lagging Lees-Edwards offset of the step just ended
    void end_step_offset(Box &b) const;
    /// force sums of the spheres [i0, i1) in row order, then the kick
    void sum_spheres(std::size_t i0, std::size_t i1, bool kick);
    /// first half kick and drift of [i0, i1); the largest squared
    /// displacement since the list build
    double drift_spheres(std::size_t i0, std::size_t i1);
    /// the steps of the Pass @p r: the engine's clock, offset, drift and
    /// strain as the steps would have left them; then the list build and
    /// forces of a step left to rebuild. Returns the steps completed.
    std::uint64_t finish_pass(const Pass &r);
    /// the force on each wall (sum over its spheres)
    void sum_wall_forces();
    /// threads of the per-sphere loops for the current size
    int team() const;
    /// the entry_ arrays for the current list
    void prepare_entries();
    void check_health();
    Measurement measure_impl(const Region *region) const;

    Box bx;
    Particles p;
    ContactModel cm;
    EngineParameters prm;
    std::vector<Wall> wall;
    BoxServo servo;
    NeighbourList list;
    std::vector<Vec3> shear, fpair, tpair;
    /// delta / 2 of each entry, the lever arm's offset of a contact-point
    /// law (TangentialConvention::pair_granular; empty otherwise): written
    /// by the pair loop and read by the sums of the same pass
    std::vector<double> lever_offset;
    std::vector<double> virial_yy;
    /// f_y del_y of each list entry (scratch of the pair loop)
    std::vector<double> virial_pair;
    /// friction, effective mass and radii of each list entry
    /// (prepare_entries)
    std::vector<double> entry_mu, entry_meff, entry_ri, entry_rj;
    std::vector<Vec3> x_ref;
    double image_drift = 0.;
    double t_now = 0.;
    double strain_now = 0.;
    std::uint64_t n_steps = 0, builds = 0;
    double ke_max = 0.;
    bool has_walls = false, rotation = false, ready = false;
    /// the torques act at the contact point (R - delta/2)
    bool contact_lever = false;
    /// force_pass of the run's contact law without and with Lees-Edwards
    /// shear (choose_contact_law)
    using ForcePass = Pass (Engine::*)(bool, bool, bool, std::uint64_t);
    std::array<ForcePass, 2> force_passes{};
    double max_radius = 0.;
    /// each thread's range of spheres in the three parallel phases of a
    /// step, balanced apart because the threads' relative speeds differ
    /// between them (a speed setting, not state: not checkpointed, no
    /// effect on the results)
    enum Phase
    {
      drift = 0, ///< first half kick and drift
      pairs = 1, ///< pair loop (the rows of the range)
      sums = 2   ///< force sums and second half kick
    };
    std::array<ThreadBalance, 3> balance;
  };
} // namespace shearzone::particles
