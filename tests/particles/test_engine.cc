// Engine tests: Coulomb sliding, conservation laws, neighbour list against
// brute force, Lees-Edwards images, stress tensor by hand, checkpoint
// round trip and thread-count reproducibility.
#include <shearzone/particles/affinity.h>
#include <shearzone/particles/engine.h>

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <random>
#include <set>
#include <stdexcept>

using namespace shearzone::particles;

namespace
{
  const double rho = 2500.;

  /// n spheres with radii in [r, 1.3 r] placed at random without overlap
  /// in @p box, random velocities of scale @p v.
  Particles random_gas(const Box &box, const std::size_t n, const double r,
                       const double v, const std::uint64_t seed)
  {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0., 1.);
    const auto radii = uniform_radii(n, r, 1.3, seed + 1);
    Particles p;
    for (std::size_t i = 0; i < n; ++i)
      {
        for (int attempt = 0;; ++attempt)
          {
            if (attempt > 100000)
              throw std::runtime_error("random_gas: too dense");
            const Vec3 x{u(rng) * box.length.x, u(rng) * box.length.y,
                         u(rng) * box.length.z};
            bool free = true;
            for (std::size_t j = 0; j < p.size() && free; ++j)
              {
                int ny;
                const Vec3 d = box.separation(x, p.x[j], ny);
                free = norm(d) > radii[i] + p.radius[j];
              }
            if (free)
              {
                p.add(x, radii[i], rho, 0, 0,
                      {v * (u(rng) - 0.5), v * (u(rng) - 0.5),
                       v * (u(rng) - 0.5)});
                break;
              }
          }
      }
    return p;
  }

  Box periodic_box(const double L)
  {
    Box b;
    b.length = {L, L, L};
    return b;
  }

  double total_energy(const Engine &e)
  {
    const Measurement m = e.measure();
    return m.kinetic_energy + m.rotational_energy + m.elastic_energy;
  }
} // namespace

TEST(Sliding, CoulombDecelerationOnFrozenSphere)
{
  // A sphere sliding on a frozen sphere of radius 1e6 R (a plane to 1e-6
  // over the sliding distance), under gravity: while it slides,
  // dv/dt = -mu g and d(omega)/dt = (5/2) mu g / R; it rolls from
  // t* = 2 v0 / (7 mu g) on, with v = 5/7 v0.
  const double R = 1e-3, Rw = 1e6 * R, g = 9.81, mu = 0.4, v0 = 0.1;
  ContactParameters cp;
  cp.normal_stiffness = 1e4;
  cp.restitution = 0.3;
  cp.friction = {mu};
  Particles p;
  const double L = 10.;
  const double m = rho * 4. / 3. * M_PI * R * R * R;
  const double sag = m * g / cp.normal_stiffness; // static overlap
  p.add({0.5 * L, 0.5 * L, 0.5 * L}, R, rho, 0, 0, {v0, 0., 0.});
  p.add({0.5 * L, 0.5 * L, 0.5 * L - R - Rw + sag}, Rw, rho, 0, 1);
  Box box;
  box.length = {L, L, L};
  box.periodic = {{false, false, false}};
  EngineParameters ep;
  ep.skin = 0.1 * R;
  ep.gravity = {0., 0., -g};
  ep.time_step = 2e-6;
  Engine eng(box, p, ContactModel(cp), ep, {Wall()});
  eng.setup();
  const double t_star = 2. * v0 / (7. * mu * g);
  const auto free_index = [&]() {
    return eng.particles().group[0] == 0 ? 0 : 1;
  };
  // fit v(t) over the middle of the sliding phase
  double st = 0., sv = 0., stt = 0., stv = 0., sw = 0., stw = 0.;
  int n = 0;
  while (eng.time() < 2. * t_star)
    {
      eng.step();
      const double t = eng.time();
      const auto &q = eng.particles();
      const int i = free_index();
      if (t > 0.2 * t_star && t < 0.8 * t_star)
        {
          st += t;
          sv += q.v[i].x;
          stt += t * t;
          stv += t * q.v[i].x;
          sw += q.w[i].y;
          stw += t * q.w[i].y;
          ++n;
        }
    }
  const double slope = (n * stv - st * sv) / (n * stt - st * st);
  EXPECT_NEAR(slope, -mu * g, 1e-3 * mu * g);
  // the friction force mu m g at the contact point, a distance R below the
  // centre, spins the sphere up about +y: d(omega_y)/dt = mu m g R / I,
  // I = (2/5) m R^2 (the same 1e-3 as the deceleration)
  const double angular_slope = (n * stw - st * sw) / (n * stt - st * st);
  const double angular_expected = 2.5 * mu * g / R;
  EXPECT_NEAR(angular_slope, angular_expected, 1e-3 * angular_expected);
  const auto &q = eng.particles();
  const int i = free_index();
  EXPECT_NEAR(q.v[i].x, 5. / 7. * v0, 2e-3 * v0);
  EXPECT_NEAR(q.w[i].y * R, 5. / 7. * v0, 2e-3 * v0);
  std::cout << "deceleration relative error " << (slope + mu * g) / (mu * g)
            << ", rolling velocity relative error "
            << (q.v[i].x - 5. / 7. * v0) / (5. / 7. * v0)
            << ", angular acceleration relative error "
            << (angular_slope - angular_expected) / angular_expected << "\n";
}

