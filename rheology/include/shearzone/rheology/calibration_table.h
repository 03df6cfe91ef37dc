#pragma once
/**
 * @file calibration_table.h
 * The calibrated friction laws: the table mu_eff.csv that `shearzone
 * calibrate` writes and every consumer reads (the continuum's calibrated
 * materials, `shearzone calibrate --evaluate`, the validation's
 * predictions). One row per microscopic friction mu: both fitted laws
 * with their parameters, errors and covariances, and the form adopted
 * for that material.
 *
 * Reading is strict: every number must parse completely (a bad entry is
 * an InputError naming the file, the line and the column), every column
 * this reader knows must be present, except the covariances, which
 * tables written before they were recorded lack (their standard errors
 * at I > 0 are then unknown, NaN), and the nonlocal amplitude's columns
 * (nonlocal_A, nonlocal_A_err, nonlocal_A_runs), which are empty or
 * missing for a material whose A was not calibrated.
 */

#include <shearzone/rheology/mu_i.h>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace shearzone::rheology
{
  /// Covariance of a fit's parameters (c_0, c_1, theta), see LawForm.
  using Covariance = std::array<std::array<double, 3>, 3>;

  /// One row of the table: the calibrated laws of one material.
  struct CalibratedMaterial
  {
    /// microscopic friction mu of the DEM spheres
    double mu = 0.;
    /// the form adopted: its value at I = 0 is mu_eff
    LawForm form = LawForm::mu_i;
    /// the fitted mu(I) law (mu_s = c_0, mu_2 = c_0 + c_1, I_0 = theta)
    MuI mu_i;
    /// the fitted power law (mu_0 = c_0, a = c_1, b = theta)
    PowerLaw power;
    /// covariances of (c_0, c_1, theta) of each fit; NaN if unknown
    Covariance mu_i_covariance, power_covariance;
    /// standard errors of mu_s, mu_2, I_0 (I_0's is infinite when the
    /// data do not constrain it)
    double mu_s_error = 0., mu_2_error = 0., I_0_error = 0.;
    /// standard errors of mu_0, a, b
    double mu_0_error = 0., a_error = 0., b_error = 0.;
    /// sums of squared normalised residuals of each fit
    double chi2_mu_i = 0., chi2_power = 0.;
    /// measured points and the range of their inertial numbers
    int points = 0;
    double I_min = 0., I_max = 0.;
    /// amplitude A of the nonlocal granular fluidity model, fitted to the
    /// zone widths of the DEM runs named in nonlocal_amplitude_runs
    /// (';'-separated); NaN if not calibrated
    double nonlocal_amplitude = std::numeric_limits<double>::quiet_NaN();
    double nonlocal_amplitude_error = std::numeric_limits<double>::quiet_NaN();
    std::string nonlocal_amplitude_runs;

    /// true if the table holds a calibrated A for this material
    bool has_nonlocal_amplitude() const;

    /// The adopted law.
    FrictionLaw law() const;
    /// The quasi-static effective friction mu_eff = law().mu(0).
    double mu_eff() const;
    /// Its standard error.
    double mu_eff_error() const;
    /// The adopted law at inertial number @p I >= 0.
    double evaluate(double I) const;
    /**
     * Standard error of evaluate(@p I), propagated through the fit's
     * covariance (linearised); at I = 0 the error of mu_eff. NaN when the
     * table has no covariances; infinite for a mu(I) law whose I_0 is
     * unconstrained.
     */
    double standard_error(double I) const;
  };

  /// The table.
  struct CalibrationTable
  {
    /// the rows, by increasing mu
    std::vector<CalibratedMaterial> materials;
    /// the file it was read from (empty if built in memory)
    std::string file;
    /// true if the file had the covariance columns
    bool has_covariances = true;

    /// Read @p file; throws InputError naming file, line and column.
    static CalibrationTable read(const std::string &file);
    /// The table's CSV text (shearzone::CsvWriter's precision).
    std::string text() const;
    /// Write it to @p file atomically; throws OutputError.
    void write(const std::string &file) const;
    /**
     * The row of microscopic friction @p mu (to 1e-9 relative); throws
     * InputError listing the frictions the table has, naming @p who (the
     * parameter or option that asked) in the message.
     */
    const CalibratedMaterial &find(double mu, const std::string &who) const;
    /**
     * Pool the amplitude fits of @p file into the rows: a CSV with the
     * columns run, material ('mu = 0.5'), A and A_err, one line per fit
     * (results/nonlocal-calibration/fit.py writes it). Each material's A
     * is the inverse-variance weighted mean of its fits; its error the
     * weighted mean's, scaled by sqrt(chi^2 / (n - 1)) where the fits
     * scatter more than their errors say. Rows without fits keep NaN.
     * Throws InputError naming the file and line for a bad entry or a
     * material the table does not have.
     */
    void add_nonlocal_amplitudes(const std::string &file);
  };

  /**
   * The microscopic friction named by a `Calibrated material` entry:
   * "mu = 0.5" (spaces optional). Throws InputError naming @p section.
   */
  double parse_calibrated_name(const std::string &name,
                               const std::string &section);
} // namespace shearzone::rheology
