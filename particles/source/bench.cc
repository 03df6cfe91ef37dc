#include <shearzone/common/files.h>
#include <shearzone/common/process.h>
#include <shearzone/common/command.h>
#include <shearzone/common/revision.h>
#include <shearzone/particles/affinity.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/lammps.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/scene.h>

#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <regex>
#include <sstream>

namespace shearzone::particles
{
  namespace fs = std::filesystem;
  using Clock = std::chrono::steady_clock;

  namespace
  {
    /// The benchmark's contact law: linear, constant damping rate (LAMMPS
    /// convention, so that the same system runs in LAMMPS), mu.
    ContactParameters bench_law(const double mu, const double m_ref,
                                const double kn)
    {
      ContactParameters cp;
      cp.normal_stiffness = kn;
      cp.damping = DampingMode::constant_rate;
      // restitution 0.5 for two spheres of mass m_ref
      const double L = std::log(2.);
      cp.normal_damping_rate =
        2. * L / std::sqrt(M_PI * M_PI + L * L) * std::sqrt(kn / (0.5 * m_ref));
      cp.friction = {mu};
      return cp;
    }

    /**
     * The dense sheared box of the benchmark: n spheres (r in [1, 1.3] mm,
     * 2500 kg/m^3, k_n = 2e5 N/m) placed at random at volume fraction 0.3,
     * compressed (mu = 0.5) to 0.6, then sheared with mu = 0.5 at
     * gamma_dot = 2 /s for @p warm_steps steps.
     */
    Engine dense_sheared_box(const std::size_t n,
                             const std::uint64_t warm_steps)
    {
      const double r = 1e-3, rho = 2500., kn = 2e5;
      const auto radii = uniform_radii(n, r, 1.3, 42);
      double solid = 0.;
      for (const double ri : radii)
        solid += 4. / 3. * M_PI * ri * ri * ri;
      Box box;
      const double L = std::cbrt(solid / 0.3);
      box.length = {L, L, L};
      const auto x = random_placement(box, {}, box.length, radii, 43);
      Particles p;
      for (std::size_t i = 0; i < n; ++i)
        p.add(x[i], radii[i], rho, 0);
      const double m_ref = rho * 4. / 3. * M_PI * std::pow(1.15 * r, 3);
      EngineParameters ep;
      ep.skin = 0.2 * r;
      ep.time_step = 1.;
      {
        const Engine probe(box, p, ContactModel(bench_law(0., m_ref, kn)), ep);
        ep.time_step = probe.largest_stable_time_step() / 5.;
      }
      // compressed with friction, so that the packing keeps its contacts
      Engine prep(box, p, ContactModel(bench_law(0.5, m_ref, kn)), ep);
      prep.setup();
      const double target = 0.6;
      while (prep.measure().volume_fraction < target)
        {
          const double phi = prep.measure().volume_fraction;
          const double f = std::max(std::cbrt(phi / target), 1. - 2e-4);
          for (int s = 0; s < 20; ++s)
            {
              prep.deform({f, f, f});
              prep.step();
            }
        }
      prep.run(2000);
      Box sheared = prep.box();
      sheared.lees_edwards = true;
      sheared.shear_rate = 2.;
      Particles q = prep.particles();
      for (std::size_t i = 0; i < q.size(); ++i)
        q.v[i].x += sheared.shear_rate * (q.x[i].y - 0.5 * sheared.length.y);
      // the compressed packing carries overlaps of a few per cent, and a
      // pair in a collision at the end of the compression up to about 0.21
      // (one pair at N = 16000); the limit guards input files, this state
      // comes from the engine's own dynamics
      ep.overlap_limit = 0.3;
      Engine e(sheared, q, ContactModel(bench_law(0.5, m_ref, kn)), ep);
      e.setup();
      e.run(warm_steps);
      return e;
    }

    double timed_run(Engine e, const std::uint64_t steps, const int threads,
                     std::size_t &memory)
    {
      omp_set_num_threads(threads);
      const auto t0 = Clock::now();
      const auto builds = e.n_builds();
      e.seconds_forces = e.seconds_builds = 0.;
      e.run(steps);
      memory = e.memory_bytes();
      const double t = std::chrono::duration<double>(Clock::now() - t0).count();
      std::cout << "  " << threads << " thread(s): " << t << " s, of which "
                << e.seconds_forces << " s forces (with the drift), " << e.seconds_builds
                << " s in " << e.n_builds() - builds << " list builds\n";
      return t;
    }

