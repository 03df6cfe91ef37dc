// Coarse-graining of the split cylinder's cross-section: the
// kernel reproduces analytic velocity fields carried by synthetic
// particles, and the shared zone measurement returns imposed angles from a
// synthetic field.
#include <gtest/gtest.h>

#include <shearzone/particles/coarse_grain.h>

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>

using namespace shearzone::particles;
using shearzone::geometry::SplitCylinder;

namespace
{
  /// Spheres on a cubic lattice of spacing a over [-1, 1]^2 x [0, L), with
  /// axial velocity f(x, y).
  template <typename F>
  CoarseGrainer lattice(const double a, const double w, const F &f,
                        const std::array<double, 6> &sphere_stress = {})
  {
    const double L = 0.1;
    CoarseGrainer cg(-1., 1., -1., 1., 0.05, w, L);
    std::vector<Vec3> x, v;
    std::vector<double> m, r;
    std::vector<std::uint32_t> g;
    std::vector<std::array<double, 6>> s;
    const int n = static_cast<int>(std::lround(2. / a));
    const int nz = static_cast<int>(std::lround(L / a));
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          {
            const double px = -1. + (i + 0.5) * a, py = -1. + (j + 0.5) * a;
            x.push_back({px, py, (k + 0.5) * a});
            v.push_back({0., 0., f(px, py)});
            m.push_back(1.);
            r.push_back(0.4 * a);
            g.push_back(0);
            s.push_back(sphere_stress);
          }
    // a frozen sphere with another velocity must not enter
    x.push_back({0., 0., 0.});
    v.push_back({0., 0., 1e6});
    m.push_back(1e3);
    r.push_back(a);
    g.push_back(1);
    // (its stress, as that of a wall sphere, enters: here none)
    s.push_back({});
    cg.add(x, v, m, r, g, &s);
    return cg;
  }
} // namespace

// u = j / rho is the kernel average of f: for f = x^2 + y^2 + 3x it is
// f + <r^2> with the kernel's second moment <r^2> = 2 w^2 - 20.25 w^2
// e^-4.5 / (1 - 5.5 e^-4.5) = 1.76040 w^2 (coarse_grain.h); the volume
// fraction is the lattice's, 4/3 pi (0.4)^3. Checked 4 w away from the
// packing's edge, where the kernel is whole.
TEST(CoarseGrain, QuadraticFieldAndVolumeFraction)
{
  const double w = 0.1;
  const CoarseGrainer cg =
    lattice(0.02, w, [](double x, double y) { return x * x + y * y + 3. * x; });
  const Grid2 u = cg.velocity(), phi = cg.volume_fraction();
  const double tail = std::exp(-4.5);
  const double r2 = w * w * (2. - 20.25 * tail / (1. - 5.5 * tail));
  double worst = 0., worst_phi = 0.;
  int checked = 0;
  for (unsigned int j = 0; j < u.ny; ++j)
    for (unsigned int i = 0; i < u.nx; ++i)
      {
        const double x = u.x(i), y = u.y(j);
        if (std::fabs(x) > 1. - 4. * w || std::fabs(y) > 1. - 4. * w)
          continue;
        const std::size_t k = j * u.nx + i;
        ASSERT_TRUE(u.valid[k]);
        worst = std::max(worst, std::fabs(u.value[k] - (x * x + y * y + 3. * x + r2)));
        worst_phi = std::max(worst_phi,
                             std::fabs(phi.value[k] - 4. / 3. * M_PI * 0.064));
        ++checked;
      }
  EXPECT_GT(checked, 100);
  // the lattice sum of the cut kernel: 1e-3 of the kernel's second moment
  EXPECT_LT(worst, 1e-3 * r2);
  EXPECT_LT(worst_phi, 1e-3);
  // outside the packing no velocity is defined
  double out;
  EXPECT_FALSE(u.at(1.2, 0., out));
}

