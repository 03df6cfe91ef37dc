#pragma once
/**
 * @file campaign.h
 * A validation campaign (`shearzone validate CAMPAIGN.prm`): the systems,
 * the DEM split-cylinder runs they need, the calibration they draw on, the
 * continuum models compared with them and the verdicts' tolerances
 * (validation/README.md). Reading the file checks every entry before
 * anything runs.
 */

#include <shearzone/common/command.h>

#include <optional>
#include <utility>
#include <string>
#include <vector>

namespace shearzone::validation
{
  /// A pair of materials: microscopic frictions of material 1 (the side of
  /// the cut point A) and material 2.
  struct System
  {
    std::string name;
    double mu1 = 0., mu2 = 0.;
  };

  /// The DEM settings every run shares (the calibration's, by default).
  struct DemSettings
  {
    double min_radius = 5e-4;
    double radius_ratio = 1.3;
    double density = 2500.;
    double pressure = 100.;
    /// k_n / (p d) of the linear spring
    double stiffness = 1e4;
    double restitution = 0.5;
    unsigned int seed = 1;
    /// steps between samples of the coarse-grained fields
    unsigned int sample_interval = 200;
    /// kernel width and grid spacing of the coarse-graining (in d)
    double kernel_width = 1., grid_spacing = 0.5;
    /// steps between checkpoints
    unsigned int checkpoint_interval = 20000;
    /// OpenMP threads of each run
    unsigned int threads = 1;
    /// mean diameter d = r_min (1 + ratio)
    double diameter() const { return min_radius * (1. + radius_ratio); }
    /// inertial time d sqrt(rho / p)
    double inertial_time() const;
  };

  /// One DEM run of the campaign.
  struct RunSpec
  {
    System system;
    double alpha_deg = 0.;
    /// interface offset c / R
    double offset_over_R = 0.;
    /// R and L in r_min
    double radius = 40., length = 20.;
    /// target inertial number: wall speed V = 10 I sqrt(p / rho)
    double inertial_number = 0.03;
    /// wall displacement (in d) before averaging, averaged over, blocks
    double transient = 10., averaging = 40.;
    unsigned int blocks = 4;
    /// native (the project's engine) or lammps (LAMMPS on DEM/Threads
    /// processes, analysed by `shearzone dem`)
    std::string engine = "native";
    /// the friction of contacts between the materials (the DEM's
    /// `Contact/Friction mixing`): minimum, arithmetic mean, geometric
    /// mean or maximum
    std::string mixing = "minimum";
    /// the DEM's `Split cylinder/Wall roughness`: random or lattice
    std::string wall_roughness = "random";
    /// the DEM's `Split cylinder/Preparation`: first material or own
    /// materials
    std::string preparation = "first material";
    /// the run group (`Runs K`) that declared it first; group 1's runs are
    /// the reference set-up the report compares the others with
    unsigned int group = 1;

    /// SYSTEM_alphaA[_cC]_RR_LL_II[_TT_WW_BB][_mixM][_wallL][_prepOwn],
    /// the sampling part only where it differs from 10, 40, 4, the mixing
    /// where it is not the minimum (M: mean, geometric, max), the wall
    /// where it is not random, the preparation where it is not the first
    /// material
    std::string name() const;
    /// the compressed state it shares with the runs of the same system,
    /// size, mixing and wall: SYSTEM_RR_LL[_mixM][_wallL] (mu1, mu2 in the
    /// state's own check); with its own materials placed first, a run's
    /// compression depends on its interface too:
    /// SYSTEM_alphaA[_cC]_RR_LL[_mixM][_wallL]_prepOwn
    std::string compression_name() const;
    /// spheres for its radius at a volume fraction of about 0.6
    unsigned int spheres(const DemSettings &dem) const;
    /// V (m/s)
    double wall_speed(const DemSettings &dem) const;
  };

  /// The verdicts' tolerances.
  struct Tolerances
  {
    /// a difference passes within this many combined standard errors
    double sigmas = 3.;
    /// ... or, where the DEM value has no error, within this many percent
    double percent = 10.;
    /// the velocity profiles' RMS difference passes below this (in V)
    double velocity_rms = 0.1;
  };

  /// A campaign file, read and checked.
  struct Campaign
  {
    std::string name;
    /// the campaign's own directory: runs/, report/, campaign.prm
    std::string directory;
    /// the file it was read from and its complete text (every entry)
    std::string file, complete;
    unsigned int jobs = 1;
    std::vector<System> systems;
    std::vector<RunSpec> runs;
    DemSettings dem;
    /// calibrated table (mu_eff.csv) and the calibration campaign that can
    /// add points to it (empty: none)
    std::string table, calibration_campaign;
    /// continuum models compared: "quasi-static", "mu(I)", "nonlocal"
    std::vector<std::string> models;
    /// the nonlocal model's amplitudes A per microscopic friction (mu,
    /// A), and the amplitude of every other material (none if empty)
    std::vector<std::pair<double, double>> nonlocal_amplitudes;
    std::optional<double> nonlocal_default_amplitude;
    /// true ('calibrated'): every material's A is the calibration table's
    /// (its nonlocal_A column)
    bool nonlocal_amplitude_from_table = true;
    /// The amplitude of the material of microscopic friction @p mu, or
    /// none where it is the calibration table's; throws InputError naming
    /// the parameter where the campaign gives none.
    std::optional<double> nonlocal_amplitude(double mu) const;
    /// points per axis of the continuum's sampled grid
    unsigned int grid_points = 81;
    /// the stations: fractions of each centre-line segment from the
    /// interface
    std::vector<double> stations{0.25, 0.5, 0.75};
    Tolerances tolerances;

    /// runs/NAME, runs/NAME.prm, runs/NAME.checkpoint, runs/NAME.log
    std::string run_directory(const RunSpec &r) const;
    /// The parameter file of a DEM run: the calibration's contact law,
    /// compression to p by the wall's servo, then the wall halves at +-V/2.
    /// @p restart: continue from the run's checkpoint.
    std::string dem_parameter_file(const RunSpec &r, bool restart) const;
  };

  /**
   * Read a campaign file with its `--set` overrides; throws InputError
   * naming the entry for anything wrong (an unknown system, an angle out
   * of range, a run whose material has no calibration and no campaign to
   * compute it, a directory that holds another campaign) before anything
   * runs.
   */
  Campaign read_campaign(const ParameterFileInput &input);

  /// Every parameter of a campaign file, with its documentation.
  std::string parameter_documentation();
} // namespace shearzone::validation
