// The zone's width and velocity profiles (zone_width.h): the grid's
// interpolation, the stations of the centre line, the width of a known
// profile and its convergence with the grid spacing.
#include <gtest/gtest.h>
#include <shearzone/geometry/zone_width.h>

#include <cmath>
#include <functional>

using namespace shearzone::geometry;

namespace
{
  constexpr double deg = M_PI / 180.;

  /// f sampled on an n x n grid over [-1, 1]^2, every node valid.
  GridField sampled(const std::function<double(double, double)> &f,
                    const std::size_t n)
  {
    std::vector<double> x, y, v;
    std::vector<unsigned char> valid;
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i)
        {
          x.push_back(-1. + 2. * i / (n - 1.));
          y.push_back(-1. + 2. * j / (n - 1.));
          v.push_back(f(x.back(), y.back()));
          valid.push_back(1);
        }
    return GridField::from_nodes(x, y, v, valid);
  }

  /// The zone's velocity across a straight centre line through the origin
  /// at angle theta to the x axis: u = tanh(n / delta) / 2, n the distance
  /// along its upward normal.
  std::function<double(double, double)> zone(const double theta,
                                             const double delta)
  {
    return [=](const double x, const double y) {
      const double n = -std::sin(theta) * x + std::cos(theta) * y;
      return 0.5 * std::tanh(n / delta);
    };
  }
} // namespace

TEST(ZoneWidth, GridInterpolatesLinearFunctionsExactly)
{
  const auto g = sampled([](double x, double y) { return 2. * x - 3. * y + 1.; }, 11);
  for (const Point2 p : {Point2{{0.13, -0.71}}, Point2{{-0.999, 0.999}},
                         Point2{{1., 1.}}, Point2{{0., 0.}}})
    {
      const auto v = g.at(p);
      ASSERT_TRUE(v.has_value());
      EXPECT_NEAR(*v, 2. * p[0] - 3. * p[1] + 1., 1e-13);
    }
  EXPECT_FALSE(g.at({{1.01, 0.}}).has_value());
  EXPECT_FALSE(g.at({{0., -1.2}}).has_value());
}

TEST(ZoneWidth, InvalidNodeHidesItsCells)
{
  auto g = sampled([](double, double) { return 1.; }, 5);
  // node (2, 2) at the origin: the four cells around it are undefined
  g.valid[2 * 5 + 2] = 0;
  EXPECT_FALSE(g.at({{0.1, 0.1}}).has_value());
  EXPECT_FALSE(g.at({{-0.1, -0.1}}).has_value());
  EXPECT_TRUE(g.at({{0.6, 0.6}}).has_value());
}

TEST(ZoneWidth, IrregularNodesAreRefused)
{
  std::vector<double> x{0., 1., 0., 1.}, y{0., 0., 1., 1.}, v(4, 0.);
  std::vector<unsigned char> ok(4, 1);
  EXPECT_NO_THROW(GridField::from_nodes(x, y, v, ok));
  x[3] = 1.5;
  EXPECT_THROW(GridField::from_nodes(x, y, v, ok), std::invalid_argument);
  EXPECT_THROW(GridField::from_nodes({0., 1., 2.}, {0., 0., 1.}, {0., 0., 0.},
                                     {1, 1, 1}),
               std::invalid_argument);
}

TEST(ZoneWidth, StationsLieOnTheCentreLineWithUpwardNormals)
{
  const SplitCylinder g(1., 30. * deg, 0.1);
  const Point2 p = g.interface_point(0.2);
  const auto st = zone_stations(g, p, {0.25, 0.5, 0.75});
  ASSERT_EQ(st.size(), 6u);
  const double la = distance(p, g.point_a()), lb = distance(p, g.point_b());
  for (std::size_t k = 0; k < 6; ++k)
    {
      const Station &s = st[k];
      const Point2 end = s.material == 1 ? g.point_a() : g.point_b();
      const double f = k % 3 == 0 ? 0.25 : k % 3 == 1 ? 0.5 : 0.75;
      EXPECT_EQ(s.material, k < 3 ? 1u : 2u);
      EXPECT_NEAR(std::abs(s.s), f * (s.material == 1 ? la : lb), 1e-14);
      EXPECT_EQ(s.s < 0., s.material == 1);
      // on the segment from P to its cut point, at distance |s| from P
      EXPECT_NEAR(distance(s.point, p), std::abs(s.s), 1e-14);
      EXPECT_NEAR(distance(s.point, p) + distance(s.point, end),
                  distance(p, end), 1e-14);
      // the normal: unit, perpendicular to the segment, towards y > 0
      const double dx = end[0] - p[0], dy = end[1] - p[1];
      EXPECT_NEAR(std::hypot(s.normal[0], s.normal[1]), 1., 1e-14);
      EXPECT_NEAR(s.normal[0] * dx + s.normal[1] * dy, 0., 1e-14);
      EXPECT_GT(s.normal[1], 0.);
      EXPECT_EQ(g.material(s.point), s.material);
    }
  EXPECT_THROW(zone_stations(g, p, {0.}), std::invalid_argument);
  EXPECT_THROW(zone_stations(g, p, {1.}), std::invalid_argument);
  EXPECT_THROW(zone_stations(g, g.point_b(), {0.5}), std::invalid_argument);
}