// The shear rate of a linear field is its gradient's norm (away from the
// packing's edge, where the kernel average is biased towards the inside).
TEST(CoarseGrain, ShearRateOfLinearField)
{
  const CoarseGrainer cg =
    lattice(0.02, 0.05, [](double x, double y) { return 3. * x + 2. * y; });
  const Grid2 rate = shear_rate(cg.velocity());
  int checked = 0;
  double worst = 0.;
  for (unsigned int j = 0; j < rate.ny; ++j)
    for (unsigned int i = 0; i < rate.nx; ++i)
      if (std::fabs(rate.x(i)) <= 0.8 && std::fabs(rate.y(j)) <= 0.8)
        {
          ASSERT_TRUE(rate.valid[j * rate.nx + i]);
          worst = std::max(worst, std::fabs(rate.value[j * rate.nx + i] -
                                            std::sqrt(13.)));
          ++checked;
        }
  EXPECT_GT(checked, 900);
  EXPECT_LT(worst, 1e-4 * std::sqrt(13.));
}

// Stress: spheres of unit mass on a lattice of spacing a (number density
// n = 1 / a^3) each carrying the contact stress s give the contact part
// n s; the axial velocity f = 3x + 2y adds the kinetic part
// n |grad f|^2 <r^2> / 2 to sigma_zz only (the kernel variance of f; the
// mean flow rho u u is removed). zone_stress() takes n = grad u / |grad u|
// = (3, 2) / sqrt(13): sigma_nn = (9 s_xx + 4 s_yy + 12 s_xy) n / 13 and
// sigma_nz = (3 s_xz + 2 s_yz) n / sqrt(13).
TEST(CoarseGrain, StressAndZoneFriction)
{
  const double a = 0.02, w = 0.1, n = 1. / (a * a * a);
  const std::array<double, 6> s{2e-6, 1e-6, 1.5e-6, 0.1e-6, 0.3e-6, 0.5e-6};
  const CoarseGrainer cg =
    lattice(a, w, [](double x, double y) { return 3. * x + 2. * y; }, s);
  const double tail = std::exp(-4.5);
  const double r2 = w * w * (2. - 20.25 * tail / (1. - 5.5 * tail));
  const Grid2 u = cg.velocity();
  const ZoneStress z = zone_stress(cg, u);
  const double kinetic_zz = n * 13. * r2 / 2.;
  const double snn = (9. * s[0] + 4. * s[1] + 12. * s[5]) * n / 13.;
  const double snz = (3. * s[4] + 2. * s[3]) * n / std::sqrt(13.);
  double worst[8] = {};
  int checked = 0;
  for (unsigned int j = 0; j < u.ny; ++j)
    for (unsigned int i = 0; i < u.nx; ++i)
      {
        if (std::fabs(u.x(i)) > 1. - 4. * w || std::fabs(u.y(j)) > 1. - 4. * w)
          continue;
        const std::size_t k = j * u.nx + i;
        for (unsigned int c = 0; c < 6; ++c)
          {
            const Grid2 sc = cg.stress(c);
            ASSERT_TRUE(sc.valid[k]);
            const double expected = n * s[c] + (c == 2 ? kinetic_zz : 0.);
            worst[c] = std::max(worst[c], std::fabs(sc.value[k] / expected - 1.));
          }
        ASSERT_TRUE(z.friction.valid[k]);
        worst[6] = std::max(worst[6], std::fabs(z.normal.value[k] / snn - 1.));
        worst[7] = std::max(worst[7], std::fabs(z.friction.value[k] / (snz / snn) - 1.));
        ++checked;
      }
  EXPECT_GT(checked, 100);
  // the lattice sum of the cut kernel, as for the velocity
  for (int c = 0; c < 8; ++c)
    EXPECT_LT(worst[c], 1e-3) << "component " << c;
  EXPECT_THROW(cg.stress(6), std::invalid_argument);
}

