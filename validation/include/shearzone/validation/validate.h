#pragma once
/**
 * @file validate.h
 * `shearzone validate CAMPAIGN.prm [--plan] [--report] [--jobs N] [--set
 * ...]`: the runs a campaign needs (calibration points, DEM runs,
 * continuum solves), what exists, the cost of the rest; computing what is
 * missing, resumably; the report (validation/README.md).
 */

#include <shearzone/common/command.h>
#include <shearzone/validation/campaign.h>

#include <string>

namespace shearzone::validation
{
  /// The options of `shearzone validate`.
  struct ValidateOptions
  {
    /// the campaign file and its `--set` overrides
    ParameterFileInput input;
    /// print the runs, which exist and the cost of the rest; compute nothing
    bool plan = false;
    /// only regenerate the report from what exists
    bool report_only = false;
    /// runs at once instead of the file's Campaign/Jobs (0: the file's)
    unsigned int jobs = 0;
  };

  /**
   * The continuum parameter file of @p model ("quasi-static", "mu(I)" or
   * "nonlocal")
   * for the DEM run @p r with its summary.json @p summary: the calibrated
   * laws at the zone's inertial number (quasi-static), or at the run's
   * wall speed, pressure, grain size and density (mu(I); nonlocal with
   * the campaign's Nonlocal amplitude).
   */
  std::string model_parameter_file(const Campaign &c, const RunSpec &r,
                                   const std::string &summary_json,
                                   const std::string &model);

  /// Run the command; returns an ExitCode (interrupted: run it again).
  int validate_command(const ValidateOptions &options);
} // namespace shearzone::validation
