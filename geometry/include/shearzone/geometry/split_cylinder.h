#pragma once
/**
 * @file split_cylinder.h
 * Geometry of the split-cylinder cross-section, the paper's angle
 * measurement, and the exact zero-width reference (Fermat's principle).
 *
 * Conventions (shared/design/physics.md, section 1): disk centre at the
 * origin, radius R, cut points A = (-R, 0) and B = (R, 0). The interface is
 * the line c n + s t with t = (sin alpha, cos alpha) and
 * n = (cos alpha, -sin alpha); alpha is the angle between the normal of the
 * cut plane (the y axis) and the interface. Material 1 is the side holding A.
 * Angles phi are measured from the interface normal, as in optics.
 *
 * This header does not depend on deal.II, so that the particle code can share
 * the same definitions.
 */

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace shearzone::geometry
{
  /// A point of the cross-section plane.
  using Point2 = std::array<double, 2>;

  /**
   * The disk with its cut points and the straight material interface.
   */
  class SplitCylinder
  {
  public:
    /**
     * @param radius R (length, > 0)
     * @param alpha_rad interface angle alpha in radians, 0 <= alpha < pi/2
     * @param offset signed offset c of the interface from the axis (length),
     *        |c| < R
     * Throws std::invalid_argument if a value is out of range.
     */
    SplitCylinder(double radius, double alpha_rad, double offset);

    double radius() const { return R; }
    double alpha() const { return alpha_; }
    double offset() const { return c; }

    /// Interface direction t = (sin alpha, cos alpha).
    Point2 tangent() const { return t; }
    /// Interface normal n = (cos alpha, -sin alpha).
    Point2 normal() const { return n; }

    /// Cut point A = (-R, 0).
    Point2 point_a() const { return {{-R, 0.}}; }
    /// Cut point B = (R, 0).
    Point2 point_b() const { return {{R, 0.}}; }

    /// Point of the interface line at arc parameter s: c n + s t.
    Point2 interface_point(double s) const;
    /// Arc parameter s of the projection of x onto the interface line.
    double interface_coordinate(const Point2 &x) const;
    /// Signed distance of x from the interface line, positive on the side of n.
    double signed_distance(const Point2 &x) const;

    /// Half-length of the interface chord inside the disk, sqrt(R^2 - c^2).
    double chord_half_length() const;

    /**
     * Material (1 or 2) of a point; material 1 is the side holding A. Points
     * on the interface (|distance| <= tol) are reported as material 1 if
     * @p on_interface_is_1, else 2.
     */
    unsigned int material(const Point2 &x, bool on_interface_is_1 = true) const;

    /// Sign (+1 or -1) of signed_distance() on the side of material 1.
    double material1_side() const { return side1; }

    /// True if A and B lie in the same material (the zone need not cross).
    bool cut_points_in_same_material() const;

    /**
     * Angles (radians, in [0, pi/2]) between the interface normal and the
     * straight lines from @p p to A (phi1) and from @p p to B (phi2): the
     * paper's definition from a refraction point.
     */
    std::array<double, 2> angles_from_point(const Point2 &p) const;

  private:
    double R, alpha_, c;
    Point2 t, n;
    double side1;
  };

  /**
   * Exact zero-width shear zone: the path from A to B minimising the integral
   * of mu_eff ds (Fermat's principle), for two materials and a straight
   * interface at any accepted position.
   */
  struct ExactPath
  {
    /// Shape of the minimiser.
    enum class Kind
    {
      /// straight segment AB inside one material (no interface contact)
      straight,
      /// two straight segments meeting on the interface (Snell's law)
      crossing,
      /// A to P, along the interface on its lower-friction side from P to Q,
      /// Q to B (entered and left at the critical angle where unconstrained)
      along_interface
    };

    Kind kind;
    /// Vertices of the polyline: A, [P, [Q]], B.
    std::vector<Point2> vertices;
    /// Refraction point P (the crossing, or the entry onto the interface);
    /// empty for Kind::straight.
    std::optional<Point2> refraction_point;
    /// Exit point Q for Kind::along_interface.
    std::optional<Point2> exit_point;
    /// Angles (radians) of the segment at A and of the segment at B to the
    /// interface normal; empty for Kind::straight.
    std::optional<double> phi1, phi2;
    /// Minimal value of the integral of mu_eff ds (length units); the
    /// dissipation per unit axial length is pressure * wall speed * cost.
    double cost;

    /// "straight", "crossing" or "along_interface".
    std::string kind_name() const;

    /**
     * Height of the path above abscissa x in [-R, R]: the polyline is a
     * graph over x (its vertices have increasing x), so the exact
     * two-valued velocity is +V/2 above it and -V/2 below.
     */
    double height(double x) const;
  };

  /**
   * Compute the exact reference for frictions mu1 (material 1, holding A) and
   * mu2 (> 0 both). Accurate to about 1e-12 R in the point positions.
   */
  ExactPath exact_path(const SplitCylinder &geometry, double mu1, double mu2);

  /// Euclidean distance.
  double distance(const Point2 &a, const Point2 &b);
} // namespace shearzone::geometry
