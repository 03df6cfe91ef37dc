// Cross-check against LAMMPS (pair gran/hooke/history, fix nve/sphere): the
// same exported packing is run in both codes and the final positions,
// velocities, angular velocities and forces are compared sphere by sphere.
#include <shearzone/common/process.h>
#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/particles/contact_models.h>
#include <shearzone/particles/cylinder.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/lammps.h>
#include <shearzone/particles/parameters.h>
#include <shearzone/particles/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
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

// The split cylinder's deck against the native engine: two materials,
// wall spheres in two halves moving along the axis (fix move), the law of
// pair granular per type pair (particles/README.md, "LAMMPS as the
// engine").
namespace
{
  /// The tiny cylinder's spheres after a short native compression: a
  /// state with contacts, the materials by the side of the interface,
  /// random velocities and angular velocities, the wall halves at +-V/2;
  /// a fresh engine (no contact history: LAMMPS's data file carries none)
  /// with @p frictions, @p mixing and the tangential @p convention.
  Engine cylinder_state(const std::vector<double> &frictions,
                        const std::string &mixing, CylinderFrame &frame,
                        const TangentialConvention convention =
                          TangentialConvention::gran_hooke_history)
  {
    const std::string text =
      "subsection Particles\n set Number = 600\n set Seed = 4\nend\n"
      "subsection Contact\n set Normal stiffness = 115\n"
      " set Restitution coefficient = 0.5\n set Friction = 0, 0.5\nend\n"
      "subsection Box\n set Walls = split cylinder\nend\n"
      "subsection Pressure control\n set Pressure = 100\n"
      " set Servo rate = 80\nend\n"
      "subsection Split cylinder\n set Length = 3e-3\nend\n";
    const DemParameters prm = read_parameters(text, true);
    frame = cylinder_frame(prm);
    Engine e = make_set_up_engine(prm);
    double r = 0.;
    for (int k = 0; k < 4000; ++k)
      {
        e.step();
        radial_servo(e, frame, prm.cylinder.length, prm.pressure.pressure,
                     prm.pressure.servo_rate, r);
      }
    Particles q = e.particles();
    const shearzone::geometry::SplitCylinder geom(r, M_PI / 6., 0.);
    std::mt19937_64 rng(21);
    const auto u = [&]() { return (rng() >> 11) * 0x1.0p-53 - 0.5; };
    const double V = 0.05;
    for (std::size_t i = 0; i < q.size(); ++i)
      {
        q.material[i] =
          geom.material({{q.x[i].x - frame.cx, q.x[i].y - frame.cy}}) == 1 ? 0 : 1;
        if (q.group[i] == 0)
          {
            q.v[i] = {0.02 * u(), 0.02 * u(), 0.05 * u()};
            q.w[i] = {40. * u(), 40. * u(), 40. * u()};
          }
        else
          q.v[i] = {0., 0., q.group[i] == 1 ? 0.5 * V : -0.5 * V};
      }
    ContactParameters law = prm.contact.law;
    law.friction = frictions;
    law.mixing = mixing == "arithmetic mean" ? FrictionMixing::arithmetic_mean :
                                               FrictionMixing::minimum;
    law.tangential_convention = convention;
    std::vector<Wall> walls(2);
    walls[0].velocity = {0., 0., 0.5 * V};
    walls[1].velocity = {0., 0., -0.5 * V};
    return Engine(e.box(), q, ContactModel(law), e.parameters(), walls);
  }

  /// A dump row with torques: id, x, v, omega, f, torque.
  struct TorqueRow
  {
    Vec3 x, v, w, f, t;
  };

  std::map<std::uint64_t, TorqueRow> read_torque_dump(const std::string &file,
                                                      const std::uint64_t step)
  {
    DumpReader reader(file);
    DumpFrame f;
    std::map<std::uint64_t, TorqueRow> rows;
    while (reader.next(f))
      if (f.step == step)
        {
          const auto c = [&](const char *n, std::size_t r) {
            return f.column(n)[r];
          };
          for (std::size_t r = 0; r < f.size(); ++r)
            rows[static_cast<std::uint64_t>(c("id", r))] = {
              {c("x", r), c("y", r), c("z", r)},
              {c("vx", r), c("vy", r), c("vz", r)},
              {c("omegax", r), c("omegay", r), c("omegaz", r)},
              {c("fx", r), c("fy", r), c("fz", r)},
              {c("tqx", r), c("tqy", r), c("tqz", r)}};
        }
    return rows;
  }

