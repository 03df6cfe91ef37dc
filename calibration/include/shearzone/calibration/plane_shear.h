#pragma once
/**
 * @file plane_shear.h
 * One calibration point: a periodic Lees-Edwards box of one material,
 * compressed from a random loose state to the normal stress p, then sheared
 * at the inertial number I with the box edge L_y on a pressure servo, until
 * the mean of mu_eff = -sigma_xy / sigma_yy over the steady part is known to
 * the target standard error (calibration/README.md).
 *
 * Units: the mean grain diameter d, the grain density rho and the pressure
 * p are the units of the scene (d = 1 mm, rho = 2500 kg/m^3, p = 100 Pa;
 * only the dimensionless numbers below matter): I = gamma_dot d /
 * sqrt(p / rho), kappa = k_n / (p d), time in t_i = d sqrt(rho / p).
 */

#include <shearzone/particles/engine.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace shearzone::calibration
{
  /// Grain and run parameters of a point.
  struct PlaneShearParameters
  {
    /// microscopic friction mu
    double friction = 0.5;
    /// inertial number I of the imposed shear rate
    double inertial_number = 1e-2;
    /// number of spheres N
    unsigned int particles = 2000;
    /// kappa = k_n / (p d)
    double stiffness = 1e4;
    /// normal restitution coefficient
    double restitution = 0.5;
    /// r_max / r_min (radii uniform in [r_min, ratio r_min])
    double radius_ratio = 1.3;
    /// seed of the radii and the initial positions
    std::uint64_t seed = 1;
    /// servo gain g t_i (dL_y/dt = g L_y (sigma_yy - p) / p)
    double servo_rate = 0.1;
    /// shear strain always discarded at the start of the shear
    double transient_strain = 1.;
    /// least strain to average over (after the transient)
    double minimum_strain = 2.;
    /// strain to average over at most
    double maximum_strain = 20.;
    /// target standard error of mu_eff
    double target_error = 5e-3;
    /// strain between two samples
    double sample_strain = 5e-3;
    /// time step in units of the contact duration t_c
    double time_step = 0.02;
    /// engine of the shear: "native", or "lammps" (the compression is
    /// native either way; the shear then runs in LAMMPS in segments)
    std::string engine = "native";
    /// LAMMPS processes (mpirun -np) and command (engine "lammps")
    unsigned int processes = 1;
    std::string lammps_command = "lmp";

    /// Directory name of the point: mu<mu>_I<I>_N<N>_kappa<kappa>, with
    /// _lammps for the LAMMPS engine.
    std::string name() const;
    /// Hash of what determines the trajectory (checkpoints).
    std::uint64_t physics_hash() const;
    /// Hash of everything, including the stopping rule (finished results).
    std::uint64_t result_hash() const;
    /// Check the ranges; throws InputError naming @p section.
    void check(const std::string &section) const;
  };

  /// The measured point.
  struct PlaneShearResult
  {
    /// mean mu_eff = <-sigma_xy> / <sigma_yy> over the steady part, and its
    /// standard error (integrated autocorrelation time of the linearised
    /// ratio, Sokal's window)
    double mu_eff = 0., mu_eff_error = 0.;
    /// the same error by blocking (Flyvbjerg-Petersen, Lee-Needs-Foulkes
    /// block size), the cross-check
    double mu_eff_error_blocking = 0.;
    /// true if the window was found and the window holds >= 50 tau_int
    bool error_converged = false;
    /// volume fraction and coordination (contacts per sphere), with errors
    double volume_fraction = 0., volume_fraction_error = 0.;
    double coordination = 0., coordination_error = 0.;
    /// mean sigma_yy / p
    double normal_stress = 0.;
    /// inertial number reached: gamma_dot d / sqrt(<sigma_yy> / rho)
    double inertial_number = 0.;
    /// shear strain discarded (the larger of the parameter and MSER-5)
    double transient_strain = 0.;
    /// shear strain averaged over
    double averaged_strain = 0.;
    /// drift of mu_eff between the halves of the window, in standard errors
    double drift_z = 0.;
    /// integrated autocorrelation time of mu_eff (in strain)
    double correlation_strain = 0.;
    /// number of samples averaged
    std::size_t samples = 0;
    /// true if the target error was reached with a converged error and no
    /// drift beyond 3 standard errors; false: the maximum strain ended it
    bool reached_target = false;
    /// simulated time of the compression (t_i) and total steps
    double compression_time = 0.;
    std::uint64_t steps = 0;
    /// wall seconds of the point (over all restarts) and its speed
    double wall_seconds = 0., particle_steps_per_second = 0.;
  };

  /// One sample of the shear phase.
  struct ShearSample
  {
    /// shear strain since the start of the shear
    double strain;
    /// -sigma_xy / p and sigma_yy / p (contact and kinetic parts)
    double shear_stress, normal_stress;
    /// volume fraction, coordination
    double volume_fraction, coordination;
  };

  /**
   * Analyse the samples of the shear phase: truncation, means, errors,
   * drift (the rules of calibration/README.md). Needs at least 32 samples
   * after the truncation; throws std::invalid_argument otherwise.
   */
  PlaneShearResult analyse(const PlaneShearParameters &prm,
                           const std::vector<ShearSample> &samples);

  /// How a point run is driven.
  struct PointControl
  {
    /// set (for example by a signal handler) to stop at the next sample
    /// with a checkpoint
    const std::atomic<bool> *stop = nullptr;
    /// stop with a checkpoint once the shear strain reaches this (tests)
    double stop_at_strain = HUGE_VAL;
    /// wall seconds between checkpoints
    double checkpoint_seconds = 120.;
    /// wall seconds between progress lines
    double progress_seconds = 30.;
    /// OpenMP threads of this point
    unsigned int threads = 1;
    /// where the progress lines go
    std::function<void(const std::string &)> log;
  };

  /// Outcome of run_point().
  enum class PointStatus
  {
    /// result.json written
    finished,
    /// stopped with a checkpoint; run again to continue
    interrupted
  };

  /**
   * Run (or continue) the point in @p dir: return its result at once if
   * DIR/result.json holds one of the same parameters (read_result());
   * continue from DIR/checkpoint if
   * it exists and matches, otherwise start from a random placement. Writes
   * DIR/samples.csv and DIR/result.json (atomically) when the stopping rule
   * is met, and keeps the final checkpoint so that a stricter rule can
   * continue the run. Throws particles::NumericalBlowUp, 
   * InputError (bad set-up, mismatched checkpoint) and 
   * OutputError.
   */
  PointStatus run_point(const PlaneShearParameters &prm,
                        const std::string &dir, const PointControl &control,
                        PlaneShearResult &result);

  /// Write the result of a finished point into DIR/result.json (with the
  /// parameters, their result_hash() and the revision); throws OutputError.
  void write_result(const PlaneShearParameters &prm, const std::string &dir,
                    const PlaneShearResult &result);

  /// The result of a finished point in @p dir if it was computed with
  /// parameters of the same result_hash(); false otherwise.
  bool read_result(const PlaneShearParameters &prm, const std::string &dir,
                   PlaneShearResult &result);
} // namespace shearzone::calibration