TEST(Conservation, EnergyWithoutDampingAndFriction)
{
  // elastic, frictionless gas in a periodic box: total (kinetic + elastic)
  // energy over 1e5 steps
  for (const NormalLaw law : {NormalLaw::linear, NormalLaw::hertz})
    {
      const double r = 1e-3;
      const Box box = periodic_box(12. * r);
      Particles p = random_gas(box, 80, r, 0.5, 7);
      ContactParameters cp;
      cp.normal_law = law;
      cp.normal_stiffness = law == NormalLaw::linear ? 1e4 : 1e8;
      cp.restitution = 1.;
      cp.friction = {0.};
      EngineParameters ep;
      ep.skin = 0.1 * r;
      const ContactModel model(cp);
      const double m = rho * 4. / 3. * M_PI * r * r * r;
      double e_ref, tc;
      model.analytic_collision(0.5 * m, 0.5 * r, 0.5, e_ref, tc);
      ep.time_step = tc / 1000.;
      Engine eng(box, p, model, ep);
      eng.setup();
      const double e0 = total_energy(eng);
      double worst = 0., contacts = 0.;
      for (int s = 0; s < 100000; ++s)
        {
          eng.step();
          if (s % 100 == 99)
            {
              worst = std::max(worst, std::fabs(total_energy(eng) - e0) / e0);
              contacts += eng.measure().n_contacts;
            }
        }
      // the gas must collide: on average a contact at any time
      EXPECT_GT(contacts / 1000., 1.);
      EXPECT_LT(worst, 1e-6);
      std::cout << (law == NormalLaw::linear ? "linear" : "Hertz")
                << ": largest relative energy deviation over 1e5 steps "
                << worst << " at dt = t_c/1000 (" << eng.n_builds()
                << " list builds, " << contacts / 1000.
                << " contacts on average)\n";
    }
}

TEST(Conservation, MomentumPeriodicBox)
{
  const double r = 1e-3;
  const Box box = periodic_box(16. * r);
  Particles p = random_gas(box, 150, r, 2., 3);
  ContactParameters cp;
  cp.friction = {0.5};
  cp.restitution = 0.5;
  EngineParameters ep;
  ep.skin = 0.1 * r;
  ep.time_step = 1e-6;
  Engine eng(box, p, ContactModel(cp), ep);
  eng.setup();
  const Vec3 p0 = eng.measure().momentum;
  double scale = 0.;
  for (std::size_t i = 0; i < p.size(); ++i)
    scale += p.mass[i] * norm(p.v[i]);
  std::size_t contacts = 0; // summed over samples: the gas collides
  for (int s = 0; s < 30; ++s)
    {
      eng.run(100);
      contacts += eng.measure().n_contacts;
    }
  const Measurement m = eng.measure();
  EXPECT_GT(contacts, 30u);
  const double dp = norm(m.momentum - p0);
  EXPECT_LT(dp, 1e-14 * scale);
  std::cout << "momentum change " << dp << " kg m/s for a scale " << scale
            << " (relative " << dp / scale << "), " << contacts
            << " contacts in 30 samples\n";
}

