#pragma once
/**
 * @file vec3.h
 * A small three-component vector with the arithmetic the DEM inner loops
 * need; everything is inline so that the compiler keeps it in registers.
 */

#include <cmath>

namespace shearzone::particles
{
  /// A vector of three doubles (position, velocity, force, ...).
  struct Vec3
  {
    /// components x, y, z
    double x = 0., y = 0., z = 0.;

    /// Component @p i (0, 1, 2).
    double &operator[](const int i) { return i == 0 ? x : (i == 1 ? y : z); }
    /// Component @p i (0, 1, 2).
    double operator[](const int i) const
    {
      return i == 0 ? x : (i == 1 ? y : z);
    }
    /// Add @p o.
    Vec3 &operator+=(const Vec3 &o)
    {
      x += o.x;
      y += o.y;
      z += o.z;
      return *this;
    }
    /// Subtract @p o.
    Vec3 &operator-=(const Vec3 &o)
    {
      x -= o.x;
      y -= o.y;
      z -= o.z;
      return *this;
    }
    /// Scale by @p s.
    Vec3 &operator*=(const double s)
    {
      x *= s;
      y *= s;
      z *= s;
      return *this;
    }
  };

  /// Sum.
  inline Vec3 operator+(const Vec3 &a, const Vec3 &b)
  {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
  }
  /// Difference.
  inline Vec3 operator-(const Vec3 &a, const Vec3 &b)
  {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
  }
  /// Negation.
  inline Vec3 operator-(const Vec3 &a)
  {
    return {-a.x, -a.y, -a.z};
  }
  /// Scaling.
  inline Vec3 operator*(const double s, const Vec3 &a)
  {
    return {s * a.x, s * a.y, s * a.z};
  }
  /// Dot product.
  inline double dot(const Vec3 &a, const Vec3 &b)
  {
    return a.x * b.x + a.y * b.y + a.z * b.z;
  }
  /// Cross product.
  inline Vec3 cross(const Vec3 &a, const Vec3 &b)
  {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z,
            a.x * b.y - a.y * b.x};
  }
  /// Euclidean norm.
  inline double norm(const Vec3 &a)
  {
    return std::sqrt(dot(a, a));
  }
} // namespace shearzone::particles