  /// LAMMPS on the cylinder of @p e for @p steps (its state dumped at the
  /// start and the end), wall halves on fix move at their velocities; on
  /// @p processes processes.
  std::map<std::uint64_t, TorqueRow>
  lammps_cylinder(const Engine &e, const CylinderFrame &frame,
                  const std::uint64_t steps, const unsigned int processes,
                  std::map<std::uint64_t, TorqueRow> *first = nullptr)
  {
    const std::string lmp = SHEARZONE_LAMMPS;
    if (lmp.find("NOTFOUND") != std::string::npos)
      ADD_FAILURE() << "LAMMPS (`lmp`) was not found at configure time: "
                       "install it (Debian: lammps) and configure again";
    const std::string dir =
      (fs::temp_directory_path() /
       ("shearzone-lammps-cylinder-" + std::to_string(getpid())))
        .string();
    fs::create_directories(dir);
    const double length = e.box().length.z;
    const unsigned int n_types = 2;
    std::ofstream(dir + "/system.data")
      << cylinder_data_file(e, frame, length, n_types, 2500., true);
    std::ostringstream s;
    s << std::setprecision(17) << cylinder_setup_commands(e, n_types)
      << "fix up wall_up move linear NULL NULL " << e.walls()[0].velocity.z
      << "\nfix down wall_down move linear NULL NULL "
      << e.walls()[1].velocity.z << "\n"
      << "dump d all custom " << std::max<std::uint64_t>(steps, 1)
      << " dump.txt id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy "
         "tqz\n"
      << "dump_modify d sort id format float %.17g\n"
      << "run " << steps << "\n"
      << "print \"shearzone: finished\"\n";
    std::ofstream(dir + "/in.lammps") << s.str();
    const shearzone::ProcessResult r = shearzone::run_process(
      lammps_command_line(lmp, processes, "in.lammps", "log.lammps"),
      dir + "/screen.txt", lammps_process_options(dir));
    EXPECT_TRUE(r.ok()) << lmp << " in " << dir << ": exit " << r.exit_code;
    check_lammps_log(dir + "/log.lammps", "shearzone: finished");
    auto rows = read_torque_dump(dir + "/dump.txt", steps);
    if (first)
      *first = read_torque_dump(dir + "/dump.txt", 0);
    std::error_code ec;
    fs::remove_all(dir, ec);
    return rows;
  }

  /// The torques of @p e's state with LAMMPS's lever arm R - delta/2 (pair
  /// granular's dist_to_contact) instead of the native R, from the native
  /// law's pair forces (no history: the first force evaluation); and, in
  /// @p native, the same with the arm R, which is the engine's own torque.
  std::vector<Vec3> torques_with_lammps_arm(const Engine &e,
                                            std::vector<Vec3> &native)
  {
    const Particles &p = e.particles();
    const NeighbourList &list = e.neighbour_list();
    const ContactModel &m = e.model();
    const ContactCoefficients c = m.coefficients();
    std::vector<Vec3> t(p.size(), Vec3{}), tn(p.size(), Vec3{});
    with_contact_law(m.parameters().normal_law, m.parameters().damping,
                     !m.frictionless(), m.parameters().tangential_convention,
                     [&](auto law) {
      using Law = decltype(law);
      for (std::size_t i = 0; i < p.size(); ++i)
        for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
          {
            const std::uint32_t j = list.j[k];
            if (p.group[i] != 0 && p.group[j] != 0)
              continue;
            int ny;
            PairState s;
            s.del = e.box().separation(p.x[i], p.x[j], ny);
            const double rsq = dot(s.del, s.del);
            s.radi = p.radius[i];
            s.radj = p.radius[j];
            if (rsq >= (s.radi + s.radj) * (s.radi + s.radj))
              continue;
            s.vr = p.v[i] - p.v[j];
            s.wi = p.w[i];
            s.wj = p.w[j];
            s.meff = p.group[i] != 0 ? p.mass[j] :
                     p.group[j] != 0 ? p.mass[i] :
                                       p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
            s.mu = m.friction(p.material[i], p.material[j]);
            Vec3 shear{0., 0., 0.}, f, tor;
            Law::force(c, s, rsq, e.parameters().time_step, 0., shear, f, tor);
            const double overlap = s.radi + s.radj - std::sqrt(rsq);
            t[i] -= (s.radi - 0.5 * overlap) * tor;
            t[j] -= (s.radj - 0.5 * overlap) * tor;
            tn[i] -= s.radi * tor;
            tn[j] -= s.radj * tor;
          }
    });
    native = tn;
    return t;
  }

  double largest(const std::vector<Vec3> &v)
  {
    double m = 0.;
    for (const Vec3 &x : v)
      m = std::max(m, norm(x));
    return m;
  }
} // namespace