TEST(Neighbours, EqualsBruteForce)
{
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0., 1.);
  for (int c = 0; c < 12; ++c)
    {
      Box box;
      const double r = 1.;
      box.length = {(5. + 10. * u(rng)) * r, (5. + 10. * u(rng)) * r,
                    (5. + 10. * u(rng)) * r};
      box.periodic = {{c % 4 != 1, c % 3 != 2, c % 5 != 3}};
      box.lees_edwards = box.periodic[0] && box.periodic[1] && c % 2 == 0;
      box.offset = box.lees_edwards ? u(rng) * box.length.x : 0.;
      const std::size_t n = 200;
      std::vector<Vec3> x(n);
      std::vector<double> radius = uniform_radii(n, r, 1.3, c);
      std::vector<std::uint32_t> frozen(n);
      for (std::size_t i = 0; i < n; ++i)
        {
          x[i] = {u(rng) * box.length.x, u(rng) * box.length.y,
                  u(rng) * box.length.z};
          frozen[i] = u(rng) < 0.2;
        }
      const double skin = 0.3 * r;
      NeighbourList list;
      list.build(box, x, radius, frozen, skin);
      std::set<std::pair<std::uint32_t, std::uint32_t>> got;
      for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
          {
            EXPECT_GT(list.j[k], i);
            EXPECT_TRUE(got.emplace(i, list.j[k]).second) << "duplicate";
          }
      const auto ref = brute_force_pairs(box, x, radius, frozen, skin);
      const std::set<std::pair<std::uint32_t, std::uint32_t>> want(ref.begin(),
                                                                   ref.end());
      EXPECT_EQ(got, want) << "case " << c << (box.lees_edwards ? " LE" : "");
      EXPECT_GT(want.size(), n / 2);
      // reverse rows
      std::size_t n_rev = 0;
      for (std::uint32_t jj = 0; jj < n; ++jj)
        for (std::uint32_t q = list.rstart[jj]; q < list.rstart[jj + 1]; ++q)
          {
            EXPECT_EQ(list.j[list.rk[q]], jj);
            ++n_rev;
          }
      EXPECT_EQ(n_rev, list.size());
    }
}

TEST(LeesEdwards, CrossingShiftsVelocity)
{
  const double r = 1e-3, L = 10. * r, rate = 50.;
  Box box = periodic_box(L);
  box.lees_edwards = true;
  box.shear_rate = rate;
  Particles p;
  const double vy = 0.5;
  p.add({0.3 * L, L - 0.01 * r, 0.5 * L}, r, rho, 0, 0, {0.1, vy, 0.});
  ContactParameters cp;
  cp.friction = {0.};
  EngineParameters ep;
  ep.skin = 0.01 * r;
  ep.time_step = 1e-4 * r / vy;
  Engine eng(box, p, ContactModel(cp), ep);
  eng.setup();
  // step until the sphere has crossed y = L_y and the list was rebuilt
  while (eng.time() < 0.02 * r / vy)
    eng.step();
  const auto builds = eng.n_builds();
  while (eng.n_builds() == builds)
    eng.step();
  const auto &q = eng.particles();
  // crossed the upper boundary: y wrapped, x shifted by -offset, v_x by
  // -gamma_dot L_y
  const double t = eng.time();
  EXPECT_NEAR(q.x[0].y, L - 0.01 * r + vy * t - L, 1e-12 * L);
  const double offset = rate * L * t;
  EXPECT_NEAR(eng.box().offset, offset, 1e-12 * L);
  EXPECT_NEAR(q.x[0].x, 0.3 * L + 0.1 * t - offset, 1e-12 * L);
  EXPECT_NEAR(q.v[0].x, 0.1 - rate * L, 1e-12);
  EXPECT_NEAR(q.v[0].y, vy, 1e-15);
}

