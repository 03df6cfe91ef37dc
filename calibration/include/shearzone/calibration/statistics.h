#pragma once
/**
 * @file statistics.h
 * Statistics of correlated time series: the mean and its standard error
 * by blocking (Flyvbjerg and Petersen, J. Chem. Phys. 91, 461 (1989)) with
 * the automatic choice of the block size of Lee, Needs and Foulkes
 * (Phys. Rev. E 83, 066706 (2011)); the end of a start-up transient by the
 * MSER-5 rule (White, Simulation 69, 323 (1997)); the error from the
 * integrated autocorrelation time with Sokal's window; and the drift between
 * the two halves of a window. No deal.II dependency.
 */

#include <cstddef>
#include <vector>

namespace shearzone::calibration
{
  /// The mean of a correlated series and its standard error.
  struct BlockAverage
  {
    /// mean of the series
    double mean = 0.;
    /// standard error of the mean at the chosen block size
    double error = 0.;
    /// statistical uncertainty of @p error itself
    double error_of_error = 0.;
    /// chosen block size (samples per block, a power of two)
    std::size_t block_size = 1;
    /// number of blocks at that size
    std::size_t n_blocks = 0;
    /// true if a block size met the criterion B^3 > 2 n (e_B / e_1)^4 with
    /// at least 8 blocks; false means the series is too short for its
    /// correlation time and @p error is the largest estimate among the
    /// levels with at least 8 blocks (a lower bound, not reliable)
    bool converged = false;
    /// (e_B / e_1)^2: estimate of 2 tau + 1, tau the integrated
    /// autocorrelation time in samples
    double correlation_factor = 1.;
    /// standard error at each blocking level (block sizes 1, 2, 4, ...)
    std::vector<double> level_errors;
  };

  /**
   * Blocking analysis of @p x: at level k the series is the means of
   * blocks of 2^k samples, and the standard error of the mean estimated as
   * if they were independent, e_k = sqrt(var_k / (n_k - 1)), rises to a
   * plateau once blocks are longer than the correlation time. The chosen
   * level is the smallest with 2^(3k) > 2 n (e_k / e_0)^4 (Lee, Needs,
   * Foulkes). Throws std::invalid_argument for fewer than 16 samples.
   */
  BlockAverage block_average(const std::vector<double> &x);

  /// The mean of a correlated series from its integrated autocorrelation
  /// time.
  struct AutocorrelationAverage
  {
    /// mean of the series
    double mean = 0.;
    /// standard error of the mean, sqrt(2 tau_int var / n)
    double error = 0.;
    /// integrated autocorrelation time tau_int (samples)
    double tau = 0.5;
    /// summation window W (samples)
    std::size_t window = 0;
    /// true if a window W >= c tau_int(W) was found and n >= 50 tau_int
    bool converged = false;
  };

  /**
   * Standard error of the mean of @p x from the integrated autocorrelation
   * time tau_int(W) = 1/2 + sum_{t=1..W} rho(t) with Sokal's automatic
   * window, the smallest W >= @p c tau_int(W) (Madras and Sokal, J. Stat.
   * Phys. 50, 109 (1988)); error = sqrt(2 tau_int var / n). Throws
   * std::invalid_argument for fewer than 16 samples.
   */
  AutocorrelationAverage autocorrelation_average(const std::vector<double> &x,
                                                 double c = 5.);

  /**
   * Start of the stationary part of @p x by MSER-b: over batch means of
   * @p batch samples, the truncation d (in batches, at most half of them)
   * that minimises sum_{i >= d} (y_i - mean_d)^2 / (n - d)^2. Returns the
   * index of the first sample kept.
   */
  std::size_t mser_truncation(const std::vector<double> &x,
                              std::size_t batch = 5);

  /// Means of the two halves of a window and their difference in units of
  /// its standard error.
  struct Drift
  {
    /// averages of the first and second half
    AutocorrelationAverage first, second;
    /// |mean_2 - mean_1| / sqrt(e_1^2 + e_2^2)
    double z = 0.;
  };

  /// Drift of @p x between its two halves (each needs >= 16 samples).
  Drift drift(const std::vector<double> &x);
} // namespace shearzone::calibration
