#include <shearzone/particles/balance.h>

#include <algorithm>
#include <cmath>

namespace shearzone::particles
{
  namespace
  {
    /// Boundaries of @p n items cut in proportion to @p shares.
    std::vector<std::size_t> cut(const std::size_t n,
                                 const std::vector<double> &shares)
    {
      double total = 0.;
      for (const double s : shares)
        total += s;
      std::vector<std::size_t> b(shares.size() + 1, 0);
      double sum = 0.;
      for (std::size_t t = 0; t + 1 < shares.size(); ++t)
        {
          sum += shares[t];
          const auto c = static_cast<std::size_t>(std::llround(n * sum / total));
          b[t + 1] = std::clamp(c, b[t], n);
        }
      b.back() = n;
      return b;
    }

    /// schedule(static)'s ranges: the first n % T threads one more.
    std::vector<std::size_t> equal(const std::size_t n, const int threads)
    {
      const std::size_t nt = threads, q = n / nt, r = n % nt;
      std::vector<std::size_t> b(nt + 1, 0);
      for (std::size_t t = 0; t < nt; ++t)
        b[t + 1] = b[t] + q + (t < r);
      return b;
    }
  } // namespace

  const std::vector<std::size_t> &ThreadBalance::bounds(const std::size_t n,
                                                        const int threads)
  {
    if (b.size() != static_cast<std::size_t>(threads) + 1 || b.back() != n ||
        fixed_changed)
      {
        b = fixed.size() == static_cast<std::size_t>(threads) ?
              cut(n, fixed) :
              equal(n, threads);
        busy.assign(threads, Busy());
        steps = 0;
        fixed_changed = false;
      }
    return b;
  }

  void ThreadBalance::end_step()
  {
    if (!fixed.empty() || b.size() <= 2 || ++steps < interval())
      return;
    std::vector<double> s(busy.size());
    bool measured = true;
    for (std::size_t t = 0; t < busy.size(); ++t)
      {
        s[t] = busy[t].seconds;
        measured = measured && s[t] > 0.;
        busy[t].seconds = 0.;
      }
    steps = 0;
    if (measured)
      b = moved(b, s);
  }

  void ThreadBalance::fix_shares(const std::vector<double> &shares)
  {
    fixed = shares;
    fixed_changed = true;
  }

  std::vector<std::size_t>
  ThreadBalance::moved(const std::vector<std::size_t> &old,
                       const std::vector<double> &busy_seconds)
  {
    const std::size_t nt = old.size() - 1, n = old.back();
    // too few spheres for shares to mean anything
    if (n < 4 * nt)
      return old;
    std::vector<double> speed(nt), share(nt);
    double total = 0.;
    for (std::size_t t = 0; t < nt; ++t)
      {
        speed[t] = (old[t + 1] - old[t]) / busy_seconds[t];
        total += speed[t];
      }
    const double least = min_share() * static_cast<double>(n) / nt;
    for (std::size_t t = 0; t < nt; ++t)
      {
        const double now = old[t + 1] - old[t], want = n * speed[t] / total;
        share[t] = std::max(least, 0.5 * (now + want));
      }
    return cut(n, share);
  }
} // namespace shearzone::particles
