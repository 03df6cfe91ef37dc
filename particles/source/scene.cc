#include <shearzone/common/parameters.h>
#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/particles/scene.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <shearzone/particles/parameters.h>

namespace shearzone::particles
{

  std::vector<Vec3> random_placement(
    const Box &box, const Vec3 &lo, const Vec3 &hi,
    const std::vector<double> &radii, const std::uint64_t seed,
    const std::function<bool(const Vec3 &, double)> &inside)
  {
    std::mt19937_64 rng(seed);
    const auto uniform = [&rng]() { return (rng() >> 11) * 0x1.0p-53; };
    const double rmax = *std::max_element(radii.begin(), radii.end());
    const double cell = 2. * rmax;
    std::array<int, 3> n;
    for (int d = 0; d < 3; ++d)
      n[d] = std::max(1, static_cast<int>(box.length[d] / cell));
    std::vector<std::vector<std::uint32_t>> cells(
      static_cast<std::size_t>(n[0]) * n[1] * n[2]);
    const auto coord = [&](const double x, const int d) {
      const int c = static_cast<int>(std::floor(x / (box.length[d] / n[d])));
      return std::min(n[d] - 1, std::max(0, c));
    };
    std::vector<Vec3> x;
    x.reserve(radii.size());
    for (std::size_t i = 0; i < radii.size(); ++i)
      {
        const double r = radii[i];
        bool placed = false;
        for (int attempt = 0; attempt < 1000000 && !placed; ++attempt)
          {
            Vec3 c;
            for (int d = 0; d < 3; ++d)
              {
                // keep the sphere inside [lo, hi) along non-periodic edges
                const double a = box.periodic[d] ? lo[d] : lo[d] + r;
                const double b = box.periodic[d] ? hi[d] : hi[d] - r;
                c[d] = a + (b - a) * uniform();
              }
            if (inside && !inside(c, r))
              continue;
            const int cx = coord(c.x, 0), cy = coord(c.y, 1),
                      cz = coord(c.z, 2);
            bool free = true;
            for (int dz = -1; dz <= 1 && free; ++dz)
              for (int dy = -1; dy <= 1 && free; ++dy)
                for (int dx = -1; dx <= 1 && free; ++dx)
                  {
                    const int q[3] = {(cx + dx + n[0]) % n[0],
                                      (cy + dy + n[1]) % n[1],
                                      (cz + dz + n[2]) % n[2]};
                    for (const auto j :
                         cells[(q[2] * n[1] + q[1]) * n[0] + q[0]])
                      {
                        int ny;
                        const Vec3 d = box.separation(c, x[j], ny);
                        if (dot(d, d) < (r + radii[j]) * (r + radii[j]))
                          {
                            free = false;
                            break;
                          }
                      }
                  }
            if (free)
              {
                cells[(cz * n[1] + cy) * n[0] + cx].push_back(x.size());
                x.push_back(c);
                placed = true;
              }
          }
        if (!placed)
          throw InputError(
            "Random placement found no room for sphere " + std::to_string(i) +
            " of " + std::to_string(radii.size()) +
            ". Fix: lower 'Initial volume fraction' in subsection 'Box'.");
      }
    return x;
  }

  namespace
  {
    /// Solid volume of the free spheres (m^3).
    double solid_volume(const ParticleParameters &pp)
    {
      double solid = 0.;
      for (const double r :
           uniform_radii(pp.number, pp.min_radius, pp.radius_ratio, pp.seed))
        solid += 4. / 3. * M_PI * r * r * r;
      return solid;
    }
  } // namespace

