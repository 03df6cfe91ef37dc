// Cross-check against LAMMPS (pair gran/hooke/history, fix nve/sphere): the
// same exported packing is run in both codes and the final positions,
// velocities, angular velocities and forces are compared sphere by sphere.
#include <shearzone/common/process.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace shearzone::particles;
namespace fs = std::filesystem;

namespace
{
  struct Row
  {
    Vec3 x, v, w, f;
  };

  /// The last snapshot of a LAMMPS custom dump (id x y z vx vy vz omegax
  /// omegay omegaz fx fy fz), by id.
  std::map<std::uint64_t, Row> read_dump(const std::string &file)
  {
    std::ifstream in(file);
    std::map<std::uint64_t, Row> rows;
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("ITEM: ATOMS", 0) == 0)
        {
          rows.clear();
          while (in.peek() != 'I' && std::getline(in, line))
            {
              std::istringstream s(line);
              std::uint64_t id;
              Row r;
              s >> id >> r.x.x >> r.x.y >> r.x.z >> r.v.x >> r.v.y >> r.v.z >>
                r.w.x >> r.w.y >> r.w.z >> r.f.x >> r.f.y >> r.f.z;
              if (s)
                rows[id] = r;
            }
        }
    return rows;
  }

  /// A frictional packing at volume fraction 0.58 with velocities, and no
  /// contact history (LAMMPS's data file carries none).
  Engine packing(const std::size_t n, const bool shear)
  {
    const double r = 1e-3, rho = 2500., kn = 2e5;
    const auto radii = uniform_radii(n, r, 1.3, 9);
    double solid = 0.;
    for (const double ri : radii)
      solid += 4. / 3. * M_PI * ri * ri * ri;
    Box box;
    const double L = std::cbrt(solid / 0.3);
    box.length = {L, L, L};
    const auto x = random_placement(box, {}, box.length, radii, 10);
    Particles p;
    std::mt19937_64 rng(11);
    for (std::size_t i = 0; i < n; ++i)
      p.add(x[i], radii[i], rho, 0, 0,
            {0.05 * ((rng() >> 11) * 0x1.0p-53 - 0.5), 0., 0.});
    ContactParameters cp;
    cp.normal_stiffness = kn;
    cp.damping = DampingMode::constant_rate;
    cp.normal_damping_rate = 2e4;
    cp.friction = {0.5};
    EngineParameters ep;
    ep.skin = 0.2 * r;
    ep.time_step = 1.;
    ep.time_step =
      Engine(box, p, ContactModel(cp), ep).largest_stable_time_step() / 5.;
    Engine prep(box, p, ContactModel(cp), ep);
    prep.setup();
    while (prep.measure().volume_fraction < 0.58)
      {
        prep.deform({1. - 2e-4, 1. - 2e-4, 1. - 2e-4});
        prep.step();
      }
    prep.run(200);
    Box b = prep.box();
    if (shear)
      {
        b.lees_edwards = true;
        b.shear_rate = 5.;
      }
    ep.overlap_limit = 0.2;
    // LAMMPS's fix deform sets the tilt at the end of a step
    ep.lammps_offset_lag = shear;
    return Engine(b, prep.particles(), ContactModel(cp), ep);
  }

  void compare(const bool shear, const std::uint64_t steps,
               const std::size_t n = 500, const bool check = true)
  {
    Engine e = packing(n, shear);
    e.setup();
    const std::string dir =
      (fs::temp_directory_path() /
       ("shearzone-lammps-" + std::to_string(getpid()) + (shear ? "-le" : "")))
        .string();
    const std::string lmp = SHEARZONE_LAMMPS;
    ASSERT_EQ(lmp.find("NOTFOUND"), std::string::npos)
      << "LAMMPS (`lmp`) was not found at configure time: install it "
         "(Debian: lammps) and configure again; this cross-check must run";
    write_lammps(e, dir, steps);
    shearzone::ProcessOptions in_dir;
    in_dir.working_directory = dir;
    const shearzone::ProcessResult r = shearzone::run_process(
      {lmp, "-in", "in.lammps", "-log", "log.lammps", "-screen", "none"},
      dir + "/screen.txt", in_dir);
    ASSERT_TRUE(r.ok()) << lmp << " in " << dir << ": exit " << r.exit_code;
    e.run(steps);
    const auto rows = read_dump(dir + "/dump.txt");
    std::error_code ec;
    fs::remove_all(dir, ec);
    const Particles &p = e.particles();
    ASSERT_EQ(rows.size(), p.size());
    double fscale = 0., vscale = 0., wscale = 0.;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        fscale = std::max(fscale, norm(p.f[i]));
        vscale = std::max(vscale, norm(p.v[i]));
        wscale = std::max(wscale, norm(p.w[i]));
      }
    double dx = 0., dv = 0., dw = 0., df = 0.;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const Row &r = rows.at(p.id[i] + 1);
        int ny;
        // positions: nearest image (LAMMPS wraps every build)
        Box b = e.box();
        const Vec3 d = b.separation(p.x[i], r.x, ny);
        Vec3 v = r.v;
        v.x += ny * b.shear_velocity();
        dx = std::max(dx, norm(d));
        dv = std::max(dv, norm(p.v[i] - v));
        dw = std::max(dw, norm(p.w[i] - r.w));
        df = std::max(df, norm(p.f[i] - r.f));
      }
    const Measurement m = e.measure();
    std::cout << (shear ? "Lees-Edwards" : "periodic") << " box, "
              << p.size() << " spheres, " << m.n_contacts << " contacts, "
              << steps << " steps: largest differences |dx| = " << dx
              << " m, |dv|/v_max = " << dv / vscale
              << ", |dw|/w_max = " << dw / wscale
              << ", |df|/f_max = " << df / fscale << "\n";
    if (!check)
      return;
    EXPECT_GT(m.n_contacts, p.size() / 2); // a contact network
    // the two codes sum the pair forces in different orders, so they
    // differ by round-off, amplified by the dynamics over the run (a few
    // 1e-12 relative; particles/README.md)
    EXPECT_LT(dx, 1e-14);
    EXPECT_LT(dv / vscale, 5e-11);
    EXPECT_LT(dw / wscale, 5e-11);
    EXPECT_LT(df / fscale, 5e-11);
  }
} // namespace

TEST(Lammps, PeriodicPackingTermByTerm)
{
  compare(false, 500);
}

TEST(Lammps, LeesEdwardsPackingTermByTerm)
{
  compare(true, 500);
}

// The longer comparison of results/dem-lammps-check (not in ctest):
// SHEARZONE_LAMMPS_N spheres, S/10, S/5, S/2 and S = SHEARZONE_LAMMPS_STEPS
// steps, periodic and Lees-Edwards boxes; prints the differences.
TEST(LammpsLong, DISABLED_Report)
{
  const char *n = std::getenv("SHEARZONE_LAMMPS_N");
  const char *s = std::getenv("SHEARZONE_LAMMPS_STEPS");
  const std::size_t spheres = n ? std::stoul(n) : 4000;
  const std::uint64_t steps = s ? std::stoull(s) : 5000;
  for (const std::uint64_t k : {steps / 10, steps / 5, steps / 2, steps})
    {
      compare(false, k, spheres, false);
      compare(true, k, spheres, false);
    }
}