// Two grainers merged are one grainer that saw both sets of snapshots.
TEST(CoarseGrain, MergeIsTheAverageOverBoth)
{
  const auto field1 = [](double x, double y) { return x + y; };
  const auto field2 = [](double x, double y) { return 2. * x - y; };
  CoarseGrainer a = lattice(0.05, 0.1, field1, {1., 0., 0., 0., 2., 0.});
  const CoarseGrainer b = lattice(0.05, 0.1, field2, {3., 0., 0., 0., 1., 0.});
  a.merge(b);
  EXPECT_EQ(a.snapshots(), 2u);
  const Grid2 u = a.velocity(), sxz = a.stress(4);
  const double n = 1. / (0.05 * 0.05 * 0.05);
  for (const auto &[x, y] : {std::pair{0., 0.}, std::pair{0.3, -0.2}})
    {
      double uu, ss;
      ASSERT_TRUE(u.at(x, y, uu));
      ASSERT_TRUE(sxz.at(x, y, ss));
      EXPECT_NEAR(uu, 0.5 * (field1(x, y) + field2(x, y)), 1e-3);
      EXPECT_NEAR(ss / n, 1.5, 1e-3);
    }
  const CoarseGrainer other(-1., 1., -1., 1., 0.1, 0.1, 0.1);
  EXPECT_THROW(a.merge(other), std::invalid_argument);
}

// A synthetic zone of width delta around the exact refracted path:
// u = V/2 tanh(d / delta) and the shear rate V/(2 delta) sech^2(d / delta)
// with d the signed distance to the path. The measurement returns the
// exact angles (both definitions). The residual at grazing incidence comes
// from the synthetic field itself (the distance to the polyline is not
// smooth at the refraction point) and falls with the grid spacing.
TEST(ZoneMeasurement, SyntheticFieldGivesImposedAngles)
{
  for (const double alpha : {0., 30., 60.})
    {
      const SplitCylinder geom(1., alpha * M_PI / 180., 0.);
      const auto path = shearzone::geometry::exact_path(geom, 0.1, 0.37);
      ASSERT_TRUE(path.phi1 && path.phi2);
      Grid2 u;
      u.x0 = u.y0 = -1.;
      u.h = 0.0025;
      u.nx = u.ny = 801;
      u.value.assign(u.nx * u.ny, 0.);
      u.valid.assign(u.nx * u.ny, 0);
      Grid2 rate = u;
      const double V = 1., delta = 0.03;
      for (unsigned int j = 0; j < u.ny; ++j)
        for (unsigned int i = 0; i < u.nx; ++i)
          {
            const double x = u.x(i), y = u.y(j);
            if (x * x + y * y > 1.)
              continue;
            double d = 1e9;
            for (std::size_t q = 0; q + 1 < path.vertices.size(); ++q)
              {
                const auto a = path.vertices[q], b = path.vertices[q + 1];
                const double ex = b[0] - a[0], ey = b[1] - a[1];
                const double t = std::clamp(
                  ((x - a[0]) * ex + (y - a[1]) * ey) / (ex * ex + ey * ey), 0., 1.);
                d = std::min(d, std::hypot(x - a[0] - t * ex, y - a[1] - t * ey));
              }
            const std::size_t k = j * u.nx + i;
            u.value[k] = 0.5 * V * std::tanh((y > path.height(x) ? d : -d) / delta);
            u.valid[k] = 1;
            rate.value[k] = 0.5 * V / delta / std::pow(std::cosh(d / delta), 2);
            rate.valid[k] = 1;
          }
      const auto z = measure_zone(u, rate, geom, V, 0.5 * u.h);
      const double deg = 180. / M_PI, tol = alpha < 45. ? 0.05 : 0.3;
      EXPECT_NEAR(z.phi1 * deg, *path.phi1 * deg, tol) << alpha;
      EXPECT_NEAR(z.phi2 * deg, *path.phi2 * deg, tol) << alpha;
      ASSERT_TRUE(z.zero_crossing);
      EXPECT_NEAR(z.centre_phi1 * deg, *path.phi1 * deg, tol) << alpha;
      EXPECT_NEAR(z.centre_phi2 * deg, *path.phi2 * deg, tol) << alpha;
      // the shear rate from the velocity by differences gives the same
      // centre line (the same u) and a refraction point within the width
      const auto zd = measure_zone(u, shear_rate(u), geom, V, 0.5 * u.h);
      EXPECT_NEAR(zd.phi2 * deg, *path.phi2 * deg, alpha < 45. ? 0.3 : 1.) << alpha;
    }
}
