#pragma once
/**
 * @file cylinder.h
 * The split-cylinder scene of `shearzone dem`: a cylinder along
 * z, periodic in z, filled with spheres of two materials on either side of
 * a tilted plane, its wall of frozen spheres on a radial pressure servo and
 * moving in two halves along the axis; the coarse-grained axial velocity,
 * shear-rate and volume-fraction fields and the paper's angles, in time
 * blocks for error bars (particles/README.md, "Split cylinder").
 */

#include <shearzone/particles/coarse_grain.h>
#include <shearzone/particles/engine.h>
#include <shearzone/particles/parameters.h>
#include <shearzone/particles/scene.h>

#include <string>
#include <vector>

namespace shearzone::particles
{
  /// The mean of |x_i - axis| - radius_i over the wall spheres (group != 0):
  /// the wall's inner radius (m).
  double wall_radius(const Engine &engine, const CylinderFrame &frame);

  /**
   * One step of the radial servo about the axis of @p frame: sigma_rr =
   * sum_i f_i . e_r / (2 pi R L) over the wall spheres (group != 0) with R
   * the mean of their |x_i - axis| - radius_i (the wall's inner surface),
   * then every sphere's distance from the axis (wall and packing: an affine
   * radial strain) scaled by 1 + dt rate (sigma_rr - p) / p. The loop gain
   * per step is about dt rate kappa (kappa = k_n / (p d)), independent of
   * R; scaling the wall alone would give about dt rate kappa R / d, above
   * 2 (an oscillation from step to step) in a cylinder of R = 40 r_min at
   * the calibration's settings. Returns sigma_rr (Pa); sets @p radius to R
   * before the scaling.
   */
  double radial_servo(Engine &engine, const CylinderFrame &frame,
                      double length, double pressure, double rate,
                      double &radius);

  /// The angles of one averaging window.
  struct CylinderAngles
  {
    /// refraction point (largest shear rate on the interface): phi1, phi2
    /// (degrees)
    double phi1 = 0., phi2 = 0.;
    /// centre line (u = 0 on the interface): phi1, phi2 (degrees)
    double centre_phi1 = 0., centre_phi2 = 0.;
    /// false if the zone did not cross the interface in this window
    bool crosses = false;
    /// largest shear rate on the interface (1/s)
    double max_shear_rate = 0.;
    /// normal stress on the zone's plane at the refraction point (Pa; NaN
    /// where the stress is undefined there)
    double normal_stress = 0.;
    /// mean local friction |sigma_nz| / sigma_nn over the zone's nodes
    /// (shear rate at least half the interface's largest, 3 kernel widths
    /// or more from the wall) in material 1 and in material 2 (NaN if the
    /// zone has no such node there)
    double zone_friction1 = 0., zone_friction2 = 0.;
    /// mean local inertial number gamma_dot d / sqrt(sigma_nn / rho) over
    /// the same nodes (NaN likewise)
    double zone_inertial1 = 0., zone_inertial2 = 0.;
  };

  /**
   * Run a split-cylinder parameter set to its end and write the output
   * directory (parameters.prm = @p complete, summary.json, angles.csv,
   * fields.csv, timeseries.csv, snapshots). Throws InputError,
   * NumericalBlowUp, OutputError.
   */
  void run_split_cylinder(const DemParameters &prm, const std::string &complete);

  /**
   * `shearzone dem --import-lammps DIR`: the analysis of a split-cylinder
   * deck that LAMMPS ran (DIR = the deck's directory, OUTPUT/lammps of the
   * run that wrote it): its shearzone.prm with @p overrides, its series,
   * dumps and log into the outputs of a native run in Output/Directory,
   * which must not hold DIR. Throws InputError, NumericalFailure,
   * OutputError.
   */
  void import_lammps_cylinder(const std::string &deck_dir,
                              const std::vector<std::string> &overrides);
} // namespace shearzone::particles
