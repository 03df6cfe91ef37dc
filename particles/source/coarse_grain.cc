#include <shearzone/particles/coarse_grain.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shearzone::particles
{
  namespace
  {
    /// Voigt order xx, yy, zz, yz, xz, xy: the index pairs (va[c], vb[c])
    constexpr int va[6] = {0, 1, 2, 1, 0, 0}, vb[6] = {0, 1, 2, 2, 2, 1};
  } // namespace

  bool Grid2::at(const double px, const double py, double &out) const
  {
    const double fx = (px - x0) / h, fy = (py - y0) / h;
    if (!(fx >= 0. && fy >= 0.) || nx < 2 || ny < 2)
      return false;
    const unsigned int i = std::min(static_cast<unsigned int>(fx), nx - 2);
    const unsigned int j = std::min(static_cast<unsigned int>(fy), ny - 2);
    if (fx > nx - 1 || fy > ny - 1)
      return false;
    const double a = fx - i, b = fy - j;
    const std::size_t k = static_cast<std::size_t>(j) * nx + i;
    if (!valid[k] || !valid[k + 1] || !valid[k + nx] || !valid[k + nx + 1])
      return false;
    out = (1. - a) * (1. - b) * value[k] + a * (1. - b) * value[k + 1] +
          (1. - a) * b * value[k + nx] + a * b * value[k + nx + 1];
    return true;
  }

  CoarseGrainer::CoarseGrainer(const double xmin, const double xmax,
                               const double ymin, const double ymax,
                               const double spacing, const double width,
                               const double length, const unsigned int axis)
    : width(width)
    , length(length)
    , axis(axis)
  {
    if (!(spacing > 0.) || !(width > 0.) || !(length > 0.) || !(xmax > xmin) ||
        !(ymax > ymin) || axis > 2)
      throw std::invalid_argument("CoarseGrainer: a grid spacing, kernel "
                                  "width and length > 0 and a non-empty "
                                  "rectangle are needed");
    grid.x0 = xmin;
    grid.y0 = ymin;
    grid.h = spacing;
    grid.nx = static_cast<unsigned int>(std::floor((xmax - xmin) / spacing)) + 1;
    grid.ny = static_cast<unsigned int>(std::floor((ymax - ymin) / spacing)) + 1;
    const std::size_t n = static_cast<std::size_t>(grid.nx) * grid.ny;
    mass_sum.assign(n, 0.);
    momentum_sum.assign(3 * n, 0.);
    volume_sum.assign(n, 0.);
    contact_sum.assign(6 * n, 0.);
    kinetic_sum.assign(6 * n, 0.);
  }

  void CoarseGrainer::add(const std::vector<Vec3> &x, const std::vector<Vec3> &v,
                          const std::vector<double> &mass,
                          const std::vector<double> &radius,
                          const std::vector<std::uint32_t> &group,
                          const std::vector<std::array<double, 6>> *stress)
  {
    if (stress && stress->size() != x.size())
      throw std::invalid_argument("CoarseGrainer::add: " +
                                  std::to_string(stress->size()) +
                                  " stresses for " + std::to_string(x.size()) +
                                  " spheres");
    // the Gaussian shifted to vanish at the cut: continuous, so that the
    // sums do not jump when a sphere crosses the cut-off circle
    const double cut = 3. * width;
    const double tail = std::exp(-4.5);
    const double norm =
      1. / (2. * M_PI * width * width * (1. - 5.5 * tail) * length);
    const double inv2w2 = 1. / (2. * width * width);
    const auto &g = grid;
    const std::size_t n = mass_sum.size();
    for (std::size_t p = 0; p < x.size(); ++p)
      {
        const bool free = group[p] == 0;
        if (!free && !stress)
          continue;
        const double px = x[p].x, py = x[p].y;
        const int i0 = std::max(0, static_cast<int>(std::ceil((px - cut - g.x0) / g.h)));
        const int i1 = std::min(static_cast<int>(g.nx) - 1,
                                static_cast<int>(std::floor((px + cut - g.x0) / g.h)));
        const int j0 = std::max(0, static_cast<int>(std::ceil((py - cut - g.y0) / g.h)));
        const int j1 = std::min(static_cast<int>(g.ny) - 1,
                                static_cast<int>(std::floor((py + cut - g.y0) / g.h)));
        const double vol = 4. / 3. * M_PI * radius[p] * radius[p] * radius[p];
        const Vec3 &vp = v[p];
        double kin[6];
        for (int c = 0; c < 6; ++c)
          kin[c] = mass[p] * vp[va[c]] * vp[vb[c]];
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i)
            {
              const double dx = g.x(i) - px, dy = g.y(j) - py;
              const double r2 = dx * dx + dy * dy;
              if (r2 > cut * cut)
                continue;
              const double w = norm * (std::exp(-r2 * inv2w2) - tail);
              const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
              if (stress)
                for (int c = 0; c < 6; ++c)
                  contact_sum[c * n + k] += w * (*stress)[p][c];
              if (!free)
                continue;
              mass_sum[k] += w * mass[p];
              for (int c = 0; c < 3; ++c)
                momentum_sum[c * n + k] += w * mass[p] * vp[c];
              volume_sum[k] += w * vol;
              for (int c = 0; c < 6; ++c)
                kinetic_sum[c * n + k] += w * kin[c];
            }
      }
    ++n_snapshots;
  }

  std::vector<double> CoarseGrainer::sums() const
  {
    std::vector<double> s = mass_sum;
    for (const auto *part : {&momentum_sum, &volume_sum, &contact_sum, &kinetic_sum})
      s.insert(s.end(), part->begin(), part->end());
    return s;
  }

  void CoarseGrainer::restore(const std::vector<double> &s,
                              const unsigned int snapshots)
  {
    const std::size_t n = mass_sum.size();
    if (s.size() != 17 * n)
      throw std::invalid_argument("CoarseGrainer::restore: " +
                                  std::to_string(s.size()) + " values for " +
                                  std::to_string(n) + " nodes (17 per node)");
    auto from = s.begin();
    for (auto *part : {&mass_sum, &momentum_sum, &volume_sum, &contact_sum,
                       &kinetic_sum})
      {
        std::copy(from, from + part->size(), part->begin());
        from += part->size();
      }
    n_snapshots = snapshots;
  }

  void CoarseGrainer::merge(const CoarseGrainer &other)
  {
    if (other.grid.nx != grid.nx || other.grid.ny != grid.ny ||
        other.grid.x0 != grid.x0 || other.grid.y0 != grid.y0 ||
        other.grid.h != grid.h || other.width != width ||
        other.length != length || other.axis != axis)
      throw std::invalid_argument("CoarseGrainer::merge: the grids differ");
    const std::vector<double> theirs = other.sums();
    std::vector<double> mine = sums();
    for (std::size_t k = 0; k < mine.size(); ++k)
      mine[k] += theirs[k];
    restore(mine, n_snapshots + other.n_snapshots);
  }

  Grid2 CoarseGrainer::volume_fraction() const
  {
    Grid2 f = grid;
    const std::size_t n = volume_sum.size();
    f.value.assign(n, 0.);
    f.valid.assign(n, 1);
    if (n_snapshots > 0)
      for (std::size_t k = 0; k < n; ++k)
        f.value[k] = volume_sum[k] / n_snapshots;
    return f;
  }

  Grid2 CoarseGrainer::velocity() const
  {
    Grid2 u = grid;
    const std::size_t n = mass_sum.size();
    u.value.assign(n, 0.);
    u.valid.assign(n, 0);
    const Grid2 phi = volume_fraction();
    double mean = 0.;
    std::size_t count = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (phi.value[k] > 0.)
        {
          mean += phi.value[k];
          ++count;
        }
    if (count == 0)
      return u;
    mean /= count;
    for (std::size_t k = 0; k < n; ++k)
      if (phi.value[k] > 0.1 * mean && mass_sum[k] > 0.)
        {
          u.value[k] = momentum_sum[axis * n + k] / mass_sum[k];
          u.valid[k] = 1;
        }
    return u;
  }

  Grid2 CoarseGrainer::stress(const unsigned int c) const
  {
    if (c > 5)
      throw std::invalid_argument("CoarseGrainer::stress: component " +
                                  std::to_string(c) + " (0 .. 5)");
    Grid2 s = velocity(); // its validity
    const std::size_t n = mass_sum.size();
    for (std::size_t k = 0; k < n; ++k)
      {
        if (!s.valid[k])
          {
            s.value[k] = 0.;
            continue;
          }
        // time sums: kinetic part sum m v v - rho u u with u = j / rho
        const double ja = momentum_sum[va[c] * n + k],
                     jb = momentum_sum[vb[c] * n + k];
        const double kinetic = kinetic_sum[c * n + k] - ja * jb / mass_sum[k];
        s.value[k] = (contact_sum[c * n + k] + kinetic) / n_snapshots;
      }
    return s;
  }

  std::array<Grid2, 2> gradient(const Grid2 &u)
  {
    std::array<Grid2, 2> g{u, u};
    for (auto &c : g)
      {
        std::fill(c.value.begin(), c.value.end(), 0.);
        std::fill(c.valid.begin(), c.valid.end(), 0);
      }
    const auto ok = [&](const int i, const int j) {
      return i >= 0 && j >= 0 && i < static_cast<int>(u.nx) &&
             j < static_cast<int>(u.ny) &&
             u.valid[static_cast<std::size_t>(j) * u.nx + i];
    };
    const auto val = [&](const int i, const int j) {
      return u.value[static_cast<std::size_t>(j) * u.nx + i];
    };
    // derivative along one direction: central where both neighbours are
    // valid, one-sided where one is, undefined where none is
    const auto derivative = [&](const int i, const int j, const int di,
                                const int dj, double &d) {
      const bool up = ok(i + di, j + dj), down = ok(i - di, j - dj);
      if (up && down)
        d = (val(i + di, j + dj) - val(i - di, j - dj)) / (2. * u.h);
      else if (up)
        d = (val(i + di, j + dj) - val(i, j)) / u.h;
      else if (down)
        d = (val(i, j) - val(i - di, j - dj)) / u.h;
      else
        return false;
      return true;
    };
    for (int j = 0; j < static_cast<int>(u.ny); ++j)
      for (int i = 0; i < static_cast<int>(u.nx); ++i)
        {
          if (!ok(i, j))
            continue;
          double gx, gy;
          if (derivative(i, j, 1, 0, gx) && derivative(i, j, 0, 1, gy))
            {
              const std::size_t k = static_cast<std::size_t>(j) * u.nx + i;
              g[0].value[k] = gx;
              g[1].value[k] = gy;
              g[0].valid[k] = g[1].valid[k] = 1;
            }
        }
    return g;
  }

  Grid2 shear_rate(const Grid2 &u)
  {
    const std::array<Grid2, 2> g = gradient(u);
    Grid2 r = g[0];
    for (std::size_t k = 0; k < r.value.size(); ++k)
      r.value[k] = r.valid[k] ? std::hypot(g[0].value[k], g[1].value[k]) : 0.;
    return r;
  }

  ZoneStress zone_stress(const CoarseGrainer &cg, const Grid2 &u)
  {
    std::array<Grid2, 6> s;
    for (unsigned int c = 0; c < 6; ++c)
      s[c] = cg.stress(c);
    const std::array<Grid2, 2> g = gradient(u);
    ZoneStress z{s[0], s[0], s[0], s[0]};
    for (Grid2 *f : {&z.pressure, &z.normal, &z.shear, &z.friction})
      {
        std::fill(f->value.begin(), f->value.end(), 0.);
        std::fill(f->valid.begin(), f->valid.end(), 0);
      }
    for (std::size_t k = 0; k < u.value.size(); ++k)
      {
        if (!s[0].valid[k])
          continue;
        z.pressure.value[k] = (s[0].value[k] + s[1].value[k] + s[2].value[k]) / 3.;
        z.pressure.valid[k] = 1;
        const double gn = g[0].valid[k] ? std::hypot(g[0].value[k], g[1].value[k]) : 0.;
        if (!(gn > 0.))
          continue;
        const double nx = g[0].value[k] / gn, ny = g[1].value[k] / gn;
        const double snn = nx * nx * s[0].value[k] + ny * ny * s[1].value[k] +
                           2. * nx * ny * s[5].value[k];
        const double snz = std::fabs(nx * s[4].value[k] + ny * s[3].value[k]);
        z.normal.value[k] = snn;
        z.shear.value[k] = snz;
        z.normal.valid[k] = z.shear.valid[k] = 1;
        if (snn > 0.)
          {
            z.friction.value[k] = snz / snn;
            z.friction.valid[k] = 1;
          }
      }
    return z;
  }

  geometry::ZoneOnInterface measure_zone(const Grid2 &u, const Grid2 &rate,
                                         const geometry::SplitCylinder &geom,
                                         const double wall_speed,
                                         const double ds)
  {
    std::vector<std::pair<double, double>> rates, values;
    const double half = geom.chord_half_length();
    for (double s = -half; s <= half; s += ds)
      {
        const geometry::Point2 p = geom.interface_point(s);
        double uu, rr;
        if (u.at(p[0], p[1], uu) && rate.at(p[0], p[1], rr))
          {
            values.emplace_back(s, uu);
            rates.emplace_back(s, rr);
          }
      }
    if (rates.empty())
      throw std::invalid_argument("measure_zone: the fields are not defined "
                                  "anywhere on the interface");
    return geometry::measure_zone_on_interface(geom, rates, values, wall_speed);
  }
} // namespace shearzone::particles