TEST(LeesEdwards, ContactAcrossBoundaryUsesImageVelocity)
{
  // sphere a just above y = 0, sphere b just below y = L_y: they touch
  // through b's lower image b - (offset, L_y, 0), and the normal dashpot
  // sees that image's velocity v_b - gamma_dot L_y e_x
  const double r = 1e-3, L = 10. * r, rate = 20.;
  Box box = periodic_box(L);
  box.lees_edwards = true;
  box.shear_rate = rate;
  box.offset = 0.37 * L;
  Particles p;
  const double gap = 2. * r - 0.02 * r; // centre distance
  const double c = std::sqrt(0.5);    // direction (c, c, 0) from b's image
  const Vec3 xa{0.6 * L, 0.5 * gap * c + 0.1 * r, 0.5 * L};
  const Vec3 img{xa.x - gap * c, xa.y - gap * c, xa.z};
  const Vec3 xb{img.x + box.offset, img.y + L, img.z};
  p.add(xa, r, rho, 0, 0, {});
  p.add(xb, r, rho, 0, 0, {});
  ContactParameters cp;
  cp.friction = {0.};
  cp.restitution = 0.5;
  EngineParameters ep;
  ep.skin = 0.1 * r;
  ep.time_step = 1e-7;
  Engine eng(box, p, ContactModel(cp), ep);
  eng.setup();
  const auto &q = eng.particles();
  const int a = q.id[0] == 0 ? 0 : 1;
  // hand computation: n = (c, c, 0), overlap 0.02 r, relative velocity of a
  // against b's image (gamma_dot L, 0, 0), normal part gamma_dot L c
  const double m = rho * 4. / 3. * M_PI * r * r * r;
  const double kn = cp.normal_stiffness;
  const double L_e = -std::log(0.5);
  const double cn = 2. * L_e / std::sqrt(M_PI * M_PI + L_e * L_e) *
                    std::sqrt(kn * 0.5 * m);
  const double vn = rate * L * c;
  const double fn = kn * 0.02 * r - cn * vn;
  EXPECT_NEAR(q.f[a].x, fn * c, 1e-9 * fn);
  EXPECT_NEAR(q.f[a].y, fn * c, 1e-9 * fn);
  EXPECT_NEAR(q.f[a].z, 0., 1e-12 * fn);
}

