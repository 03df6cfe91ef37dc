#pragma once
/**
 * @file coarse_grain.h
 * Coarse-grained fields of the split cylinder's cross-section:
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
 *
 * Stress, compression positive: the contact part sum_i s_i phi(x - x_i) / L
 * with s_i the sphere's share of its contacts' sym(f (x) l)
 * (Engine::sphere_stresses(): each contact's half sits at each of its two
 * centres, the particle-centred form of the contact stress, which
 * integrates to the Love-Weber stress of the whole packing), wall spheres'
 * shares included; the kinetic part sum_i m_i v_i (x) v_i phi / L - rho u
 * (x) u, with u = j / rho, of the free spheres (time sums: it holds the
 * fluctuations about the time-averaged field).
 */

#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/geometry/zone_profile.h>
#include <shearzone/particles/vec3.h>

#include <array>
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
     * spheres, of which those with @p group 0 enter; and, if given, the
     * spheres' contact stresses @p stress (Engine::sphere_stresses(), N m,
     * Voigt order), of every sphere.
     */
    void add(const std::vector<Vec3> &x, const std::vector<Vec3> &v,
             const std::vector<double> &mass, const std::vector<double> &radius,
             const std::vector<std::uint32_t> &group,
             const std::vector<std::array<double, 6>> *stress = nullptr);

    /// Snapshots added.
    unsigned int snapshots() const { return n_snapshots; }
    /// The velocity u = j / rho (invalid outside the packing).
    Grid2 velocity() const;
    /// The volume fraction averaged over the snapshots.
    Grid2 volume_fraction() const;
    /// Stress component @p c (Voigt order xx, yy, zz, yz, xz, xy; Pa,
    /// compression positive), contact plus kinetic part, averaged over the
    /// snapshots; valid where the velocity is.
    Grid2 stress(unsigned int c) const;

    /// The sums of @p other added to these (the same grid): the average
    /// over both sets of snapshots. Throws std::invalid_argument if the
    /// grids differ.
    void merge(const CoarseGrainer &other);

    /// The accumulated sums (mass, momentum (3 components), volume,
    /// contact stress (6), kinetic stress (6) per node), for checkpoints.
    std::vector<double> sums() const;
    /// Restore sums() and the snapshot count; throws std::invalid_argument
    /// if the size does not match the grid.
    void restore(const std::vector<double> &sums, unsigned int snapshots);

  private:
    Grid2 grid;
    double width, length;
    unsigned int axis, n_snapshots = 0;
    /// per node; momentum and stresses component-major (3 n and 6 n)
    std::vector<double> mass_sum, momentum_sum, volume_sum, contact_sum,
      kinetic_sum;
  };

  /// The stress seen by the zone, from the coarse-grained fields.
  struct ZoneStress
  {
    /// pressure tr(sigma) / 3 (Pa)
    Grid2 pressure;
    /// normal stress on the zone's plane, n . sigma . n with n = grad u /
    /// |grad u| in the cross-section (Pa)
    Grid2 normal;
    /// shear stress on that plane along the flow, |sigma_nz| (Pa)
    Grid2 shear;
    /// local friction |sigma_nz| / sigma_nn: in the flowing zone the
    /// material's mu_eff at the local inertial number (the calibration's
    /// sigma_xy / sigma_yy in the zone's own frame)
    Grid2 friction;
  };

  /// The zone's stresses from @p cg's stress and the velocity @p u (its
  /// gradient gives n); valid where the stress and grad u are and
  /// |grad u| > 0 and sigma_nn > 0.
  ZoneStress zone_stress(const CoarseGrainer &cg, const Grid2 &u);

  /// |grad u| by central differences where both neighbours along each
  /// direction are valid (one-sided at the edge of the valid region).
  Grid2 shear_rate(const Grid2 &u);

  /// The gradient (d/dx, d/dy) of @p u, by the differences of shear_rate().
  std::array<Grid2, 2> gradient(const Grid2 &u);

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