// The first force evaluation of an identical state: two materials (mu =
// 0.3, 0.5, arithmetic mean: three frictions), the restitution dashpot
// (pair granular's tsuji with its coefficient inverted), the wall halves
// moving: every sphere's force (the wall's included, which the servo sums)
// to round-off; every torque to round-off against the native law's pair
// forces with pair granular's lever arm R - delta/2, and off the native
// torque by the relative overlap (reported).
TEST(Lammps, SplitCylinderFirstForcesTwoMaterialsAndWalls)
{
  CylinderFrame frame;
  Engine e = cylinder_state({0.3, 0.5}, "arithmetic mean", frame);
  e.setup();
  std::map<std::uint64_t, TorqueRow> first;
  lammps_cylinder(e, frame, 0, 1, &first);
  const Particles &p = e.particles();
  ASSERT_EQ(first.size(), p.size());
  std::vector<Vec3> native_arm;
  const std::vector<Vec3> t_lammps_arm = torques_with_lammps_arm(e, native_arm);
  const double fscale = largest(p.f), tscale = largest(p.t);
  double df = 0., dt_arm = 0., dt_native = 0., dt_own = 0.;
  std::size_t contacts_1 = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    {
      const TorqueRow &r = first.at(p.id[i] + 1);
      df = std::max(df, norm(p.f[i] - r.f));
      dt_arm = std::max(dt_arm, norm(t_lammps_arm[i] - r.t));
      dt_native = std::max(dt_native, norm(p.t[i] - r.t));
      dt_own = std::max(dt_own, norm(p.t[i] - native_arm[i]));
      contacts_1 += p.material[i] == 1 && norm(p.t[i]) > 0.;
    }
  std::cout << p.size() << " spheres: |df|/f_max = " << df / fscale
            << ", torques |dt|/t_max = " << dt_arm / tscale
            << " with LAMMPS's lever arm, " << dt_native / tscale
            << " against the native torque\n";
  EXPECT_GT(contacts_1, 10u); // frictional contacts in both materials
  EXPECT_GT(fscale, 0.);
  EXPECT_GT(tscale, 0.);
  EXPECT_LT(dt_own / tscale, 1e-13); // the reconstruction is the engine's law
  EXPECT_LT(df / fscale, 1e-12);
  EXPECT_LT(dt_arm / tscale, 1e-12);
  // the lever arms differ by delta / 2: visible, and small
  EXPECT_GT(dt_native / tscale, 1e-8);
}

// 300 steps of an identical state, on 1 and 2 processes: every sphere's
// position, velocity, angular velocity, force and torque agree to
// round-off amplified by the dynamics (as the periodic cross-check)
// - without friction (no torque): the restitution dashpot, the heavy wall
//   spheres on fix move against the native frozen ones, the integration;
// - with friction (mu = 0, 0.5, minimum) and the native engine under pair
//   granular's tangential convention (history rotated at its length, force
//   at the contact point): the deck's law per type pair, the history and
//   the rotation as well.
// Under the native default convention (gran/hooke/history) the frictional
// trajectories part by the lever arm, delta/2R in every torque (printed;
// results/dem-lammps-split-cylinder/README.md).
TEST(Lammps, SplitCylinderStepsTwoMaterialsAndWalls)
{
  enum Case
  {
    frictionless,
    friction_native_convention,
    friction_granular_convention
  };
  for (const unsigned int procs : {1u, 2u})
    for (const Case c : {frictionless, friction_native_convention,
                         friction_granular_convention})
      {
        CylinderFrame frame;
        Engine e = cylinder_state(
          c == frictionless ? std::vector<double>{0., 0.} :
                              std::vector<double>{0., 0.5},
          "minimum", frame,
          c == friction_granular_convention ?
            TangentialConvention::pair_granular :
            TangentialConvention::gran_hooke_history);
        e.setup();
        const std::uint64_t steps = 300;
        const auto rows = lammps_cylinder(e, frame, steps, procs);
        e.run(steps);
        const Particles &p = e.particles();
        ASSERT_EQ(rows.size(), p.size());
        const double fscale = largest(p.f), vscale = largest(p.v),
                     wscale = largest(p.w), tscale = largest(p.t);
        double dx = 0., dv = 0., dw = 0., df = 0., dt = 0.;
        for (std::size_t i = 0; i < p.size(); ++i)
          {
            const TorqueRow &r = rows.at(p.id[i] + 1);
            Vec3 x = r.x;
            x.x += frame.cx;
            x.y += frame.cy;
            int ny;
            dx = std::max(dx, norm(e.box().separation(p.x[i], x, ny)));
            dv = std::max(dv, norm(p.v[i] - r.v));
            dw = std::max(dw, norm(p.w[i] - r.w));
            df = std::max(df, norm(p.f[i] - r.f));
            dt = std::max(dt, norm(p.t[i] - r.t));
          }
        const char *name[] = {"frictionless", "mu = 0, 0.5, gran/hooke/history",
                              "mu = 0, 0.5, pair granular"};
        std::cout << procs << " process(es), " << name[c] << ", " << steps
                  << " steps: |dx| = " << dx << " m, |dv|/v_max = " << dv / vscale
                  << ", |df|/f_max = " << df / fscale;
        if (c != frictionless)
          std::cout << ", |dw|/w_max = " << dw / wscale
                    << ", |dt|/t_max = " << dt / tscale;
        std::cout << "\n";
        if (c == friction_native_convention)
          {
            // the lever arm's difference is visible
            EXPECT_GT(df / fscale, 1e-6);
            continue;
          }
        EXPECT_LT(dx, 1e-14);
        EXPECT_LT(dv / vscale, 5e-11);
        EXPECT_LT(df / fscale, 5e-11);
        if (c == friction_granular_convention)
          {
            EXPECT_GT(tscale, 0.);
            EXPECT_LT(dw / wscale, 5e-11);
            EXPECT_LT(dt / tscale, 5e-11);
          }
      }
}