  // free spheres at random inside radius R0 (from the initial volume
  // fraction), a wall of frozen spheres in rings around it with centres at
  // R0 + r_max + r_min/2 + jitter (+- r_min/2), group 1 for y > 0 and 2
  // for y < 0, at rest
  Engine make_split_cylinder_engine(const DemParameters &prm)
  {
    const auto &pp = prm.particles;
    const CylinderFrame fr = cylinder_frame(prm);
    const double rmax = pp.min_radius * pp.radius_ratio;
    const double L = prm.cylinder.length;
    Box box;
    box.periodic = {{false, false, true}};
    box.length = {2. * fr.cx, 2. * fr.cy, L};
    const std::vector<double> radii =
      uniform_radii(pp.number, pp.min_radius, pp.radius_ratio, pp.seed);
    const auto inside = [&](const Vec3 &c, const double r) {
      return std::hypot(c.x - fr.cx, c.y - fr.cy) < fr.radius - r;
    };
    const std::vector<Vec3> x =
      random_placement(box, {fr.cx - fr.radius, fr.cy - fr.radius, 0.},
                       {fr.cx + fr.radius, fr.cy + fr.radius, L}, radii,
                       pp.seed + 1, inside);
    // the materials: all 0 until the shear starts, or (Preparation = own
    // materials) by the side of the interface at the placement radius,
    // which the affine compression keeps
    const auto &cp = prm.cylinder;
    const bool own = cp.preparation == "own materials";
    const geometry::SplitCylinder geom(fr.radius, cp.interface_angle * M_PI / 180.,
                                       cp.interface_offset * fr.radius);
    const auto material_at = [&](const Vec3 &c) -> unsigned int {
      return own && geom.material({{c.x - fr.cx, c.y - fr.cy}}) == 2 ? 1 : 0;
    };
    Particles p;
    for (std::size_t i = 0; i < x.size(); ++i)
      p.add(x[i], radii[i], pp.density, material_at(x[i]), 0);
    // centres at R0 + r_max + r_min/2 +- r_min/2: no wall sphere reaches
    // inside R0, where the free spheres are
    const double rw = fr.radius + rmax + 0.5 * pp.min_radius;
    const int nz = std::max(1, static_cast<int>(L / (2. * rmax)));
    const int nt = std::max(8, static_cast<int>(2. * M_PI * rw / (2. * rmax)));
    const auto wr = uniform_radii(static_cast<std::size_t>(nz) * nt,
                                  pp.min_radius, pp.radius_ratio, pp.seed + 2);
    const bool lattice = cp.wall_roughness == "lattice";
    std::mt19937_64 rng(pp.seed + 3);
    std::size_t k = 0;
    for (int iz = 0; iz < nz; ++iz)
      for (int it = 0; it < nt; ++it)
        {
          // rings staggered by half a step, so that no sphere sits on y = 0
          const double th = 2. * M_PI * (it + 0.5 * (iz % 2) + 0.25) / nt;
          const double jitter =
            pp.min_radius * ((rng() >> 11) * 0x1.0p-53 - 0.5);
          // the lattice wall: equal spheres of r_max at centres R0 + r_max +
          // r_min/2, whose inner surface lies at R0 + r_min/2 all round
          const double r = lattice ? rw : rw + jitter;
          const double rad = lattice ? rmax : wr[k];
          ++k;
          const Vec3 c{fr.cx + r * std::cos(th), fr.cy + r * std::sin(th),
                       (iz + 0.5) * L / nz};
          p.add(c, rad, pp.density, material_at(c), c.y > fr.cy ? 1 : 2);
        }
    EngineParameters ep;
    ep.skin = prm.run.skin * pp.min_radius;
    ep.overlap_limit = prm.run.overlap_limit;
    const ContactModel model(prm.contact.law);
    ep.time_step = prm.run.time_step;
    const std::vector<Wall> walls(2);
    if (ep.time_step == 0.)
      {
        ep.time_step = 1.;
        const Engine probe(box, p, model, ep, walls);
        ep.time_step = probe.largest_stable_time_step() / 5.;
      }
    return Engine(box, p, model, ep, walls);
  }

  CylinderFrame cylinder_frame(const DemParameters &prm)
  {
    const auto &pp = prm.particles;
    const double rmax = pp.min_radius * pp.radius_ratio;
    CylinderFrame f;
    f.radius = std::sqrt(solid_volume(pp) / (prm.box.initial_volume_fraction *
                                             M_PI * prm.cylinder.length));
    // room for the wall layer and a margin of one sphere
    f.cx = f.cy = f.radius + 2. * rmax + pp.min_radius + 2. * rmax;
    return f;
  }

  Engine make_engine(const DemParameters &prm)
  {
    return scene_type(prm.box.walls).make_engine(prm);
  }