TEST(Stress, StaticConfigurationByHand)
{
  // three spheres of radius 1 in a box of volume 1000: A-B along x with
  // overlap 0.1, A-C along (0, 0.6, 0.8) with overlap 0.2, and a fourth
  // sphere far away moving with v = (1, 2, 0)
  ContactParameters cp;
  cp.normal_stiffness = 1000.;
  cp.friction = {0.};
  cp.restitution = 1.;
  Particles p;
  const Vec3 a{5., 5., 5.};
  p.add(a, 1., rho, 0);
  p.add({6.9, 5., 5.}, 1., rho, 0);
  p.add({5., 5. + 1.8 * 0.6, 5. + 1.8 * 0.8}, 1., rho, 0);
  p.add({1.5, 1.5, 1.5}, 1., rho, 0, 0, {1., 2., 0.});
  Box box;
  box.length = {10., 10., 10.};
  box.periodic = {{false, false, false}};
  EngineParameters ep;
  ep.skin = 0.1;
  ep.time_step = 1e-3;
  ep.overlap_limit = 0.25;
  Engine eng(box, p, ContactModel(cp), ep);
  eng.setup();
  const Measurement m = eng.measure();
  // contact part: sum f (x) l with f = k_n delta n on A, l = x_A - x_other
  // AB: f = 100 (-1, 0, 0), l = (-1.9, 0, 0): xx = 190
  // AC: f = 200 (0, -0.6, -0.8), l = -1.8 (0, 0.6, 0.8)
  const double V = 1000.;
  const std::array<double, 9> want{190. / V, 0., 0., 0., 360. * 0.36 / V,
                                   360. * 0.48 / V, 0., 360. * 0.48 / V,
                                   360. * 0.64 / V};
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(m.stress_contact[k], want[k], 1e-12) << "component " << k;
  const double mass = rho * 4. / 3. * M_PI;
  const std::array<double, 9> kin{mass / V, 2. * mass / V, 0.,
                                  2. * mass / V, 4. * mass / V, 0.,
                                  0., 0., 0.};
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(m.stress_kinetic[k], kin[k], 1e-12 * mass) << k;
  EXPECT_EQ(m.n_contacts, 2u);
  EXPECT_DOUBLE_EQ(m.coordination, 4. / 4.);
  EXPECT_NEAR(m.volume_fraction, 4. * 4. / 3. * M_PI / V, 1e-15);
  EXPECT_NEAR(m.elastic_energy, 0.5 * 1000. * (0.01 + 0.04), 1e-12);
  // each sphere carries half of each of its contacts (Voigt xx yy zz yz xz
  // xy): A half of AB and of AC, B half of AB, C half of AC, D nothing
  const std::array<double, 6> ab{95., 0., 0., 0., 0., 0.},
    ac{0., 180. * 0.36, 180. * 0.64, 180. * 0.48, 0., 0.};
  const auto s = eng.sphere_stresses();
  ASSERT_EQ(s.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    {
      const auto id = eng.particles().id[i];
      for (int c = 0; c < 6; ++c)
        {
          const double want_c = (id == 0 ? ab[c] + ac[c] :
                                 id == 1 ? ab[c] :
                                 id == 2 ? ac[c] :
                                           0.);
          EXPECT_NEAR(s[i][c], want_c, 1e-10) << "sphere " << id << ", " << c;
        }
    }
}

namespace
{
  /// A sheared frictional box of @p n spheres at volume fraction 0.3 for
  /// the reproducibility tests, under the tangential @p convention.
  Engine sheared_box(const std::size_t n = 300, const bool lag = false,
                     const TangentialConvention convention =
                       TangentialConvention::gran_hooke_history)
  {
    const double r = 1e-3;
    Box box = periodic_box(std::cbrt(n * 6.5 / 0.3) * r);
    box.lees_edwards = true;
    box.shear_rate = 20.;
    Particles p = random_gas(box, n, r, 0.5, 5);
    ContactParameters cp;
    cp.friction = {0.5};
    cp.restitution = 0.5;
    cp.tangential_convention = convention;
    EngineParameters ep;
    ep.skin = 0.1 * r;
    ep.time_step = 1e-6;
    ep.lammps_offset_lag = lag;
    return Engine(box, p, ContactModel(cp), ep);
  }

  bool same_bits(const std::vector<Vec3> &a, const std::vector<Vec3> &b)
  {
    return a.size() == b.size() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
  }
} // namespace

TEST(Reproducibility, CheckpointRestartBitwise)
{
  for (const TangentialConvention tc :
       {TangentialConvention::gran_hooke_history,
        TangentialConvention::pair_granular})
    {
      Engine a = sheared_box(300, false, tc);
      a.setup();
      a.run(700);
      std::string state;
      a.serialize(state);
      a.run(700);
      Engine b = sheared_box(300, false, tc);
      std::size_t pos = 0;
      b.deserialize(state, pos);
      EXPECT_EQ(pos, state.size());
      b.run(700);
      EXPECT_GT(a.n_builds(), 3u);
      EXPECT_EQ(a.steps(), b.steps());
      EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
      EXPECT_TRUE(same_bits(a.particles().v, b.particles().v));
      EXPECT_TRUE(same_bits(a.particles().w, b.particles().w));
      EXPECT_TRUE(same_bits(a.shear_history(), b.shear_history()));
      EXPECT_EQ(a.box().offset, b.box().offset);
    }
  // the two conventions are different laws
  Engine g = sheared_box(300, false, TangentialConvention::gran_hooke_history),
         c = sheared_box(300, false, TangentialConvention::pair_granular);
  g.setup();
  c.setup();
  g.run(700);
  c.run(700);
  EXPECT_FALSE(same_bits(g.particles().w, c.particles().w));
}

TEST(Reproducibility, SameBitsForOneAndTwoThreads)
{
  for (const TangentialConvention tc :
       {TangentialConvention::gran_hooke_history,
        TangentialConvention::pair_granular})
    {
      // above the engine's threshold for parallel loops
      Engine a = sheared_box(1200, false, tc), b = sheared_box(1200, false, tc);
      omp_set_num_threads(1);
      a.setup();
      std::size_t contacts = 0;
      for (int s = 0; s < 100; ++s)
        {
          a.run(10);
          contacts += a.measure().n_contacts;
        }
      omp_set_num_threads(2);
      b.setup();
      b.run(1000);
      EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
      EXPECT_TRUE(same_bits(a.particles().v, b.particles().v));
      EXPECT_TRUE(same_bits(a.particles().w, b.particles().w));
      EXPECT_GT(contacts, 300u); // contacts act throughout (about 6 at a time)
    }
}

TEST(Reproducibility, SameBitsForAnyThreadRanges)
{
  // the ranges of the threads move between steps (ThreadBalance); fixed
  // uneven ones, 1:4 and 4:1, must give one thread's bits
  Engine a = sheared_box(1200);
  omp_set_num_threads(1);
  a.setup();
  a.run(600);
  omp_set_num_threads(2);
  for (const std::vector<double> &shares :
       {std::vector<double>{1., 4.}, std::vector<double>{4., 1.}})
    {
      Engine b = sheared_box(1200);
      b.set_thread_shares(shares);
      b.setup();
      b.run(600);
      EXPECT_GT(b.n_builds(), 2u);
      EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
      EXPECT_TRUE(same_bits(a.particles().v, b.particles().v));
      EXPECT_TRUE(same_bits(a.particles().w, b.particles().w));
      EXPECT_TRUE(same_bits(a.shear_history(), b.shear_history()));
    }
}

TEST(Reproducibility, RunGivesTheBitsOfSingleSteps)
{
  // run(n) keeps the steps between two list builds in one parallel region
  // and fuses the force sums of each step with the drift of the next;
  // n calls of step() do neither. 650 steps: several list builds, and a
  // health check (every 100 steps) that splits the runs
  for (const int threads : {1, 2})
    for (const bool lag : {false, true})
      {
        omp_set_num_threads(threads);
        Engine a = sheared_box(1200, lag), b = sheared_box(1200, lag);
        a.setup();
        b.setup();
        a.run(650);
        for (int s = 0; s < 650; ++s)
          b.step();
        EXPECT_GT(a.n_builds(), 2u);
        EXPECT_EQ(a.n_builds(), b.n_builds());
        EXPECT_EQ(a.steps(), 650u);
        EXPECT_EQ(a.steps(), b.steps());
        EXPECT_EQ(a.time(), b.time());
        EXPECT_EQ(a.strain(), b.strain());
        EXPECT_EQ(a.box().offset, b.box().offset);
        EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
        EXPECT_TRUE(same_bits(a.particles().v, b.particles().v));
        EXPECT_TRUE(same_bits(a.particles().w, b.particles().w));
        EXPECT_TRUE(same_bits(a.particles().f, b.particles().f));
        EXPECT_TRUE(same_bits(a.shear_history(), b.shear_history()));
        // and then the same next step
        a.step();
        b.run(1);
        EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
      }
}

TEST(ThreadBalance, MovesHalfwayTowardsTheFasterThread)
{
  // thread 0 takes twice as long per sphere: its share moves from 1/2
  // halfway to 1/3, i.e. to 5/12
  const std::vector<std::size_t> b =
    ThreadBalance::moved({0, 600, 1200}, {2., 1.});
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0], 0u);
  EXPECT_EQ(b[1], 500u);
  EXPECT_EQ(b[2], 1200u);
  // equal busy times: no move, whatever the ranges
  EXPECT_EQ(ThreadBalance::moved({0, 300, 1200}, {1., 1.}),
            (std::vector<std::size_t>{0, 300, 1200}));
  // equal speeds per sphere: halfway to equal ranges
  EXPECT_EQ(ThreadBalance::moved({0, 300, 1200}, {1., 3.}),
            (std::vector<std::size_t>{0, 450, 1200}));
  // a very slow thread: halfway to nothing, from 400 of 1200 to 200
  const auto c = ThreadBalance::moved({0, 400, 800, 1200}, {1e6, 1., 1.});
  EXPECT_EQ(c, (std::vector<std::size_t>{0, 200, 700, 1200}));
  // from 120 it would go to 60: held at min_share() of an equal share
  // (100), the others halfway from 540 to 600, all scaled to 1200
  ASSERT_DOUBLE_EQ(ThreadBalance::min_share(), 0.25);
  const auto d = ThreadBalance::moved({0, 120, 660, 1200}, {1e6, 1., 1.});
  EXPECT_EQ(d[1], static_cast<std::size_t>(
                    std::llround(1200. * 100. / (100. + 2. * 570.))));
  EXPECT_EQ(d[3], 1200u);
  // every boundary in order
  for (std::size_t t = 0; t + 1 < d.size(); ++t)
    EXPECT_LE(d[t], d[t + 1]);
}

