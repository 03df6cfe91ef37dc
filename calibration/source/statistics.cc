#include <shearzone/calibration/statistics.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shearzone::calibration
{
  BlockAverage block_average(const std::vector<double> &x)
  {
    if (x.size() < 16)
      throw std::invalid_argument("block_average needs at least 16 samples, "
                                  "got " + std::to_string(x.size()));
    BlockAverage r;
    const double n0 = static_cast<double>(x.size());
    double mean = 0.;
    for (const double v : x)
      mean += v;
    mean /= n0;
    r.mean = mean;
    std::vector<double> y = x;
    std::size_t size = 1;
    double e0 = 0.;
    bool chosen = false;
    double largest = 0., largest_eoe = 0.;
    std::size_t largest_size = 1, largest_blocks = y.size();
    while (y.size() >= 8)
      {
        const double n = static_cast<double>(y.size());
        double var = 0.;
        for (const double v : y)
          var += (v - mean) * (v - mean);
        var /= n;
        const double e = std::sqrt(var / (n - 1.));
        const double eoe = e / std::sqrt(2. * (n - 1.));
        r.level_errors.push_back(e);
        if (size == 1)
          e0 = e;
        if (e >= largest)
          {
            largest = e;
            largest_eoe = eoe;
            largest_size = size;
            largest_blocks = y.size();
          }
        const double ratio = e0 > 0. ? e / e0 : 1.;
        if (!chosen &&
            std::pow(static_cast<double>(size), 3) > 2. * n0 * std::pow(ratio, 4))
          {
            chosen = true;
            r.error = e;
            r.error_of_error = eoe;
            r.block_size = size;
            r.n_blocks = y.size();
            r.correlation_factor = ratio * ratio;
          }
        // next level: means of pairs (a trailing odd sample is dropped)
        std::vector<double> z(y.size() / 2);
        for (std::size_t i = 0; i < z.size(); ++i)
          z[i] = 0.5 * (y[2 * i] + y[2 * i + 1]);
        y.swap(z);
        size *= 2;
      }
    r.converged = chosen;
    if (!chosen)
      {
        r.error = largest;
        r.error_of_error = largest_eoe;
        r.block_size = largest_size;
        r.n_blocks = largest_blocks;
        r.correlation_factor = e0 > 0. ? (largest / e0) * (largest / e0) : 1.;
      }
    return r;
  }

  std::size_t mser_truncation(const std::vector<double> &x,
                              const std::size_t batch)
  {
    const std::size_t nb = x.size() / batch;
    if (nb < 4)
      return 0;
    std::vector<double> y(nb);
    for (std::size_t b = 0; b < nb; ++b)
      {
        double s = 0.;
        for (std::size_t k = 0; k < batch; ++k)
          s += x[b * batch + k];
        y[b] = s / batch;
      }
    // suffix sums give every truncation's mean and variance in one pass
    std::vector<double> s1(nb + 1, 0.), s2(nb + 1, 0.);
    for (std::size_t i = nb; i-- > 0;)
      {
        s1[i] = s1[i + 1] + y[i];
        s2[i] = s2[i + 1] + y[i] * y[i];
      }
    std::size_t best = 0;
    double best_value = HUGE_VAL;
    for (std::size_t d = 0; d <= nb / 2; ++d)
      {
        const double m = static_cast<double>(nb - d);
        const double ss = std::max(0., s2[d] - s1[d] * s1[d] / m);
        const double value = ss / (m * m);
        if (value < best_value)
          {
            best_value = value;
            best = d;
          }
      }
    return best * batch;
  }

  AutocorrelationAverage autocorrelation_average(const std::vector<double> &x,
                                                 const double c)
  {
    if (x.size() < 16)
      throw std::invalid_argument("autocorrelation_average needs at least 16 "
                                  "samples, got " + std::to_string(x.size()));
    const std::size_t n = x.size();
    AutocorrelationAverage r;
    for (const double v : x)
      r.mean += v;
    r.mean /= n;
    const auto autocovariance = [&](const std::size_t t) {
      double s = 0.;
      for (std::size_t i = 0; i + t < n; ++i)
        s += (x[i] - r.mean) * (x[i + t] - r.mean);
      return s / n;
    };
    const double c0 = autocovariance(0);
    if (!(c0 > 0.))
      {
        r.converged = true;
        return r;
      }
    double tau = 0.5;
    std::size_t w = 0;
    bool found = false;
    while (w < n / 2)
      {
        ++w;
        tau += autocovariance(w) / c0;
        if (static_cast<double>(w) >= c * tau)
          {
            found = true;
            break;
          }
      }
    r.tau = std::max(tau, 0.5);
    r.window = w;
    r.error = std::sqrt(2. * r.tau * c0 / n);
    r.converged = found && static_cast<double>(n) >= 50. * r.tau;
    return r;
  }

  Drift drift(const std::vector<double> &x)
  {
    const std::size_t h = x.size() / 2;
    Drift d;
    d.first = autocorrelation_average(std::vector<double>(x.begin(), x.begin() + h));
    d.second = autocorrelation_average(std::vector<double>(x.begin() + h, x.end()));
    const double e = std::hypot(d.first.error, d.second.error);
    d.z = e > 0. ? std::fabs(d.second.mean - d.first.mean) / e : 0.;
    return d;
  }
} // namespace shearzone::calibration
