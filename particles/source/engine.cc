#include <shearzone/particles/engine.h>

#include <shearzone/particles/contact_models.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace shearzone::particles
{
  namespace
  {
    /// Below this many spheres the loops run on one thread: the cost of
    /// starting a parallel region exceeds the work. The result is the same
    /// bits either way. The loops of a step give each thread one contiguous
    /// range of spheres (ThreadBalance), the same in the integration, the
    /// pair loop and the force sums, so that each thread reads the spheres
    /// it wrote (interleaved chunks made 2 threads slower than one at 4000
    /// spheres, results/dem-benchmark).
    constexpr std::size_t parallel_threshold = 1000;
  } // namespace

  namespace
  {
    double seconds_since(const std::chrono::steady_clock::time_point &t0)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                           t0)
        .count();
    }

    int thread_id()
    {
#ifdef _OPENMP
      return omp_get_thread_num();
#else
      return 0;
#endif
    }

    /**
     * The calling thread's range of the per-thread boundaries @p b, made
     * for a team of b.size() - 1 threads; equal ranges if the team that
     * runs is of another size (schedule(static)'s, as ThreadBalance's
     * start).
     */
    std::pair<std::size_t, std::size_t>
    own_range(const std::vector<std::size_t> &b)
    {
#ifdef _OPENMP
      const std::size_t t = omp_get_thread_num(), nt = omp_get_num_threads();
#else
      const std::size_t t = 0, nt = 1;
#endif
      if (nt + 1 == b.size())
        return {b[t], b[t + 1]};
      const std::size_t n = b.back(), q = n / nt, r = n % nt;
      const std::size_t lo = t * q + std::min(t, r), hi = lo + q + (t < r);
      return {lo, hi};
    }

    /// Times one thread's work for ThreadBalance (only with several
    /// threads: one thread has nothing to balance).
    class BusyTimer
    {
    public:
      BusyTimer(ThreadBalance &balance, const bool on)
        : balance(balance), on(on)
      {
        if (on)
          t0 = std::chrono::steady_clock::now();
      }
      ~BusyTimer()
      {
        if (on)
          balance.add(thread_id(), seconds_since(t0));
      }
      BusyTimer(const BusyTimer &) = delete;
      BusyTimer &operator=(const BusyTimer &) = delete;

    private:
      ThreadBalance &balance;
      const bool on;
      std::chrono::steady_clock::time_point t0;
    };
  } // namespace

  int Engine::team() const
  {
#ifdef _OPENMP
    return p.size() > parallel_threshold ? omp_get_max_threads() : 1;
#else
    return 1;
#endif
  }


  Engine::Engine(const Box &box, const Particles &particles,
                 const ContactModel &model, const EngineParameters &parameters,
                 const std::vector<Wall> &walls)
    : bx(box)
    , p(particles)
    , cm(model)
    , prm(parameters)
    , wall(walls)
  {}

  double Engine::largest_stable_time_step() const
  {
    double m_min = 1e300, r_max = 0.;
    std::size_t n_free = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        r_max = std::max(r_max, p.radius[i]);
        if (p.group[i] == 0)
          {
            m_min = std::min(m_min, p.mass[i]);
            ++n_free;
          }
      }
    if (n_free == 0)
      return 1e300;
    const double m_eff = n_free > 1 ? 0.5 * m_min : m_min;
    return cm.contact_duration(m_eff, 0.5 * r_max,
                               prm.overlap_limit * r_max) /
           10.;
  }

  void Engine::setup()
  {
    std::uint32_t g_max = 0;
    max_radius = 0.;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        g_max = std::max(g_max, p.group[i]);
        max_radius = std::max(max_radius, p.radius[i]);
        if (p.material[i] >= cm.parameters().friction.size())
          throw SetupError("A sphere has material " +
                           std::to_string(p.material[i]) + " but only " +
                           std::to_string(cm.parameters().friction.size()) +
                           " materials have a friction coefficient. Fix: "
                           "list one value per material in 'Friction' "
                           "(subsection Contact).");
      }
    if (g_max > wall.size())
      throw SetupError("Spheres of wall group " + std::to_string(g_max) +
                       " exist but only " + std::to_string(wall.size()) +
                       " walls are defined.");
    has_walls = g_max > 0;
    choose_contact_law();

    const double dt_max = largest_stable_time_step();
    if (!(prm.time_step > 0.) || prm.time_step > dt_max)
      {
        std::ostringstream m;
        m << "The time step " << prm.time_step
          << " s is above the stability limit: the largest stable step is "
          << dt_max << " s (one tenth of the contact duration of the "
          << "lightest pair). Fix: set 'Time step' in subsection 'Run' to at "
          << "most " << dt_max << ", or lower 'Normal stiffness'.";
        throw SetupError(m.str());
      }
    if (!(prm.skin > 0.))
      throw SetupError("The neighbour skin must be > 0 (m). Fix: set "
                       "'Skin' in subsection 'Run' to about 0.1 r_min.");
    const double cut = 2. * max_radius + prm.skin;
    for (int d = 0; d < 3; ++d)
      if (bx.periodic[d] && bx.length[d] < 2. * cut)
        {
          std::ostringstream m;
          m << "The periodic box edge " << "xyz"[d] << " = " << bx.length[d]
            << " m is shorter than twice the neighbour cut-off 2 (2 r_max + "
            << "skin) = " << 2. * cut
            << " m, so a pair could see two images. Fix: a larger box "
            << "(more particles) or a smaller 'Skin'.";
          throw SetupError(m.str());
        }
    if (bx.lees_edwards && !(bx.periodic[0] && bx.periodic[1]))
      throw SetupError("Lees-Edwards boundaries need periodic x and y.");

    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.group[i] != 0)
        {
          p.v[i] = wall[p.group[i] - 1].velocity;
          p.w[i] = Vec3();
        }
    rebuild();

    // initial overlaps
    std::size_t n_bad = 0;
    double worst = 0.;
    std::uint64_t wa = 0, wb = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        {
          const std::uint32_t jj = list.j[k];
          int ny;
          const Vec3 d = bx.separation(p.x[i], p.x[jj], ny);
          const double ov = (p.radius[i] + p.radius[jj] - norm(d)) /
                            std::min(p.radius[i], p.radius[jj]);
          if (ov > prm.overlap_limit)
            {
              ++n_bad;
              if (ov > worst)
                {
                  worst = ov;
                  wa = p.id[i];
                  wb = p.id[jj];
                }
            }
        }
    if (n_bad > 0)
      {
        std::ostringstream m;
        m << n_bad << " pairs overlap by more than the limit "
          << prm.overlap_limit << " of the smaller radius; the worst, spheres "
          << wa << " and " << wb << ", by " << worst
          << ". Fix: start from a looser packing (lower 'Initial volume "
          << "fraction' in subsection 'Box') "
          << "or raise 'Maximum initial overlap' in subsection 'Run'.";
        throw SetupError(m.str());
      }
    compute_forces(false);
    ke_max = 0.;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.group[i] == 0)
        ke_max += 0.5 * p.mass[i] * dot(p.v[i], p.v[i]);
    ready = true;
  }

  void Engine::prepare_entries()
  {
    // per entry, so that the vectorised pair loop loads them contiguously
    // instead of gathering materials, the friction table, masses and
    // radii
    const std::size_t m = list.size();
    // assign, not resize: a growing resize doubles the capacity
    entry_mu.assign(m, 0.);
    entry_meff.assign(m, 0.);
    entry_ri.assign(m, 0.);
    entry_rj.assign(m, 0.);
#pragma omp parallel for schedule(static) if (p.size() > parallel_threshold)
    for (std::size_t k = 0; k < m; ++k)
      {
        const std::uint32_t i = list.owner[k], j = list.j[k];
        entry_mu[k] = cm.friction(p.material[i], p.material[j]);
        entry_meff[k] = 1. / (p.inv_mass[i] + p.inv_mass[j]);
        entry_ri[k] = p.radius[i];
        entry_rj[k] = p.radius[j];
      }
  }

  void Engine::rebuild()
  {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = p.size();
    // wrap into the box; crossing a Lees-Edwards boundary shifts x by the
    // offset and v_x by the shear velocity
    for (std::size_t i = 0; i < n; ++i)
      {
        Vec3 &x = p.x[i];
        if (bx.periodic[1])
          while (x.y >= bx.length.y || x.y < 0.)
            {
              const int s = x.y >= bx.length.y ? 1 : -1;
              x.y -= s * bx.length.y;
              if (bx.lees_edwards)
                {
                  x.x -= s * bx.offset;
                  p.v[i].x -= s * bx.shear_velocity();
                }
            }
        if (bx.periodic[0])
          x.x -= std::floor(x.x / bx.length.x) * bx.length.x;
        if (bx.periodic[2])
          x.z -= std::floor(x.z / bx.length.z) * bx.length.z;
        for (int d = 0; d < 3; ++d)
          if (bx.periodic[d] && x[d] >= bx.length[d])
            x[d] = 0.; // rounding of a value just below zero
      }
    // spatial sort, keeping the old list for the history transfer
    const std::vector<std::uint32_t> order =
      spatial_order(bx, p.x, 2. * max_radius + prm.skin);
    p.permute(order);
    if (x_ref.size() == n)
      {
        std::vector<Vec3> tmp(n);
        for (std::size_t i = 0; i < n; ++i)
          tmp[i] = x_ref[order[i]];
        x_ref.swap(tmp);
      }
    NeighbourList old;
    std::swap(old, list);
    std::vector<Vec3> old_shear;
    old_shear.swap(shear);
    std::vector<std::uint32_t> frozen(n);
    for (std::size_t i = 0; i < n; ++i)
      frozen[i] = p.group[i] != 0;
    list.build(bx, p.x, p.radius, frozen, prm.skin);
    shear.assign(list.size(), Vec3());
    fpair.assign(list.size(), Vec3());
    tpair.assign(list.size(), Vec3());
    prepare_entries();
    if (rotation && !old.start.empty())
      {
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
        for (std::size_t i = 0; i < n; ++i)
          for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
            {
              const std::uint32_t oi = order[i], oj = order[list.j[k]];
              const std::uint32_t lo = std::min(oi, oj), hi = std::max(oi, oj);
              for (std::uint32_t q = old.start[lo]; q < old.start[lo + 1]; ++q)
                if (old.j[q] == hi)
                  {
                    shear[k] = oi < oj ? old_shear[q] : -old_shear[q];
                    break;
                  }
            }
      }
    x_ref = p.x;
    image_drift = 0.;
    ++builds;
    seconds_builds += seconds_since(t0);
  }

  /// The inputs of the flat pair loop (pointers into the engine's arrays
  /// and the constants of one force evaluation).
  struct PairArgs
  {
    const Vec3 *x, *v, *w;
    const std::uint32_t *own, *jl;
    /// friction, effective mass and the two radii of each entry
    const double *mu, *meff, *ri, *rj;
    Vec3 *sh, *fp, *tp;
    double *vyy;
    /// delta / 2 of each entry (contact-point laws only)
    double *ho;
    /// the contact law's coefficients (the fields its parts read)
    ContactCoefficients coefficients;
    double dt, upd, vshift;
    /// box edges, half edges (infinite if not periodic), offset
    double lx, ly, lz, hx, hy, hz, off;
    int lees;
  };

  namespace
  {
    /**
     * The entries [k0, k1) of the half list: one flat loop, because rows
     * hold 3 to 4 entries, too few for SIMD lanes. Written without
     * branches on loop-invariant flags, loads or conditional stores, so
     * that it if-converts and vectorises; every entry's arithmetic is
     * Law::force's (a ContactLaw of contact_models.h), independent of the
     * lane, the thread and the ISA (no FMA contraction: -ffp-contract=off).
     */
    template <typename Law, bool le>
    [[gnu::always_inline]] inline void
    pair_range_body(const PairArgs &a, const std::uint32_t k0,
                    const std::uint32_t k1)
    {
      const Vec3 *x = a.x, *v = a.v, *w = a.w;
      const double *mu = a.mu, *meff = a.meff, *ri = a.ri, *rj = a.rj;
      const std::uint32_t *own = a.own, *jl = a.jl;
      Vec3 *sh = a.sh, *fp = a.fp, *tp = a.tp;
      double *vyy = a.vyy, *ho = a.ho;
      // a local copy, whose loads the if-converted loop may speculate
      const ContactCoefficients m = a.coefficients;
      const double dt = a.dt, upd = a.upd, vshift = a.vshift;
      const double lx = a.lx, ly = a.ly, lz = a.lz, hx = a.hx, hy = a.hy,
                   hz = a.hz, off = a.off;
      const int lees = a.lees;
#pragma GCC ivdep
      for (std::uint32_t k = k0; k < k1; ++k)
        {
          const std::uint32_t i = own[k], j = jl[k];
          // scalars and component-wise copies only: aggregate copies of
          // the lane-private locals stop the vectoriser
          double dx = x[i].x - x[j].x, dy = x[i].y - x[j].y,
                 dz = x[i].z - x[j].z;
          int ny = dy > hy ? 1 : (dy < -hy ? -1 : 0);
          dy -= ny * ly;
          ny *= lees;
          dx -= ny * off;
          // up to 1.5 L_x after a Lees-Edwards shift: at most two
          // subtractions, as Box::separation's loops
          dx = dx > hx ? dx - lx : dx;
          dx = dx > hx ? dx - lx : dx;
          dx = dx < -hx ? dx + lx : dx;
          dx = dx < -hx ? dx + lx : dx;
          dz = dz > hz ? dz - lz : (dz < -hz ? dz + lz : dz);
          const double rsq = dx * dx + dy * dy + dz * dz;
          const double radsum = ri[k] + rj[k];
          // every load unconditional (masked loads would be needed for a
          // load under the contact test), the kernel if-converted
          PairState s;
          s.del.x = dx;
          s.del.y = dy;
          s.del.z = dz;
          s.vr.x = v[i].x - v[j].x;
          s.vr.y = v[i].y - v[j].y;
          s.vr.z = v[i].z - v[j].z;
          if constexpr (le)
            s.vr.x -= ny * vshift;
          s.radi = ri[k];
          s.radj = rj[k];
          s.meff = meff[k];
          Vec3 fk, tk, hk;
          if constexpr (Law::friction)
            {
              s.wi.x = w[i].x;
              s.wi.y = w[i].y;
              s.wi.z = w[i].z;
              s.wj.x = w[j].x;
              s.wj.y = w[j].y;
              s.wj.z = w[j].z;
              s.mu = mu[k];
              hk.x = sh[k].x;
              hk.y = sh[k].y;
              hk.z = sh[k].z;
            }
          if (rsq < radsum * radsum)
            Law::force(m, s, rsq, dt, upd, hk, fk, tk);
          else
            hk.x = hk.y = hk.z = 0.;
          // a pair out of contact has no force and loses its history
          if constexpr (Law::friction)
            {
              sh[k].x = hk.x;
              sh[k].y = hk.y;
              sh[k].z = hk.z;
              tp[k].x = tk.x;
              tp[k].y = tk.y;
              tp[k].z = tk.z;
            }
          // the lever arm's offset (tk is zero out of contact)
          if constexpr (Law::contact_point_lever)
            ho[k] = 0.5 * (radsum - std::sqrt(rsq));
          fp[k].x = fk.x;
          fp[k].y = fk.y;
          fp[k].z = fk.z;
          vyy[k] = fk.y * dy;
        }
    }

    template <typename Law, bool le>
    [[gnu::noinline]] void pair_range_generic(const PairArgs &a,
                                              const std::uint32_t k0,
                                              const std::uint32_t k1)
    {
      pair_range_body<Law, le>(a, k0, k1);
    }

#if defined(__x86_64__) && defined(__GNUC__)
    template <typename Law, bool le>
    [[gnu::noinline, gnu::target("arch=x86-64-v3")]] void
    pair_range_avx2(const PairArgs &a, const std::uint32_t k0,
                    const std::uint32_t k1)
    {
      pair_range_body<Law, le>(a, k0, k1);
    }

    template <typename Law, bool le>
    [[gnu::noinline, gnu::target("arch=x86-64-v4")]] void
    pair_range_avx512(const PairArgs &a, const std::uint32_t k0,
                      const std::uint32_t k1)
    {
      pair_range_body<Law, le>(a, k0, k1);
    }
#endif

    PairKernel chosen_kernel = PairKernel::automatic;
  } // namespace

  PairKernel best_pair_kernel()
  {
#if defined(__x86_64__) && defined(__GNUC__)
    if (__builtin_cpu_supports("x86-64-v4"))
      return PairKernel::avx512;
    if (__builtin_cpu_supports("x86-64-v3"))
      return PairKernel::avx2;
#endif
    return PairKernel::generic;
  }

  void set_pair_kernel(const PairKernel kernel)
  {
    if (kernel != PairKernel::automatic && kernel != PairKernel::generic &&
        static_cast<int>(kernel) > static_cast<int>(best_pair_kernel()))
      throw SetupError(std::string("the pair kernel '") +
                       pair_kernel_name(kernel) +
                       "' needs instructions this processor lacks; use '" +
                       pair_kernel_name(best_pair_kernel()) + "' or automatic");
    chosen_kernel = kernel;
  }

  PairKernel pair_kernel()
  {
    return chosen_kernel == PairKernel::automatic ? best_pair_kernel() :
                                                    chosen_kernel;
  }

  const char *pair_kernel_name(const PairKernel kernel)
  {
    switch (kernel)
      {
        case PairKernel::automatic:
          return "automatic";
        case PairKernel::generic:
          return "generic";
        case PairKernel::avx2:
          return "avx2";
        case PairKernel::avx512:
          return "avx512";
      }
    return "?";
  }

  void Engine::fill_pair_args(PairArgs &a, const bool update)
  {
    a.x = p.x.data();
    a.v = p.v.data();
    a.w = p.w.data();
    a.own = list.owner.data();
    a.jl = list.j.data();
    a.mu = entry_mu.data();
    a.meff = entry_meff.data();
    a.ri = entry_ri.data();
    a.rj = entry_rj.data();
    a.sh = shear.data();
    a.fp = fpair.data();
    a.tp = tpair.data();
    if (contact_lever && lever_offset.size() != list.size())
      lever_offset.assign(list.size(), 0.);
    a.ho = lever_offset.data();
    // f_y del_y of each entry for the box servo (summed per sphere in row
    // order by sum_spheres; written always, so the loop has no branch)
    if (virial_pair.size() != list.size())
      virial_pair.assign(list.size(), 0.);
    a.vyy = virial_pair.data();
    a.coefficients = cm.coefficients();
    a.dt = prm.time_step;
    // without the history update (the first force evaluation) the
    // increments are multiplied by 0
    a.upd = update ? 1. : 0.;
    a.vshift = bx.shear_velocity();
    // the nearest image as Box::separation, written without loops or
    // branches: a direction that is not periodic gets an infinite half
    // edge, and a shift by 0 leaves a value's bits as they are
    constexpr double inf = std::numeric_limits<double>::infinity();
    a.lx = bx.length.x;
    a.ly = bx.length.y;
    a.lz = bx.length.z;
    a.hx = bx.periodic[0] ? 0.5 * a.lx : inf;
    a.hy = bx.periodic[1] ? 0.5 * a.ly : inf;
    a.hz = bx.periodic[2] ? 0.5 * a.lz : inf;
    a.off = bx.offset;
    a.lees = bx.lees_edwards ? 1 : 0;
  }

  template <typename Law, bool le>
  Engine::Pass Engine::force_pass(const bool update, const bool kick,
                                  const bool with_drift,
                                  const std::uint64_t max_steps)
  {
    if (max_steps > 1 && !(update && kick && with_drift && !servo.active))
      throw std::logic_error("Engine: several steps in one force pass "
                             "need the drift, the kick and no servo");
    const std::size_t n = p.size();
    PairArgs a;
    fill_pair_args(a, update);
    if (servo.active)
      virial_yy.resize(n);
    const std::uint32_t *start = list.start.data();
    const PairKernel kernel = pair_kernel();
    const int nt = team();
    const bool timed = nt > 1;
    const std::vector<std::size_t> &bd = balance[drift].bounds(n, nt),
                                   &bp = balance[pairs].bounds(n, nt),
                                   &bs = balance[sums].bounds(n, nt);
    std::vector<double> thread_d2(nt, 0.);
    Pass out;
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
      // the per-step scalars of the later steps, the same on every thread
      PairArgs al = a;
      Box bl = bx;
      double img = image_drift, strain = 0.;
      const bool lead = thread_id() == 0;
      if (with_drift)
        {
          const BusyTimer timer(balance[drift], timed);
          const auto [i0, i1] = own_range(bd);
          thread_d2[thread_id()] = drift_spheres(i0, i1);
        }
      for (std::uint64_t s = 0;;)
        {
          if (with_drift)
            {
#pragma omp barrier
              // every thread takes the same decision from the same numbers
              double d2 = 0.;
              for (const double x : thread_d2)
                d2 = std::max(d2, x);
              const bool stop = 2. * std::sqrt(d2) + img > prm.skin;
              // the ranges move between the phases that read them (the
              // sums of step s - 1 ended at the barrier above)
              if (lead)
                {
                  balance[s == 0 ? drift : sums].end_step();
                  if (stop)
                    {
                      out.steps = s;
                      out.rebuild = true;
                    }
                }
              if (stop)
                break;
            }
          al.off = bl.offset;
          {
            // the entries of the rows of the thread's spheres
            const BusyTimer timer(balance[pairs], timed);
            const auto [i0, i1] = own_range(bp);
            const std::uint32_t k0 = start[i0], k1 = start[i1];
            switch (kernel)
              {
#if defined(__x86_64__) && defined(__GNUC__)
                case PairKernel::avx512:
                  pair_range_avx512<Law, le>(al, k0, k1);
                  break;
                case PairKernel::avx2:
                  pair_range_avx2<Law, le>(al, k0, k1);
                  break;
#endif
                default:
                  pair_range_generic<Law, le>(al, k0, k1);
              }
          }
#pragma omp barrier
          if (lead)
            balance[pairs].end_step();
          const bool more = ++s < max_steps;
          if (more)
            {
              end_step_offset(bl);
              begin_step(bl, img, strain);
            }
          const BusyTimer timer(balance[sums], timed);
          const auto [i0, i1] = own_range(bs);
          sum_spheres(i0, i1, kick);
          if (!more)
            {
              if (lead)
                out.steps = s;
              break;
            }
          thread_d2[thread_id()] = drift_spheres(i0, i1);
        }
    }
    if (!out.rebuild)
      {
        balance[sums].end_step();
        if (has_walls)
          sum_wall_forces();
      }
    return out;
  }

  Engine::Pass Engine::force_evaluation(const bool update, const bool kick,
                                        const bool with_drift,
                                        const std::uint64_t max_steps)
  {
    // the contact law's instantiation was chosen at set-up; the shear can
    // be switched on or off between steps (set_shear_rate)
    if (!force_passes[0])
      choose_contact_law();
    const bool le = bx.lees_edwards && bx.shear_rate != 0.;
    return (this->*force_passes[le ? 1 : 0])(update, kick, with_drift,
                                              max_steps);
  }

  void Engine::choose_contact_law()
  {
    rotation = !cm.frictionless();
    // the one dispatch on the contact law: its parts (normal, damping,
    // tangential model) become the ContactLaw type of the force passes
    with_contact_law(cm.parameters().normal_law, cm.parameters().damping,
                     rotation, cm.parameters().tangential_convention,
                     [this](auto law) {
                       using Law = decltype(law);
                       contact_lever = Law::contact_point_lever;
                       force_passes = {&Engine::force_pass<Law, false>,
                                       &Engine::force_pass<Law, true>};
                     });
  }

  void Engine::compute_forces(const bool update, const bool kick)
  {
    const auto t0 = std::chrono::steady_clock::now();
    force_evaluation(update, kick, false);
    seconds_forces += seconds_since(t0);
  }

  void Engine::sum_spheres(const std::size_t i0, const std::size_t i1,
                           const bool kick)
  {
    const double dtf = 0.5 * prm.time_step;
    Vec3 *v = p.v.data(), *w = p.w.data();
    const double *im = p.inv_mass.data(), *ii = p.inv_inertia.data();
    const std::uint32_t *start = list.start.data(), *rs = list.rstart.data(),
                        *rk = list.rk.data();
    const Vec3 *fp = fpair.data(), *tp = tpair.data();
    const double *ho = lever_offset.data();
    const bool lever = contact_lever;
    Vec3 *f = p.f.data(), *t = p.t.data();
    const double *rad = p.radius.data(), *mass = p.mass.data();
    const std::uint32_t *grp = p.group.data();
    const bool rot = rotation;
    const Vec3 g = prm.gravity;
    const bool gravity = g.x != 0. || g.y != 0. || g.z != 0.;
    const bool virial = servo.active; // virial_pair from this pair loop
    const double *vp = virial_pair.data();
    double *vyy = virial_yy.data();
    for (std::size_t i = i0; i < i1; ++i)
      {
        if (virial)
          {
            double wyy = 0.;
            for (std::uint32_t k = start[i]; k < start[i + 1]; ++k)
              wyy += vp[k];
            vyy[i] = wyy;
          }
        Vec3 fi, ti;
        if (gravity && grp[i] == 0)
          fi = mass[i] * g;
        const double ri = rad[i];
        if (rot && lever)
          {
            // the tangential force at the contact point: arm R_i - delta/2
            for (std::uint32_t k = start[i]; k < start[i + 1]; ++k)
              {
                fi += fp[k];
                ti -= (ri - ho[k]) * tp[k];
              }
            for (std::uint32_t q = rs[i]; q < rs[i + 1]; ++q)
              {
                const std::uint32_t k = rk[q];
                fi -= fp[k];
                ti -= (ri - ho[k]) * tp[k];
              }
            t[i] = ti;
          }
        else if (rot)
          {
            for (std::uint32_t k = start[i]; k < start[i + 1]; ++k)
              {
                fi += fp[k];
                ti -= ri * tp[k];
              }
            for (std::uint32_t q = rs[i]; q < rs[i + 1]; ++q)
              {
                const std::uint32_t k = rk[q];
                fi -= fp[k];
                ti -= ri * tp[k];
              }
            t[i] = ti;
          }
        else
          {
            for (std::uint32_t k = start[i]; k < start[i + 1]; ++k)
              fi += fp[k];
            for (std::uint32_t q = rs[i]; q < rs[i + 1]; ++q)
              fi -= fp[rk[q]];
          }
        f[i] = fi;
        // the second half kick, while the sums are at hand
        if (kick && grp[i] == 0)
          {
            v[i] += (dtf * im[i]) * fi;
            if (rot)
              w[i] += (dtf * ii[i]) * ti;
          }
      }
  }

  double Engine::drift_spheres(const std::size_t i0, const std::size_t i1)
  {
    const double dt = prm.time_step, dtf = 0.5 * dt;
    Vec3 *x = p.x.data(), *v = p.v.data(), *w = p.w.data();
    const Vec3 *f = p.f.data(), *t = p.t.data(), *xr = x_ref.data();
    const double *im = p.inv_mass.data(), *ii = p.inv_inertia.data();
    const std::uint32_t *grp = p.group.data();
    const Wall *wl = wall.data();
    const bool rot = rotation;
    double max_d2 = 0.;
    for (std::size_t i = i0; i < i1; ++i)
      {
        if (grp[i] == 0)
          {
            v[i] += (dtf * im[i]) * f[i];
            x[i] += dt * v[i];
            if (rot)
              w[i] += (dtf * ii[i]) * t[i];
          }
        else
          {
            v[i] = wl[grp[i] - 1].velocity;
            x[i] += dt * v[i];
          }
        const Vec3 d = x[i] - xr[i];
        max_d2 = std::max(max_d2, dot(d, d));
      }
    return max_d2;
  }

  void Engine::sum_wall_forces()
  {
    for (auto &wl : wall)
      wl.force = Vec3();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.group[i] != 0)
        wall[p.group[i] - 1].force += p.f[i];
  }

  void Engine::begin_step(Box &b, double &drift, double &strain) const
  {
    if (!(b.lees_edwards && b.shear_rate != 0.))
      return;
    const double dt = prm.time_step;
    // the offset of this step's forces (it does not enter the drift)
    if (!prm.lammps_offset_lag)
      b.advance_offset(dt);
    drift += std::fabs(b.shear_velocity()) * dt;
    strain += b.shear_rate * dt;
  }

  void Engine::end_step_offset(Box &b) const
  {
    if (b.lees_edwards && b.shear_rate != 0. && prm.lammps_offset_lag)
      b.advance_offset(prm.time_step);
  }

  std::uint64_t Engine::finish_pass(const Pass &r)
  {
    // step 0's begin_step was applied before the pass
    for (std::uint64_t s = 0; s < r.steps + (r.rebuild ? 1 : 0); ++s)
      {
        if (s > 0)
          begin_step(bx, image_drift, strain_now);
        if (s == r.steps)
          {
            rebuild();
            compute_forces(true, true);
          }
        end_step_offset(bx);
        t_now += prm.time_step;
        ++n_steps;
      }
    return r.steps + (r.rebuild ? 1 : 0);
  }

  void Engine::step()
  {
    if (!ready)
      throw SetupError("Engine::step() before Engine::setup()");
    const std::size_t n = p.size();
    const double dt = prm.time_step;

    // servo velocities of the walls from the forces of the last step
    for (auto &wa : wall)
      if (wa.servo)
        {
          const double sigma = dot(wa.force, wa.normal) / wa.area;
          const double vn = wa.servo_velocity * (sigma - wa.target_stress) /
                            wa.target_stress;
          wa.velocity = wa.velocity - dot(wa.velocity, wa.normal) * wa.normal +
                        vn * wa.normal;
        }
    begin_step(bx, image_drift, strain_now);

    if (!servo.active)
      {
        // first half kick, drift, pair loop, sums and second half kick in
        // one parallel region, left after the drift if the list must be
        // rebuilt
        const auto t0 = std::chrono::steady_clock::now();
        const Pass r = force_evaluation(true, true, true);
        seconds_forces += seconds_since(t0);
        finish_pass(r);
      }
    else
      {
        double max_d2 = 0.;
        const int nt = team();
        const std::vector<std::size_t> &bounds = balance[drift].bounds(n, nt);
#pragma omp parallel num_threads(nt) reduction(max : max_d2) if (nt > 1)
        {
          const BusyTimer timer(balance[drift], nt > 1);
          const auto [i0, i1] = own_range(bounds);
          max_d2 = drift_spheres(i0, i1);
        }
        balance[drift].end_step();
        // sigma_yy of the last force evaluation: contact part from the
        // per-sphere virial of the force loop, kinetic part from v_y
        double syy = 0.;
        virial_yy.resize(n, 0.);
        for (std::size_t i = 0; i < n; ++i)
          {
            syy += virial_yy[i];
            if (p.group[i] == 0)
              syy += p.mass[i] * p.v[i].y * p.v[i].y;
          }
        syy /= bx.volume();
        const double ratio =
          1. + dt * servo.rate * (syy - servo.target_stress) /
                 servo.target_stress;
        const double dl = (ratio - 1.) * bx.length.y;
        bx.length.y *= ratio;
        for (std::size_t i = 0; i < n; ++i)
          {
            p.x[i].y *= ratio;
            x_ref[i].y *= ratio;
          }
        image_drift += std::fabs(dl);
        const bool rebuild_needed =
          2. * std::sqrt(max_d2) + image_drift > prm.skin;
        if (rebuild_needed)
          rebuild();
        compute_forces(true, true);
        end_step_offset(bx);
        t_now += dt;
        ++n_steps;
      }
    if (prm.check_interval > 0 && n_steps % prm.check_interval == 0)
      check_health();
  }

  void Engine::run(const std::uint64_t n)
  {
    bool fused = ready && !servo.active;
    for (const auto &wa : wall)
      fused = fused && !wa.servo;
    std::uint64_t left = n;
    while (left > 0)
      {
        // the steps up to the next health check
        std::uint64_t chunk = left;
        if (prm.check_interval > 0)
          chunk = std::min<std::uint64_t>(
            chunk, prm.check_interval - n_steps % prm.check_interval);
        if (!fused || chunk == 1)
          {
            step();
            --left;
            continue;
          }
        begin_step(bx, image_drift, strain_now);
        const auto t0 = std::chrono::steady_clock::now();
        const Pass r = force_evaluation(true, true, true, chunk);
        seconds_forces += seconds_since(t0);
        left -= finish_pass(r);
        if (prm.check_interval > 0 && n_steps % prm.check_interval == 0)
          check_health();
      }
  }

  void Engine::check_health()
  {
    double ke = 0.;
    std::size_t fastest = 0;
    double vmax = -1.;
    bool finite = true;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double v2 = dot(p.v[i], p.v[i]);
        if (!std::isfinite(v2) || !std::isfinite(p.x[i].x + p.x[i].y + p.x[i].z))
          {
            finite = false;
            fastest = i;
            break;
          }
        if (p.group[i] == 0)
          {
            ke += 0.5 * p.mass[i] * v2;
            if (v2 > vmax)
              {
                vmax = v2;
                fastest = i;
              }
          }
      }
    // energy scale: every sphere at the overlap limit with one neighbour
    double r_min = 1e300;
    for (const double r : p.radius)
      r_min = std::min(r_min, r);
    const double ov = prm.overlap_limit * r_min;
    const double e_scale =
      p.size() * 0.5 * cm.kn * ov * ov *
      (cm.parameters().normal_law == NormalLaw::hertz ? std::sqrt(ov) : 1.);
    if (!finite || ke > prm.blow_up_factor * (ke_max + e_scale))
      {
        std::ostringstream m;
        m << (finite ? "The kinetic energy exploded" :
                       "A position or velocity is not a number")
          << " at step " << n_steps << ", time " << t_now << " s: kinetic "
          << "energy " << ke << " J (largest before " << ke_max
          << " J); sphere " << p.id[fastest] << " at (" << p.x[fastest].x
          << ", " << p.x[fastest].y << ", " << p.x[fastest].z
          << ") m with velocity (" << p.v[fastest].x << ", "
          << p.v[fastest].y << ", " << p.v[fastest].z
          << ") m/s. Fix: a smaller 'Time step', a smaller shear rate or "
          << "wall velocity, or a smaller servo gain.";
        throw NumericalBlowUp(m.str());
      }
    ke_max = std::max(ke_max, ke);
  }

  Measurement Engine::measure() const
  {
    return measure_impl(nullptr);
  }

  Measurement Engine::measure(const Region &region) const
  {
    return measure_impl(&region);
  }

  Measurement Engine::measure_impl(const Region *region) const
  {
    Measurement m;
    m.time = t_now;
    m.step = n_steps;
    const std::size_t n = p.size();
    std::vector<double> inside(n, 1.);
    double volume = bx.volume();
    if (region)
      {
        volume = (region->hi.x - region->lo.x) * (region->hi.y - region->lo.y) *
                 (region->hi.z - region->lo.z);
        for (std::size_t i = 0; i < n; ++i)
          {
            const Vec3 &x = p.x[i];
            inside[i] = (x.x >= region->lo.x && x.x < region->hi.x &&
                         x.y >= region->lo.y && x.y < region->hi.y &&
                         x.z >= region->lo.z && x.z < region->hi.z) ?
                          1. :
                          0.;
          }
      }
    double contacts_on_free = 0., n_free = 0.;
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        {
          const std::uint32_t j = list.j[k];
          int ny;
          const Vec3 d = bx.separation(p.x[i], p.x[j], ny);
          const double radsum = p.radius[i] + p.radius[j];
          const double rsq = dot(d, d);
          if (rsq >= radsum * radsum)
            continue;
          const double weight = 0.5 * (inside[i] + inside[j]);
          if (weight == 0.)
            continue;
          ++m.n_contacts;
          const Vec3 &f = fpair[k];
          for (int a = 0; a < 3; ++a)
            for (int c = 0; c < 3; ++c)
              m.stress_contact[3 * a + c] += weight * f[a] * d[c];
          contacts_on_free += inside[i] * (p.group[i] == 0) +
                              inside[j] * (p.group[j] == 0);
          const double reff = p.radius[i] * p.radius[j] / radsum;
          m.elastic_energy +=
            weight * elastic_energy(cm, radsum - std::sqrt(rsq), reff,
                                    rotation ? shear[k] : Vec3());
        }
    double solid = 0.;
    for (std::size_t i = 0; i < n; ++i)
      {
        if (p.group[i] != 0 || inside[i] == 0.)
          continue;
        n_free += 1.;
        const double mi = p.mass[i];
        const Vec3 &v = p.v[i];
        m.momentum += mi * v;
        m.kinetic_energy += 0.5 * mi * dot(v, v);
        Vec3 vf = v;
        if (bx.lees_edwards)
          vf.x -= bx.shear_rate * (p.x[i].y - 0.5 * bx.length.y);
        m.fluctuating_kinetic_energy += 0.5 * mi * dot(vf, vf);
        for (int a = 0; a < 3; ++a)
          for (int c = 0; c < 3; ++c)
            m.stress_kinetic[3 * a + c] += mi * vf[a] * vf[c];
        if (rotation)
          m.rotational_energy += 0.5 * dot(p.w[i], p.w[i]) / p.inv_inertia[i];
        const double r = p.radius[i];
        solid += 4. / 3. * M_PI * r * r * r;
      }
    for (int a = 0; a < 9; ++a)
      {
        m.stress_contact[a] /= volume;
        m.stress_kinetic[a] /= volume;
      }
    m.coordination = n_free > 0. ? contacts_on_free / n_free : 0.;
    m.volume_fraction = solid / volume;
    return m;
  }

  std::vector<std::array<double, 6>> Engine::sphere_stresses() const
  {
    const std::size_t n = p.size();
    std::vector<std::array<double, 6>> s(n, std::array<double, 6>{});
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        {
          const std::uint32_t j = list.j[k];
          if (p.group[i] != 0 && p.group[j] != 0)
            continue;
          int ny;
          const Vec3 d = bx.separation(p.x[i], p.x[j], ny);
          const double radsum = p.radius[i] + p.radius[j];
          if (dot(d, d) >= radsum * radsum)
            continue;
          const Vec3 &f = fpair[k];
          // half of the symmetric part of f (x) d to each of the two
          const std::array<double, 6> c{0.5 * f.x * d.x,
                                        0.5 * f.y * d.y,
                                        0.5 * f.z * d.z,
                                        0.25 * (f.y * d.z + f.z * d.y),
                                        0.25 * (f.x * d.z + f.z * d.x),
                                        0.25 * (f.x * d.y + f.y * d.x)};
          for (int a = 0; a < 6; ++a)
            {
              s[i][a] += c[a];
              s[j][a] += c[a];
            }
        }
    return s;
  }

  void Engine::set_shear_rate(const double rate)
  {
    if (rate != 0. && !(bx.periodic[0] && bx.periodic[1]))
      throw SetupError("Lees-Edwards shear needs a box periodic in x and y.");
    bx.shear_rate = rate;
    bx.lees_edwards = rate != 0.;
    // the list must be rebuilt with the Lees-Edwards stencil at the next
    // step: mark the images as moved by more than the skin
    image_drift += 2. * prm.skin + 1.;
  }

  void Engine::deform(const Vec3 &factor)
  {
    double change = 0.;
    for (int d = 0; d < 3; ++d)
      {
        change = std::max(change, std::fabs(factor[d] - 1.) * bx.length[d]);
        bx.length[d] *= factor[d];
      }
    bx.offset *= factor.x;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int d = 0; d < 3; ++d)
        {
          p.x[i][d] *= factor[d];
          x_ref[i][d] *= factor[d];
        }
    image_drift += change;
  }

  namespace
  {
    template <typename T>
    std::size_t bytes(const std::vector<T> &a)
    {
      return a.capacity() * sizeof(T);
    }
  } // namespace

  std::size_t Engine::memory_bytes() const
  {
    return bytes(p.x) + bytes(p.v) + bytes(p.w) + bytes(p.f) + bytes(p.t) +
           bytes(p.radius) + bytes(p.mass) + bytes(p.inv_mass) +
           bytes(p.inv_inertia) + bytes(p.material) + bytes(p.group) +
           bytes(p.id) + bytes(x_ref) + bytes(list.start) + bytes(list.j) +
           bytes(list.rstart) + bytes(list.rk) + bytes(list.owner) + bytes(shear) +
           bytes(fpair) + bytes(tpair) + bytes(lever_offset) + bytes(virial_yy) +
           bytes(virial_pair) + bytes(entry_mu) + bytes(entry_meff) +
           bytes(entry_ri) + bytes(entry_rj);
  }

  namespace
  {
    template <typename T>
    void put(std::string &out, const T &value)
    {
      out.append(reinterpret_cast<const char *>(&value), sizeof(T));
    }
    template <typename T>
    void put(std::string &out, const std::vector<T> &a)
    {
      put(out, static_cast<std::uint64_t>(a.size()));
      out.append(reinterpret_cast<const char *>(a.data()),
                 a.size() * sizeof(T));
    }
    template <typename T>
    void get(const std::string &in, std::size_t &pos, T &value)
    {
      if (pos + sizeof(T) > in.size())
        throw std::runtime_error("the checkpoint ends early");
      std::memcpy(&value, in.data() + pos, sizeof(T));
      pos += sizeof(T);
    }
    template <typename T>
    void get(const std::string &in, std::size_t &pos, std::vector<T> &a,
             const std::uint64_t expected = ~std::uint64_t(0))
    {
      std::uint64_t n;
      get(in, pos, n);
      if (expected != ~std::uint64_t(0) && n != expected)
        throw std::runtime_error("the checkpoint holds " + std::to_string(n) +
                                 " entries where " +
                                 std::to_string(expected) + " are expected");
      if (pos + n * sizeof(T) > in.size())
        throw std::runtime_error("the checkpoint ends early");
      a.resize(n);
      std::memcpy(a.data(), in.data() + pos, n * sizeof(T));
      pos += n * sizeof(T);
    }
  } // namespace

  void Engine::serialize(std::string &out) const
  {
    put(out, bx.length);
    put(out, bx.offset);
    put(out, bx.shear_rate);
    put(out, static_cast<std::uint8_t>(bx.lees_edwards));
    put(out, t_now);
    put(out, strain_now);
    put(out, n_steps);
    put(out, builds);
    put(out, image_drift);
    put(out, ke_max);
    put(out, p.x);
    put(out, p.v);
    put(out, p.w);
    put(out, p.f);
    put(out, p.t);
    put(out, p.radius);
    put(out, p.mass);
    put(out, p.inv_mass);
    put(out, p.inv_inertia);
    put(out, p.material);
    put(out, p.group);
    put(out, p.id);
    put(out, x_ref);
    put(out, list.start);
    put(out, list.j);
    put(out, shear);
    put(out, fpair);
    put(out, tpair);
    put(out, virial_yy);
    put(out, static_cast<std::uint64_t>(wall.size()));
    for (const auto &wa : wall)
      {
        put(out, wa.velocity);
        put(out, wa.force);
      }
  }

  void Engine::deserialize(const std::string &in, std::size_t &pos)
  {
    const std::size_t n = p.size();
    get(in, pos, bx.length);
    get(in, pos, bx.offset);
    get(in, pos, bx.shear_rate);
    std::uint8_t le = 0;
    get(in, pos, le);
    bx.lees_edwards = le != 0;
    get(in, pos, t_now);
    get(in, pos, strain_now);
    get(in, pos, n_steps);
    get(in, pos, builds);
    get(in, pos, image_drift);
    get(in, pos, ke_max);
    get(in, pos, p.x, n);
    get(in, pos, p.v, n);
    get(in, pos, p.w, n);
    get(in, pos, p.f, n);
    get(in, pos, p.t, n);
    get(in, pos, p.radius, n);
    get(in, pos, p.mass, n);
    get(in, pos, p.inv_mass, n);
    get(in, pos, p.inv_inertia, n);
    get(in, pos, p.material, n);
    get(in, pos, p.group, n);
    get(in, pos, p.id, n);
    get(in, pos, x_ref, n);
    get(in, pos, list.start, n + 1);
    get(in, pos, list.j);
    if (list.start.back() != list.j.size())
      throw std::runtime_error("the neighbour list is inconsistent");
    for (const auto jj : list.j)
      if (jj >= n)
        throw std::runtime_error("a neighbour index is out of range");
    list.build_reverse(n);
    prepare_entries();
    get(in, pos, shear, list.size());
    get(in, pos, fpair, list.size());
    get(in, pos, tpair, list.size());
    get(in, pos, virial_yy);
    if (!virial_yy.empty() && virial_yy.size() != n)
      throw std::runtime_error("the servo virial has the wrong size");
    std::uint64_t nw;
    get(in, pos, nw);
    if (nw != wall.size())
      throw std::runtime_error("the checkpoint holds " + std::to_string(nw) +
                               " walls where " + std::to_string(wall.size()) +
                               " are expected");
    for (auto &wa : wall)
      {
        get(in, pos, wa.velocity);
        get(in, pos, wa.force);
      }
    max_radius = 0.;
    std::uint32_t g_max = 0;
    for (std::size_t i = 0; i < n; ++i)
      {
        max_radius = std::max(max_radius, p.radius[i]);
        g_max = std::max(g_max, p.group[i]);
      }
    has_walls = g_max > 0;
    choose_contact_law();
    ready = true;
  }
} // namespace shearzone::particles
