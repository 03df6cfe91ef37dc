#include <shearzone/geometry/zone_width.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shearzone::geometry
{
  std::optional<double> GridField::at(const Point2 &x) const
  {
    if (nx < 2 || ny < 2)
      return std::nullopt;
    const double fx = (x[0] - x0) / dx, fy = (x[1] - y0) / dy;
    if (!(fx >= 0. && fy >= 0. && fx <= nx - 1. && fy <= ny - 1.))
      return std::nullopt;
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(fx), nx - 2),
                      j = std::min<std::size_t>(static_cast<std::size_t>(fy), ny - 2);
    const double a = fx - i, b = fy - j;
    const std::size_t k = j * nx + i;
    for (const std::size_t c : {k, k + 1, k + nx, k + nx + 1})
      if (!valid[c])
        return std::nullopt;
    return (1. - a) * (1. - b) * value[k] + a * (1. - b) * value[k + 1] +
           (1. - a) * b * value[k + nx] + a * b * value[k + nx + 1];
  }

  GridField GridField::from_nodes(const std::vector<double> &x,
                                  const std::vector<double> &y,
                                  const std::vector<double> &value,
                                  const std::vector<unsigned char> &valid)
  {
    const std::size_t n = x.size();
    if (n < 4 || y.size() != n || value.size() != n || valid.size() != n)
      throw std::invalid_argument("a grid needs at least 4 nodes, with x, y, "
                                  "value and valid of the same length");
    GridField g;
    g.x0 = x[0];
    g.y0 = y[0];
    while (g.nx < n && y[g.nx] == y[0])
      ++g.nx;
    if (g.nx < 2 || n % g.nx != 0)
      throw std::invalid_argument("the nodes are not rows of a regular grid");
    g.ny = n / g.nx;
    g.dx = (x[g.nx - 1] - x[0]) / (g.nx - 1.);
    g.dy = g.ny > 1 ? (y[n - 1] - y[0]) / (g.ny - 1.) : 1.;
    // coordinates as printed (6 significant digits in older tables)
    const double tol = 1e-3 * std::max(std::abs(g.dx), std::abs(g.dy));
    for (std::size_t j = 0; j < g.ny; ++j)
      for (std::size_t i = 0; i < g.nx; ++i)
        {
          const std::size_t k = j * g.nx + i;
          if (std::abs(x[k] - (g.x0 + i * g.dx)) > tol ||
              std::abs(y[k] - (g.y0 + j * g.dy)) > tol)
            throw std::invalid_argument(
              "node " + std::to_string(k) +
              " is off the regular grid of the first row and column");
        }
    if (!(g.dx > 0.) || !(g.dy > 0.))
      throw std::invalid_argument("the grid's coordinates must increase");
    g.value = value;
    g.valid = valid;
    return g;
  }

  std::vector<Station> zone_stations(const SplitCylinder &geometry,
                                     const Point2 &crossing,
                                     const std::vector<double> &fractions)
  {
    std::vector<Station> out;
    for (const unsigned int m : {1u, 2u})
      {
        const Point2 end = m == 1 ? geometry.point_a() : geometry.point_b();
        const double length = distance(crossing, end);
        if (!(length > 1e-12 * geometry.radius()))
          throw std::invalid_argument("the centre line's crossing lies at a "
                                      "cut point");
        // direction of the segment from A towards B, so that its left
        // normal points to y > 0
        const double sign = m == 1 ? -1. : 1.;
        const Point2 e{{sign * (end[0] - crossing[0]) / length,
                        sign * (end[1] - crossing[1]) / length}};
        for (const double f : fractions)
          {
            if (!(f > 0. && f < 1.))
              throw std::invalid_argument("a station's fraction must lie in "
                                          "(0, 1), not " + std::to_string(f));
            Station s;
            s.material = m;
            s.s = sign * f * length;
            s.point = {{crossing[0] + s.s * e[0], crossing[1] + s.s * e[1]}};
            s.normal = {{-e[1], e[0]}};
            out.push_back(s);
          }
      }
    return out;
  }

  Profile sample_profile(const GridField &u, const Station &station,
                         const double half_length, const double step)
  {
    if (!(step > 0.) || !(half_length > 0.))
      throw std::invalid_argument("a profile needs a positive length and step");
    Profile p;
    const long k = static_cast<long>(std::floor(half_length / step + 1e-9));
    for (long i = -k; i <= k; ++i)
      {
        const double n = i * step;
        p.n.push_back(n);
        p.u.push_back(u.at({{station.point[0] + n * station.normal[0],
                             station.point[1] + n * station.normal[1]}}));
      }
    return p;
  }

  std::optional<double> zone_width(const Profile &p, const double level)
  {
    const std::size_t n = p.n.size();
    // the rising sign change (u increases towards the upper wall, +n)
    // nearest n = 0 between consecutive defined samples
    std::optional<std::size_t> best;
    for (std::size_t i = 0; i + 1 < n; ++i)
      if (p.u[i] && p.u[i + 1] && *p.u[i] < 0. && *p.u[i + 1] >= 0.)
        if (!best || std::abs(p.n[i]) < std::abs(p.n[*best]))
          best = i;
    if (!best)
      return std::nullopt;
    const auto crossing = [&](std::size_t i, const long dir,
                              const double target) -> std::optional<double> {
      // from sample i outwards in direction dir until u passes target
      while (true)
        {
          const long j = static_cast<long>(i) + dir;
          if (j < 0 || j >= static_cast<long>(n) || !p.u[i] || !p.u[j])
            return std::nullopt;
          const double a = *p.u[i], b = *p.u[j];
          if ((dir > 0 && b >= target) || (dir < 0 && b <= target))
            {
              const double t = a == b ? 0. : (target - a) / (b - a);
              return p.n[i] + t * (p.n[j] - p.n[i]);
            }
          i = static_cast<std::size_t>(j);
        }
    };
    const auto up = crossing(*best, +1, level);
    const auto down = crossing(*best + 1, -1, -level);
    if (!up || !down)
      return std::nullopt;
    return *up - *down;
  }
} // namespace shearzone::geometry