// u = tanh(n / delta) / 2 crosses -1/4 and +1/4 at n = -+delta atanh(1/2):
// the width is 2 atanh(1/2) delta. Sampled on grids of spacing h, the
// bilinear interpolation's error falls as h^2: the fitted slope over six
// grids, h = 0.05 to 0.0016, lies in [1.8, 2.3].
TEST(ZoneWidth, WidthOfATanhProfileConvergesAtSecondOrder)
{
  const double theta = 20. * deg, delta = 0.08;
  const double exact = 2. * std::atanh(0.5) * delta;
  const SplitCylinder g(1., 30. * deg, 0.);
  std::vector<double> errors, spacings;
  for (const std::size_t n : {41u, 81u, 161u, 321u, 641u, 1281u})
    {
      const auto u = sampled(zone(theta, delta), n);
      // a station of the centre line's direction through the origin
      Station s;
      s.point = {{0.01, 0.01 * std::tan(theta)}};
      s.normal = {{-std::sin(theta), std::cos(theta)}};
      // profile samples much finer than the grid: the grid's error only
      const auto w = zone_width(sample_profile(u, s, 0.6, 0.1 / (n - 1.)));
      ASSERT_TRUE(w.has_value());
      errors.push_back(std::abs(*w - exact));
      spacings.push_back(2. / (n - 1.));
    }
  // the least-squares slope of log(error) against log(h): the error at a
  // given grid oscillates with where the crossing falls in its cell
  double sx = 0., sy = 0., sxx = 0., sxy = 0.;
  const double m = errors.size();
  for (std::size_t k = 0; k < errors.size(); ++k)
    {
      const double x = std::log(spacings[k]), y = std::log(errors[k]);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
  const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  EXPECT_GT(slope, 1.8);
  EXPECT_LT(slope, 2.3);
  EXPECT_LT(errors.back() / exact, 1e-3);
}

TEST(ZoneWidth, NoWidthWhereALevelIsNotReached)
{
  // the walls' velocities are never reached within the profile
  Profile p;
  for (int i = -10; i <= 10; ++i)
    {
      p.n.push_back(0.1 * i);
      p.u.push_back(0.01 * i);
    }
  EXPECT_FALSE(zone_width(p).has_value());
  // a level beyond an undefined sample
  Profile q = p;
  for (std::size_t i = 0; i < q.u.size(); ++i)
    q.u[i] = 0.05 * (static_cast<double>(i) - 10.);
  ASSERT_TRUE(zone_width(q).has_value());
  EXPECT_NEAR(*zone_width(q), 1.0, 1e-12);
  q.u[13] = std::nullopt;
  EXPECT_FALSE(zone_width(q).has_value());
  // no sign change at all
  Profile r = p;
  for (auto &u : r.u)
    u = 0.3;
  EXPECT_FALSE(zone_width(r).has_value());
}

// A noisy profile: the rising crossing nearest the station is used, and
// the result does not depend on a falling one elsewhere.
TEST(ZoneWidth, NearestRisingCrossing)
{
  Profile p;
  for (int i = -200; i <= 200; ++i)
    {
      const double n = 0.01 * i;
      p.n.push_back(n);
      // a zone at n = 0.3 of width 2 atanh(1/2) 0.2, and a dip below zero
      // far on the upper side that must not count
      double u = 0.5 * std::tanh((n - 0.3) / 0.2);
      if (n > 1.6)
        u = -0.1;
      p.u.push_back(u);
    }
  const auto w = zone_width(p);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(*w, 2. * std::atanh(0.5) * 0.2, 2e-4);
}
