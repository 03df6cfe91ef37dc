#pragma once
/**
 * @file campaign.h
 * `shearzone calibrate FILE.prm`: a sweep of plane-shear points over
 * frictions and inertial numbers, run concurrently, resumable, with the
 * mu(I) fits per friction and the table the continuum runs read
 * (calibration/README.md).
 */

#include <shearzone/calibration/fit.h>
#include <shearzone/calibration/plane_shear.h>
#include <shearzone/common/command.h>

#include <string>
#include <vector>

namespace shearzone::calibration
{
  /// Parameters of a campaign.
  struct CampaignParameters
  {
    /// output directory (kept across runs: it is the campaign's state)
    std::string directory = "output/calibration";
    /// microscopic frictions of the sweep
    std::vector<double> frictions{0., 0.1, 0.5};
    /// inertial numbers of the sweep
    std::vector<double> inertial_numbers{1e-2, 3e-2, 1e-1};
    /// further points (and finite-size and stiffness checks)
    std::vector<PlaneShearParameters> additional;
    /// points run at the same time
    unsigned int jobs = 1;
    /// OpenMP threads of each point
    unsigned int threads = 1;
    /// wall seconds between checkpoints of a point
    double checkpoint_seconds = 120.;
    /// wall seconds between progress lines of a point
    double progress_seconds = 30.;
    /// stop every point with a checkpoint after this many wall seconds
    /// (0: no limit)
    double time_limit = 0.;
    /// amplitude fits of the nonlocal model (run, material, A, A_err)
    /// pooled into the table's nonlocal_A columns; empty: none
    std::string nonlocal_amplitudes;
    /// the defaults of every point
    PlaneShearParameters point;

    /// Every point of the campaign, sweep first, in the order they are run
    /// (cheapest first, so that an interrupted campaign has whole
    /// frictions early).
    std::vector<PlaneShearParameters> points() const;
    /// True if @p p is a check (its N, kappa or engine differ from the
    /// defaults):
    /// reported in checks.csv, not used in the fits.
    bool is_check(const PlaneShearParameters &p) const;
  };

  /// Read a campaign parameter file (or text); throws InputError.
  CampaignParameters read_campaign(const std::string &file_or_text,
                                   bool is_text = false,
                                   std::string *complete = nullptr,
                                   const std::vector<std::string> &overrides = {});

  /// Fits of one friction.
  struct FrictionFits
  {
    double friction = 0.;
    /// the points of the sweep at this friction
    std::vector<FrictionPoint> points;
    /// mu(I) and power-law fits (if at least 3 points)
    bool fitted = false;
    LawFit mu_i, power;
  };

  /**
   * Write the campaign's tables from the finished points in its directory:
   * points.csv, checks.csv, fits.csv, mu_eff.csv, calibration.prm (the
   * continuum's materials) and the plots. Returns the fits.
   */
  std::vector<FrictionFits> write_report(const CampaignParameters &prm);

  /**
   * Run the campaign: every point not yet finished with the current
   * parameters, @p jobs at a time, continuing from checkpoints; then the
   * report. Returns 0 if every point finished, 3 if some failed, 5 if it
   * was interrupted (signal or time limit; run again to continue).
   */
  int run_campaign(const CampaignParameters &prm);

  /// The options of `shearzone calibrate FILE.prm`.
  struct CalibrateOptions
  {
    /// the campaign file and its `--set` overrides
    ParameterFileInput input;
    /// only write the report from the points finished so far
    bool report_only = false;
    /// the time limit (wall seconds) instead of the file's; < 0: the
    /// file's
    double time_limit = -1.;
  };

  /**
   * `shearzone calibrate FILE.prm [--report] [--time-limit S] [--set ...]`:
   * run the campaign's missing points, then the report. Returns an
   * ExitCode (interrupted: run the same command again to continue).
   */
  int calibrate_command(const CalibrateOptions &options);

  /**
   * `shearzone calibrate --evaluate TABLE --mu M --inertial-number I...`:
   * print, as CSV on stdout (a line naming the law on stderr), the
   * calibrated law of the table's material of
   * microscopic friction M at each I (0: the quasi-static mu_eff) with its
   * standard error and whether I lies outside the measured points.
   * Returns an ExitCode.
   */
  int evaluate_command(const std::string &table, double mu,
                       const std::vector<double> &inertial_numbers);

  /// Every parameter of `calibrate`, with its documentation and default.
  std::string parameter_documentation();
} // namespace shearzone::calibration