TEST(ThreadBalance, EqualRangesAtFirstAndAfterAChange)
{
  ThreadBalance tb;
  EXPECT_EQ(tb.bounds(10, 3), (std::vector<std::size_t>{0, 4, 7, 10}));
  // another size or thread count starts over with equal ranges
  EXPECT_EQ(tb.bounds(8, 2), (std::vector<std::size_t>{0, 4, 8}));
  tb.fix_shares({1., 3.});
  EXPECT_EQ(tb.bounds(8, 2), (std::vector<std::size_t>{0, 2, 8}));
  // fixed shares do not adapt
  tb.add(0, 5.);
  tb.add(1, 1.);
  for (unsigned int s = 0; s < 2 * ThreadBalance::interval(); ++s)
    tb.end_step();
  EXPECT_EQ(tb.bounds(8, 2), (std::vector<std::size_t>{0, 2, 8}));
  // adaptive again: equal, then moved after interval() steps
  tb.fix_shares({});
  EXPECT_EQ(tb.bounds(1200, 2), (std::vector<std::size_t>{0, 600, 1200}));
  tb.add(0, 2.);
  tb.add(1, 1.);
  for (unsigned int s = 0; s + 1 < ThreadBalance::interval(); ++s)
    tb.end_step();
  EXPECT_EQ(tb.bounds(1200, 2)[1], 600u);
  tb.end_step();
  EXPECT_EQ(tb.bounds(1200, 2)[1], 500u);
}