    /// LAMMPS's loop time (s) of the exported system, or -1: one process
    /// when @p mpiexec is empty, else @p procs MPI processes (Open MPI's
    /// default binding, one core each), checked in the log.
    double lammps_seconds(const std::string &lmp, const std::string &dir,
                          const std::string &mpiexec = "",
                          const unsigned int procs = 1)
    {
      const std::string log_name =
        "log" + (procs > 1 ? std::to_string(procs) : std::string()) +
        ".lammps";
      std::vector<std::string> argv;
      if (!mpiexec.empty())
        argv = {mpiexec, "-np", std::to_string(procs)};
      argv.insert(argv.end(),
                  {lmp, "-in", "in.lammps", "-log", log_name, "-screen", "none"});
      if (!run_process(argv, dir + "/screen.txt", lammps_process_options(dir))
             .ok())
        return -1.;
      std::ifstream log(dir + "/" + log_name);
      std::string line;
      const std::regex loop("Loop time of ([0-9.eE+-]+) on ([0-9]+) procs");
      std::smatch m;
      double t = -1.;
      while (std::getline(log, line))
        if (std::regex_search(line, m, loop) &&
            std::stoul(m[2]) == std::max(procs, 1u))
          t = std::stod(m[1]);
      return t;
    }
  } // namespace

