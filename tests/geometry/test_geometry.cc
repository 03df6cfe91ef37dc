// Unit tests of the zone geometry and the exact zero-width reference.
#include <gtest/gtest.h>
#include <shearzone/geometry/split_cylinder.h>

#include <cmath>
#include <random>

using namespace shearzone::geometry;

namespace
{
  constexpr double deg = M_PI / 180.;

  /// Cheapest polyline A-P-Q-B over a grid of (s_P, s_Q) on the chord, with
  /// min(mu1, mu2) on the interface, and the straight segment if A and B
  /// share a material: an independent brute-force upper bound.
  double brute_force_cost(const SplitCylinder &g, double mu1, double mu2)
  {
    const double a = g.chord_half_length();
    const Point2 A = g.point_a(), B = g.point_b();
    const double muB = g.cut_points_in_same_material() ? mu1 : mu2;
    double best = g.cut_points_in_same_material() ? 2 * g.radius() * mu1 : 1e300;
    const int n = 800;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        {
          const double sp = -a + 2 * a * i / n, sq = -a + 2 * a * j / n;
          const Point2 P = g.interface_point(sp), Q = g.interface_point(sq);
          best = std::min(best, mu1 * distance(A, P) +
                                  std::min(mu1, mu2) * std::abs(sq - sp) +
                                  muB * distance(Q, B));
        }
    return best;
  }
} // namespace

TEST(Geometry, ConventionsOfPhysicsMd)
{
  const SplitCylinder g(2., 30 * deg, 0.3);
  EXPECT_NEAR(g.tangent()[0], 0.5, 1e-15);
  EXPECT_NEAR(g.normal()[1], -0.5, 1e-15);
  const Point2 p = g.interface_point(0.7);
  EXPECT_NEAR(g.signed_distance(p), 0., 1e-14);
  EXPECT_NEAR(g.interface_coordinate(p), 0.7, 1e-14);
  EXPECT_EQ(g.material(g.point_a()), 1u);
  EXPECT_EQ(g.material(g.point_b()), 2u);
  EXPECT_NEAR(g.chord_half_length(), std::sqrt(4 - 0.09), 1e-14);
}

TEST(Geometry, RejectsOutOfRange)
{
  EXPECT_THROW(SplitCylinder(0., 0.1, 0.), std::invalid_argument);
  EXPECT_THROW(SplitCylinder(1., 90 * deg, 0.), std::invalid_argument);
  EXPECT_THROW(SplitCylinder(1., -0.1, 0.), std::invalid_argument);
  EXPECT_THROW(SplitCylinder(1., 0.1, 1.), std::invalid_argument);
  EXPECT_THROW(exact_path(SplitCylinder(1., 0.1, 0.), 0., 0.3),
               std::invalid_argument);
}

TEST(ExactPath, AlphaZeroThroughAxisIsTheCutPlane)
{
  const SplitCylinder g(1., 0., 0.);
  const ExactPath p = exact_path(g, 0.1, 0.37);
  ASSERT_EQ(p.kind, ExactPath::Kind::crossing);
  EXPECT_NEAR((*p.refraction_point)[0], 0., 1e-12);
  EXPECT_NEAR((*p.refraction_point)[1], 0., 1e-12);
  EXPECT_NEAR(*p.phi1, 0., 1e-12);
  EXPECT_NEAR(*p.phi2, 0., 1e-12);
  EXPECT_NEAR(p.cost, 0.47, 1e-12);
}

TEST(ExactPath, EqualFrictionsGiveTheStraightCut)
{
  for (const double alpha : {0., 15., 45., 75.})
    for (const double c : {-0.4, 0., 0.3})
      {
        const SplitCylinder g(1., alpha * deg, c);
        if (g.cut_points_in_same_material())
          continue;
        const ExactPath p = exact_path(g, 0.3, 0.3);
        EXPECT_NEAR(p.cost, 0.6, 1e-12);
        EXPECT_NEAR((*p.refraction_point)[1], 0., 1e-10);
        EXPECT_NEAR(*p.phi1, alpha * deg, 1e-9);
        EXPECT_NEAR(*p.phi2, alpha * deg, 1e-9);
      }
}