TEST(Reproducibility, SameBitsForEveryPairKernel)
{
  // The vectorised variants of the pair loop against the generic one:
  // friction (every new contact of the gas starts sliding: its damping
  // term exceeds mu F_n while the overlap is small), Lees-Edwards images,
  // the servo's per-entry virial, both normal laws; above the parallel
  // threshold.
  std::vector<PairKernel> kernels{PairKernel::generic};
  if (static_cast<int>(best_pair_kernel()) >= static_cast<int>(PairKernel::avx2))
    kernels.push_back(PairKernel::avx2);
  if (best_pair_kernel() == PairKernel::avx512)
    kernels.push_back(PairKernel::avx512);
  std::cout << "pair kernels on this processor:";
  for (const auto k : kernels)
    std::cout << ' ' << pair_kernel_name(k);
  std::cout << '\n';
  for (const NormalLaw law : {NormalLaw::linear, NormalLaw::hertz})
    for (const TangentialConvention tc :
         {TangentialConvention::gran_hooke_history,
          TangentialConvention::pair_granular})
    {
      std::vector<Engine> runs;
      std::size_t contacts = 0;
      for (const auto k : kernels)
        {
          set_pair_kernel(k);
          const double r = 1e-3;
          Box box = periodic_box(std::cbrt(1200 * 6.5 / 0.3) * r);
          box.lees_edwards = true;
          box.shear_rate = 20.;
          ContactParameters cp;
          cp.normal_law = law;
          if (law == NormalLaw::hertz)
            cp.normal_stiffness = 1e9;
          cp.friction = {0.3};
          cp.restitution = 0.5;
          cp.tangential_convention = tc;
          EngineParameters ep;
          ep.skin = 0.1 * r;
          ep.time_step = 1e-6;
          Engine e(box, random_gas(box, 1200, r, 0.5, 5), ContactModel(cp),
                   ep);
          e.box_servo().active = true;
          e.box_servo().target_stress = 50.;
          e.box_servo().rate = 20.;
          e.setup();
          for (int s = 0; s < 40; ++s)
            {
              e.run(25);
              const Measurement m = e.measure();
              contacts += m.n_contacts;
            }
          runs.push_back(std::move(e));
        }
      set_pair_kernel(PairKernel::automatic);
      // contacts act throughout (more than 5 on average over the 40 samples)
      EXPECT_GT(contacts, 40u * kernels.size() * 5u) << "too few contacts";
      for (std::size_t q = 1; q < runs.size(); ++q)
        {
          const auto name = pair_kernel_name(kernels[q]);
          EXPECT_TRUE(same_bits(runs[0].particles().x, runs[q].particles().x))
            << name;
          EXPECT_TRUE(same_bits(runs[0].particles().v, runs[q].particles().v))
            << name;
          EXPECT_TRUE(same_bits(runs[0].particles().w, runs[q].particles().w))
            << name;
          EXPECT_TRUE(
            same_bits(runs[0].shear_history(), runs[q].shear_history()))
            << name;
          EXPECT_EQ(runs[0].box().length.y, runs[q].box().length.y) << name;
        }
    }
}