  int bench_command(const BenchDemOptions &options)
  {
    const std::vector<std::size_t> &sizes = options.sizes;
    const std::uint64_t steps = options.steps;
    std::string lmp = options.lammps.empty() ? SHEARZONE_LAMMPS : options.lammps,
                mpiexec = SHEARZONE_MPIEXEC;
    const std::string &keep = options.keep;
    const bool one_thread = options.one_thread;
    bool per_core = options.per_core;
    const unsigned int repeat = options.repeat;
    if (lmp.find("NOTFOUND") != std::string::npos)
      lmp.clear();
    if (mpiexec.find("NOTFOUND") != std::string::npos)
      mpiexec.clear();
    if (sizes.empty() || steps == 0 || repeat == 0)
      throw InputError("bench dem: --sizes, --steps and --repeat take "
                       "numbers > 0. Fix: e.g. --sizes 4000,32000 --steps "
                       "2000 --repeat 3.");
    {
      PairKernel k = PairKernel::automatic;
      bool known = false;
      for (const PairKernel c :
           {PairKernel::automatic, PairKernel::generic, PairKernel::avx2,
            PairKernel::avx512})
        if (options.pair_kernel == pair_kernel_name(c))
          {
            k = c;
            known = true;
          }
      if (!known)
        throw InputError("bench dem: --pair-kernel '" + options.pair_kernel +
                         "' is not one of automatic, generic, avx2, avx512.");
      try
        {
          set_pair_kernel(k);
        }
      catch (const SetupError &e)
        {
          throw InputError(std::string("bench dem: --pair-kernel: ") +
                           e.what());
        }
    }
    std::cout << "bench dem: revision " << revision() << ", "
              << steps << " timed steps per run, pair kernel "
              << pair_kernel_name(pair_kernel()) << " (widest here: "
              << pair_kernel_name(best_pair_kernel()) << ")\n";
    // the cores of the 2-thread runs: the first two the process may use
    std::vector<int> cores = allowed_cpus();
    if (cores.size() > 2)
      cores.resize(2);
    if (per_core && (one_thread || cores.size() < 2))
      {
        std::cout << "  --per-core: "
                  << (one_thread ? "no 2-thread runs to compare"
                                 : "fewer than two CPUs to pin to")
                  << ", left out\n";
        per_core = false;
      }
    const fs::path tmp =
      keep.empty() ? fs::temp_directory_path() /
                       ("shearzone-bench-" + std::to_string(getpid())) :
                     fs::path(keep);
    for (const std::size_t n : sizes)
      {
        std::cout << "N = " << n << ": preparing the dense sheared box ..."
                  << std::flush;
        const auto t_prep = Clock::now();
        const Engine e = dense_sheared_box(n, 1000);
        const Measurement m = e.measure();
        std::cout << " volume fraction " << std::setprecision(3)
                  << m.volume_fraction << ", coordination " << m.coordination
                  << ", " << e.neighbour_list().size() / double(n)
                  << " list entries per sphere (prepared in "
                  << std::chrono::duration<double>(Clock::now() - t_prep).count()
                  << " s)\n";
        // the machine may be shared: R rounds of (1 thread, 2 threads,
        // LAMMPS), one after the other, and the best of each is reported
        std::size_t mem1 = 0, mem2 = 0, mem_pinned = 0;
        double t1 = 1e300, t2 = 1e300, tl = 1e300, tl2 = 1e300;
        // LAMMPS's own 2-process run, the peer's figure for the speed-up
        const bool lammps2 = !lmp.empty() && !mpiexec.empty() && !one_thread;
        std::vector<double> t_core(cores.size(), 1e300);
        std::string dir;
        if (!lmp.empty())
          {
            dir = (tmp / std::to_string(n)).string();
            write_lammps(e, dir, steps);
          }
        for (unsigned int round = 0; round < repeat; ++round)
          {
            t1 = std::min(t1, timed_run(e, steps, 1, mem1));
            if (!one_thread)
              t2 = std::min(t2, timed_run(e, steps, 2, mem2));
            if (per_core)
              for (std::size_t c = 0; c < cores.size(); ++c)
                {
                  const PinnedToCpu pin(cores[c]);
                  std::cout << "  pinned to CPU " << cores[c] << ":";
                  t_core[c] =
                    std::min(t_core[c], timed_run(e, steps, 1, mem_pinned));
                }
            if (!lmp.empty())
              {
                const double t = lammps_seconds(lmp, dir);
                std::cout << "  LAMMPS 1 process: " << t << " s loop time\n";
                if (t > 0.)
                  tl = std::min(tl, t);
              }
            if (lammps2)
              {
                const double t = lammps_seconds(lmp, dir, mpiexec, 2);
                std::cout << "  LAMMPS 2 processes: " << t << " s loop time\n";
                if (t > 0.)
                  tl2 = std::min(tl2, t);
              }
          }
        const double ps1 = n * steps / t1;
        std::cout << "  best of " << repeat << ": shearzone 1 thread "
                  << std::setprecision(4) << ps1 << " particle-steps/s";
        if (!one_thread)
          std::cout << ", 2 threads " << n * steps / t2
                    << " particle-steps/s, speed-up " << t1 / t2;
        if (per_core)
          {
            // against each core alone: the 2-thread rate as a fraction of
            // the two cores' rates added, and the speed-up over each
            double sum = 0.;
            std::cout << "\n  1 thread pinned, best of " << repeat << ":";
            for (std::size_t c = 0; c < cores.size(); ++c)
              {
                sum += n * steps / t_core[c];
                std::cout << " CPU " << cores[c] << " " << n * steps / t_core[c]
                          << (c + 1 < cores.size() ? "," : "");
              }
            std::cout << " particle-steps/s; 2 threads give "
                      << std::setprecision(3) << n * steps / t2 / sum
                      << " of their sum, speed-up " << t_core[0] / t2
                      << " over CPU " << cores[0] << " and "
                      << t_core[1] / t2 << " over CPU " << cores[1];
          }
        std::cout << "\n  engine memory " << std::setprecision(4)
                  << mem1 / double(n) << " bytes per sphere\n";
        std::cout << "particle-steps/s: shearzone " << std::setprecision(4)
                  << ps1 << ", LAMMPS ";
        if (tl < 1e300)
          std::cout << n * steps / tl << ", ratio " << tl / t1 << "\n";
        else
          std::cout << "not run (lmp not found or failed)\n";
        if (lammps2)
          {
            std::cout << "2-way speed-up: shearzone 2 threads "
                      << std::setprecision(3) << t1 / t2
                      << ", LAMMPS 2 processes ";
            if (tl < 1e300 && tl2 < 1e300)
              std::cout << tl / tl2 << "\n";
            else
              std::cout << "not run (mpirun or lmp failed)\n";
          }
      }
    rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    std::cout << "peak resident memory of the benchmark process: "
              << ru.ru_maxrss / 1024. << " MiB ("
              << ru.ru_maxrss * 1024. / sizes.back()
              << " bytes per sphere of the largest size, preparation "
                 "included)\n";
    std::error_code ec;
    if (keep.empty())
      fs::remove_all(tmp, ec);
    return success;
  }
} // namespace shearzone::particles