TEST(ExactPath, DefaultSceneOfPhysicsMd)
{
  const SplitCylinder g(1., 30 * deg, 0.);
  const ExactPath p = exact_path(g, 0.1, 0.37);
  ASSERT_EQ(p.kind, ExactPath::Kind::crossing);
  EXPECT_NEAR(g.interface_coordinate(*p.refraction_point), 0.33464, 1e-5);
  EXPECT_NEAR(*p.phi1 / deg, 43.943, 1e-3);
  EXPECT_NEAR(*p.phi2 / deg, 10.810, 1e-3);
}

TEST(ExactPath, SnellsLawHoldsWhereverTheZoneCrosses)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> alpha(0.5, 80.), off(-0.8, 0.8),
    mu(0.05, 1.);
  int checked = 0;
  for (int k = 0; k < 400; ++k)
    {
      const SplitCylinder g(1.3, alpha(rng) * deg, 1.3 * off(rng));
      if (g.cut_points_in_same_material())
        continue;
      const double mu1 = mu(rng), mu2 = mu(rng);
      const ExactPath p = exact_path(g, mu1, mu2);
      ASSERT_EQ(p.kind, ExactPath::Kind::crossing);
      const double s = g.interface_coordinate(*p.refraction_point);
      if (std::abs(s) > g.chord_half_length() * (1 - 1e-9))
        continue; // clamped at the wall: Snell's law need not hold
      EXPECT_NEAR(std::sin(*p.phi1) / std::sin(*p.phi2), mu2 / mu1,
                  1e-8 * mu2 / mu1);
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

TEST(ExactPath, AlongTheInterfaceAtTheCriticalAngle)
{
  // alpha = 70 deg, c = 0.4 R: both cut points lie in material 1, and the
  // critical-angle points lie inside the chord.
  const SplitCylinder g(1., 70 * deg, 0.4);
  ASSERT_TRUE(g.cut_points_in_same_material());
  const double mu1 = 0.5, mu2 = 0.25;
  const ExactPath p = exact_path(g, mu1, mu2);
  ASSERT_EQ(p.kind, ExactPath::Kind::along_interface);
  // Closed form: distances d_A, d_B to the line, projections s_A, s_B.
  const double dA = std::abs(g.signed_distance(g.point_a()));
  const double dB = std::abs(g.signed_distance(g.point_b()));
  const double L = g.interface_coordinate(g.point_b()) -
                   g.interface_coordinate(g.point_a());
  const double cos_c = std::sqrt(1 - 0.25);
  const double tan_c = 0.5 / cos_c;
  const double expected = mu1 * (dA + dB) / cos_c + mu2 * (L - (dA + dB) * tan_c);
  EXPECT_NEAR(p.cost, expected, 1e-12);
  EXPECT_NEAR(std::sin(*p.phi1), 0.5, 1e-12);
  EXPECT_NEAR(std::sin(*p.phi2), 0.5, 1e-12);
  EXPECT_LT(p.cost, 2 * mu1);
  // With the frictions the other way round the straight cut wins.
  EXPECT_EQ(exact_path(g, 0.25, 0.5).kind, ExactPath::Kind::straight);
}

TEST(ExactPath, AlongTheInterfaceEndingAtTheWall)
{
  // alpha = 60 deg, c = 0.7 R: the critical-angle exit point lies beyond the
  // chord, so the path leaves the interface where it meets the wall.
  const SplitCylinder g(1., 60 * deg, 0.7);
  const ExactPath p = exact_path(g, 0.5, 0.1);
  ASSERT_EQ(p.kind, ExactPath::Kind::along_interface);
  EXPECT_NEAR(g.interface_coordinate(*p.exit_point), g.chord_half_length(),
              1e-12);
  EXPECT_NEAR(std::sin(*p.phi1), 0.2, 1e-12);
  const double brute = brute_force_cost(g, 0.5, 0.1);
  EXPECT_LE(p.cost, brute + 1e-12);
  EXPECT_GE(p.cost, brute - 1e-4);
}

TEST(ExactPath, NoPolylineIsCheaper)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> alpha(0., 85.), off(-0.9, 0.9),
    mu(0.05, 1.);
  for (int k = 0; k < 25; ++k)
    {
      const SplitCylinder g(1., alpha(rng) * deg, off(rng));
      const double mu1 = mu(rng), mu2 = mu(rng);
      const ExactPath p = exact_path(g, mu1, mu2);
      const double brute = brute_force_cost(g, mu1, mu2);
      // the exact minimum is below every grid polyline, and the grid
      // (spacing 2a/800) comes within its discretisation error
      EXPECT_LE(p.cost, brute + 1e-12);
      EXPECT_GE(p.cost, brute - 1e-4);
    }
}