TEST(Reproducibility, UnavailablePairKernelIsRefused)
{
  if (best_pair_kernel() == PairKernel::avx512)
    GTEST_SKIP() << "every variant runs here";
  EXPECT_THROW(set_pair_kernel(PairKernel::avx512), SetupError);
}

#ifdef __linux__
TEST(Affinity, PinnedThreadRunsOnItsCpuAndGetsItsCpusBack)
{
  const std::vector<int> cpus = allowed_cpus();
  ASSERT_FALSE(cpus.empty());
  for (std::size_t c = 0; c < std::min<std::size_t>(cpus.size(), 2); ++c)
    {
      {
        const PinnedToCpu pin(cpus[c]);
        EXPECT_EQ(allowed_cpus(), std::vector<int>{cpus[c]});
        // the scheduler moves the thread at the latest when it yields
        sched_yield();
        EXPECT_EQ(sched_getcpu(), cpus[c]);
      }
      EXPECT_EQ(allowed_cpus(), cpus);
    }
  // a CPU the process may not use: an error, and the CPUs unchanged
  int outside = 0;
  while (std::find(cpus.begin(), cpus.end(), outside) != cpus.end())
    ++outside;
  EXPECT_THROW(PinnedToCpu{outside}, std::runtime_error);
  EXPECT_EQ(allowed_cpus(), cpus);
}
#endif
