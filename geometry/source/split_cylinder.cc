#include <shearzone/geometry/split_cylinder.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shearzone::geometry
{
  namespace
  {
    double dot(const Point2 &a, const Point2 &b)
    {
      return a[0] * b[0] + a[1] * b[1];
    }

    Point2 minus(const Point2 &a, const Point2 &b)
    {
      return {{a[0] - b[0], a[1] - b[1]}};
    }

    /// Angle between the line through direction d and the normal n (|n| = 1).
    double angle_to_normal(const Point2 &d, const Point2 &n)
    {
      const double len = std::hypot(d[0], d[1]);
      if (len == 0.)
        return 0.;
      // atan2 of the tangential and normal components is accurate near 0
      // and pi/2, unlike acos.
      const double dn = std::abs(dot(d, n));
      const double dt = std::abs(d[0] * n[1] - d[1] * n[0]);
      return std::atan2(dt, dn);
    }
  } // namespace

  double distance(const Point2 &a, const Point2 &b)
  {
    return std::hypot(a[0] - b[0], a[1] - b[1]);
  }

  SplitCylinder::SplitCylinder(const double radius,
                               const double alpha_rad,
                               const double offset)
    : R(radius)
    , alpha_(alpha_rad)
    , c(offset)
    , t{std::sin(alpha_rad), std::cos(alpha_rad)}
    , n{std::cos(alpha_rad), -std::sin(alpha_rad)}
  {
    if (!(radius > 0.) || !std::isfinite(radius))
      throw std::invalid_argument("SplitCylinder: radius must be > 0");
    if (!(alpha_rad >= 0. && alpha_rad < M_PI / 2))
      throw std::invalid_argument(
        "SplitCylinder: interface angle must lie in [0, 90) degrees");
    if (!(std::abs(offset) < radius))
      throw std::invalid_argument(
        "SplitCylinder: |interface offset| must be < radius");
    const double da = signed_distance(point_a());
    const double db = signed_distance(point_b());
    // A on the interface: material 1 is then the side not holding B.
    side1 = (da < 0. || (da == 0. && db > 0.)) ? -1. : 1.;
  }

  Point2 SplitCylinder::interface_point(const double s) const
  {
    return {{c * n[0] + s * t[0], c * n[1] + s * t[1]}};
  }

  double SplitCylinder::interface_coordinate(const Point2 &x) const
  {
    return dot(x, t);
  }

  double SplitCylinder::signed_distance(const Point2 &x) const
  {
    return dot(x, n) - c;
  }

  double SplitCylinder::chord_half_length() const
  {
    return std::sqrt(R * R - c * c);
  }

  unsigned int SplitCylinder::material(const Point2 &x,
                                       const bool on_interface_is_1) const
  {
    const double d = signed_distance(x) * side1;
    const double tol = 1e-12 * R;
    if (std::abs(d) <= tol)
      return on_interface_is_1 ? 1 : 2;
    return d > 0. ? 1 : 2;
  }

  bool SplitCylinder::cut_points_in_same_material() const
  {
    return signed_distance(point_b()) * side1 > 0.;
  }

  std::array<double, 2> SplitCylinder::angles_from_point(const Point2 &p) const
  {
    return {{angle_to_normal(minus(point_a(), p), n),
             angle_to_normal(minus(point_b(), p), n)}};
  }

  std::string ExactPath::kind_name() const
  {
    switch (kind)
      {
        case Kind::straight:
          return "straight";
        case Kind::crossing:
          return "crossing";
        case Kind::along_interface:
          return "along_interface";
      }
    return "unknown";
  }

  double ExactPath::height(const double x) const
  {
    for (std::size_t i = 0; i + 1 < vertices.size(); ++i)
      {
        const Point2 &a = vertices[i], &b = vertices[i + 1];
        if (x <= b[0] || i + 2 == vertices.size())
          {
            if (b[0] <= a[0])
              return std::max(a[1], b[1]);
            const double t = std::clamp((x - a[0]) / (b[0] - a[0]), 0., 1.);
            return a[1] + t * (b[1] - a[1]);
          }
      }
    return 0.;
  }

  ExactPath exact_path(const SplitCylinder &g, const double mu1, const double mu2)
  {
    if (!(mu1 > 0.) || !(mu2 > 0.))
      throw std::invalid_argument(
        "exact_path: both effective frictions must be > 0");

    const Point2 A = g.point_a(), B = g.point_b();
    const double a = g.chord_half_length();
    ExactPath path;

    if (!g.cut_points_in_same_material())
      {
        // One crossing: minimise the strictly convex
        // f(s) = mu1 |A - P(s)| + mu2 |P(s) - B| over the chord by bisection
        // on its monotone derivative (function-value searches stall at
        // sqrt(machine epsilon) relative accuracy).
        const auto df = [&](const double s) {
          const Point2 P = g.interface_point(s);
          const Point2 pa = minus(P, A), pb = minus(P, B);
          const double la = std::hypot(pa[0], pa[1]);
          const double lb = std::hypot(pb[0], pb[1]);
          double d = 0.;
          // one-sided derivative at a kink (A or B on the line)
          d += (la > 0.) ? mu1 * dot(pa, g.tangent()) / la : -mu1;
          d += (lb > 0.) ? mu2 * dot(pb, g.tangent()) / lb : -mu2;
          return d;
        };
        double lo = -a, hi = a, s;
        if (df(lo) >= 0.)
          s = lo;
        else if (df(hi) <= 0.)
          s = hi;
        else
          {
            for (int it = 0; it < 200 && hi - lo > 0.; ++it)
              {
                const double mid = 0.5 * (lo + hi);
                if (mid <= lo || mid >= hi)
                  break;
                (df(mid) > 0. ? hi : lo) = mid;
              }
            s = 0.5 * (lo + hi);
          }
        const Point2 P = g.interface_point(s);
        path.kind = ExactPath::Kind::crossing;
        path.vertices = {A, P, B};
        path.refraction_point = P;
        const auto phi = g.angles_from_point(P);
        path.phi1 = phi[0];
        path.phi2 = phi[1];
        path.cost = mu1 * distance(A, P) + mu2 * distance(P, B);
        return path;
      }

    // Both cut points in material 1: the straight segment, or a path that
    // runs along the interface on the side of material 2 if that is cheaper.
    path.kind = ExactPath::Kind::straight;
    path.vertices = {A, B};
    path.cost = mu1 * distance(A, B);
    if (mu2 < mu1)
      {
        // With the order of P and Q fixed (s_A < s_B along t for alpha > 0),
        // the cost mu1|A-P| + mu2 (s_Q - s_P) + mu1|Q-B| separates; each
        // part is convex in one variable, minimised at the critical angle
        // sin(theta_c) = mu2/mu1 and clamped to the chord.
        const double tan_c = mu2 / std::sqrt(mu1 * mu1 - mu2 * mu2);
        const double dA = std::abs(g.signed_distance(A));
        const double dB = std::abs(g.signed_distance(B));
        const double sA = g.interface_coordinate(A);
        const double sB = g.interface_coordinate(B);
        const double sP = std::clamp(sA + dA * tan_c, -a, a);
        const double sQ = std::clamp(sB - dB * tan_c, -a, a);
        if (sP < sQ)
          {
            const Point2 P = g.interface_point(sP), Q = g.interface_point(sQ);
            const double cost = mu1 * distance(A, P) + mu2 * (sQ - sP) +
                                mu1 * distance(Q, B);
            if (cost < path.cost * (1. - 1e-13))
              {
                path.kind = ExactPath::Kind::along_interface;
                path.vertices = {A, P, Q, B};
                path.refraction_point = P;
                path.exit_point = Q;
                path.phi1 = g.angles_from_point(P)[0];
                path.phi2 = g.angles_from_point(Q)[1];
                path.cost = cost;
              }
          }
      }
    return path;
  }
} // namespace shearzone::geometry
