#pragma once
/**
 * @file coarse_grain.h
 * Coarse-grained fields of the split cylinder's cross-section (issue 6):
 * the axial velocity averaged along the axis and over time with a Gaussian
 * kernel in the (x, y) plane, the volume fraction, the shear-rate field
 * |grad u| from them, and the paper's zone measurement applied to the
 * coarse-grained field (geometry/zone_profile.h, shared with the
 * continuum solver).
 *
 * Kernel (Goldhirsch 2010; Weinhart, Thornton, Luding, Bokhove 2012):
 * phi(r) = (exp(-r^2 / (2 w^2)) - e^-4.5) / (2 pi w^2 (1 - 5.5 e^-4.5))
 * for r < 3 w (a Gaussian shifted to vanish continuously at its cut,
 * normalised; second moment <r^2> = 1.76040 w^2) in the cross-section,
 * and uniform along the axis (the average over the axial length
 * L). Mass density rho(x) = sum_i m_i phi(x - x_i) / L, momentum density
 * j(x) = sum_i m_i v_i phi(x - x_i) / L, both summed over the snapshots;
 * the velocity is u = j / rho (the ratio of the time sums). Only free
 * spheres enter; at a wall the kernel reaches past the material, which
 * lowers rho and j alike, so that u stays the average velocity of the
 * grains near the point (the first-order consistent treatment of
 * Weinhart et al.); the volume fraction there is reported as it is
 * (it falls to zero across the wall over about 2 w). Grid nodes where
 * the time-averaged volume fraction is below 10 % of its mean are
 * invalid (outside the packing).
 */

#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/geometry/zone_profile.h>
#include <shearzone/particles/vec3.h>

#include <cstdint>
#include <vector>

namespace shearzone::particles
{
  /// A field on a uniform node grid of the cross-section.
  struct Grid2
  {
    /// position of node (0, 0) and the spacing
    double x0 = 0., y0 = 0., h = 1.;
    /// nodes along x and y
    unsigned int nx = 0, ny = 0;
    /// values, node (i, j) at index j nx + i
    std::vector<double> value;
    /// 1 where the value is defined
    std::vector<std::uint8_t> valid;

    /// Node position.
    double x(unsigned int i) const { return x0 + i * h; }
    double y(unsigned int j) const { return y0 + j * h; }
    /// Bilinear interpolation at (px, py); false if a corner is invalid or
    /// the point lies outside the grid.
    bool at(double px, double py, double &out) const;
  };

  /// Accumulates coarse-grained sums over snapshots.
  class CoarseGrainer
  {
  public:
    /**
     * Nodes every @p spacing over [xmin, xmax] x [ymin, ymax], kernel width
     * @p width, axial length @p length (the axial average), flow velocity
     * component @p axis (2: z).
     */
    CoarseGrainer(double xmin, double xmax, double ymin, double ymax,
                  double spacing, double width, double length,
                  unsigned int axis = 2);

    /**
     * Add one snapshot: positions, velocities, masses and radii of the
     * spheres, of which those with @p group 0 enter.
     */
    void add(const std::vector<Vec3> &x, const std::vector<Vec3> &v,
             const std::vector<double> &mass, const std::vector<double> &radius,
             const std::vector<std::uint32_t> &group);

    /// Snapshots added.
    unsigned int snapshots() const { return n_snapshots; }
    /// The velocity u = j / rho (invalid outside the packing).
    Grid2 velocity() const;
    /// The volume fraction averaged over the snapshots.
    Grid2 volume_fraction() const;

    /// The accumulated sums (mass, momentum, volume per node), for
    /// checkpoints.
    std::vector<double> sums() const;
    /// Restore sums() and the snapshot count; throws std::invalid_argument
    /// if the size does not match the grid.
    void restore(const std::vector<double> &sums, unsigned int snapshots);

  private:
    Grid2 grid;
    double width, length;
    unsigned int axis, n_snapshots = 0;
    std::vector<double> mass_sum, momentum_sum, volume_sum;
  };

  /// |grad u| by central differences where both neighbours along each
  /// direction are valid (one-sided at the edge of the valid region).
  Grid2 shear_rate(const Grid2 &u);

  /**
   * The paper's measurement on coarse-grained fields: @p u (velocity
   * relative to the mean of the walls') and @p rate (|grad u|) sampled
   * along the interface every @p ds where both are valid, then
   * geometry::measure_zone_on_interface with the walls' relative speed
   * @p wall_speed. Throws std::invalid_argument if no sample is valid.
   */
  geometry::ZoneOnInterface measure_zone(const Grid2 &u, const Grid2 &rate,
                                         const geometry::SplitCylinder &geom,
                                         double wall_speed, double ds);
} // namespace shearzone::particles