  Engine make_box_engine(const DemParameters &prm, const bool walls)
  {
    const auto &pp = prm.particles;
    const std::vector<double> radii =
      uniform_radii(pp.number, pp.min_radius, pp.radius_ratio, pp.seed);
    double solid = 0.;
    for (const double r : radii)
      solid += 4. / 3. * M_PI * r * r * r;
    const double rmax = pp.min_radius * pp.radius_ratio;
    const auto &a = prm.box.aspect;
    const double scale =
      std::cbrt(solid / prm.box.initial_volume_fraction / (a[0] * a[1] * a[2]));
    Box box;
    const Vec3 free_size{a[0] * scale, a[1] * scale, a[2] * scale};
    box.length = free_size;
    // a wall layer: spheres of radius <= r_max with centres at
    // r_max + r_min/2 +- r_min/2 from the box face, so below 2 r_max + r_min
    const double wall_thickness = 2. * rmax + pp.min_radius;
    if (walls)
      {
        box.periodic = {{true, false, true}};
        box.length.y += 2. * wall_thickness;
      }
    else
      {
        box.lees_edwards = prm.box.shear_rate != 0.;
        box.shear_rate = prm.box.shear_rate;
      }
    const Vec3 lo{0., walls ? wall_thickness : 0., 0.};
    const Vec3 hi{box.length.x, box.length.y - (walls ? wall_thickness : 0.),
                  box.length.z};
    const std::vector<Vec3> x =
      random_placement(box, lo, hi, radii, pp.seed + 1);
    Particles p;
    const double v_wall = 0.5 * prm.box.shear_rate * free_size.y;
    for (std::size_t i = 0; i < x.size(); ++i)
      {
        const unsigned int mat =
          pp.materials == "halves" && x[i].y >= 0.5 * box.length.y ? 1 : 0;
        // the initial velocity: the streaming profile of the shear
        Vec3 v;
        if (prm.box.shear_rate != 0.)
          v.x = prm.box.shear_rate * (x[i].y - 0.5 * box.length.y);
        p.add(x[i], radii[i], pp.density, mat, 0, v);
      }
    std::vector<Wall> wall;
    if (walls)
      {
        // square lattice of frozen spheres, radii from the same
        // distribution, centres jittered in y by up to +-r_min/2 (roughness)
        const int nx = std::max(1, static_cast<int>(box.length.x / (2. * rmax)));
        const int nz = std::max(1, static_cast<int>(box.length.z / (2. * rmax)));
        const auto wr = uniform_radii(2 * nx * nz, pp.min_radius,
                                      pp.radius_ratio, pp.seed + 2);
        std::mt19937_64 rng(pp.seed + 3);
        std::size_t k = 0;
        for (unsigned int g = 1; g <= 2; ++g)
          for (int iz = 0; iz < nz; ++iz)
            for (int ix = 0; ix < nx; ++ix)
              {
                const double jitter =
                  pp.min_radius * ((rng() >> 11) * 0x1.0p-53 - 0.5);
                const double c = rmax + 0.5 * pp.min_radius;
                const double y =
                  g == 1 ? c + jitter : box.length.y - c + jitter;
                const unsigned int mat =
                  pp.materials == "halves" && g == 2 ? 1 : 0;
                p.add({(ix + 0.5) * box.length.x / nx, y,
                       (iz + 0.5) * box.length.z / nz},
                      wr[k++], pp.density, mat, g);
              }
        Wall bottom, top;
        bottom.velocity = {-v_wall, 0., 0.};
        top.velocity = {v_wall, 0., 0.};
        if (prm.pressure.pressure > 0.)
          {
            top.servo = true;
            top.normal = {0., 1., 0.};
            top.area = box.length.x * box.length.z;
            top.target_stress = prm.pressure.pressure;
            top.servo_velocity = prm.pressure.servo_velocity;
          }
        wall = {bottom, top};
      }
    EngineParameters ep;
    ep.skin = prm.run.skin * pp.min_radius;
    ep.overlap_limit = prm.run.overlap_limit;
    const ContactModel model(prm.contact.law);
    ep.time_step = prm.run.time_step;
    if (ep.time_step == 0.)
      {
        ep.time_step = 1.;
        const Engine probe(box, p, model, ep, wall);
        // the stability limit is t_c/10; the default is t_c/50
        ep.time_step = probe.largest_stable_time_step() / 5.;
      }
    Engine engine(box, p, model, ep, wall);
    if (!walls && prm.pressure.pressure > 0.)
      {
        engine.box_servo().active = true;
        engine.box_servo().target_stress = prm.pressure.pressure;
        engine.box_servo().rate = prm.pressure.servo_rate;
      }
    return engine;
  }

  Engine make_set_up_engine(const DemParameters &prm)
  {
    Engine engine = make_engine(prm);
    try
      {
        engine.setup();
      }
    catch (const SetupError &e)
      {
        throw InputError(e.what());
      }
    return engine;
  }
} // namespace shearzone::particles
