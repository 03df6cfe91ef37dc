// shearzone: one executable with sub-commands, one command-line front-end.
#include <deal.II/base/mpi.h>

#include <shearzone/calibration/campaign.h>
#include <shearzone/common/log.h>
#include <shearzone/common/revision.h>
#include <shearzone/continuum/run.h>
#include <shearzone/particles/run.h>
#include <shearzone/validation/campaign.h>
#include <shearzone/validation/validate.h>

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace
{
  using namespace shearzone;

  /**
   * A run started without mpirun is a single process: Open MPI's default
   * point-to-point layer would still initialise UCX and its network
   * transports, and MPI_Init would start a supporting daemon (orted) that
   * only MPI_Comm_spawn needs; both cost a large part of a short run's
   * start-up. Choose the plain ob1 layer and an isolated singleton then,
   * unless the user set them.
   */
  void configure_singleton_mpi()
  {
    for (const char *launched : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
      if (std::getenv(launched))
        return;
    setenv("OMPI_MCA_pml", "ob1", 0);
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
  }

  /// The `--set` option of a command that reads a parameter file.
  void add_set_option(CLI::App &command, std::vector<std::string> &overrides)
  {
    command
      .add_option("--set", overrides,
                  "Override one entry of the parameter file, applied after "
                  "it and validated like it: SECTION/ENTRY=VALUE, nested "
                  "subsections as A/B/ENTRY=VALUE (e.g. --set 'Geometry/"
                  "Interface angle=45'). Repeatable; recorded in the "
                  "output's parameters.prm.")
      ->type_name("SECTION/ENTRY=VALUE")
      ->expected(1)
      ->take_all();
  }

  /// The help text's end: every parameter of a command.
  std::function<std::string()> parameters_footer(std::string (*list)())
  {
    return [list]() {
      return "\nParameters (defaults, documentation, ranges):\n\n" + list();
    };
  }

  /**
   * A sub-command of @p parent that reads a parameter file: its FILE
   * (required), --set, and the help text ending with every parameter of
   * @p parameters.
   */
  CLI::App *add_parameter_file_command(CLI::App &parent,
                                       const std::string &name,
                                       const std::string &description,
                                       ParameterFileInput &input,
                                       std::string (*parameters)())
  {
    CLI::App *command = parent.add_subcommand(name, description);
    command->add_option("FILE", input.file, "The scene's parameter file.")
      ->required();
    add_set_option(*command, input.overrides);
    command->footer(parameters_footer(parameters));
    return command;
  }

  const char *const exit_codes =
    "\nExit codes: 0 done, 2 bad input, 3 numerical failure (nothing written "
    "as a result), 4 output failure, 5 interrupted (run the same command "
    "again to continue).\n";
} // namespace

int main(int argc, char **argv)
{
  configure_singleton_mpi();
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  // what the terminal shows goes to each output directory's log.txt
  const TerminalLog terminal_log;

  CLI::App app{"shearzone: where granular materials fail. Refraction of "
               "shear zones at material interfaces, by a continuum mu(I) "
               "finite-element solver and a DEM of frictional spheres.",
               "shearzone"};
  app.set_version_flag("--version", revision(),
                       "Print the git revision of this build and exit.");
  app.require_subcommand(1);
  app.footer(exit_codes);

  // shearzone run
  ParameterFileInput run_input;
  CLI::App *run = add_parameter_file_command(
    app, "run",
    "Continuum solve of a split-cylinder scene: writes the output directory "
    "of Output/Directory (summary.json, shear_rate.png, fields, "
    "parameters.prm, log.txt).",
    run_input, &continuum::parameter_documentation);

  // shearzone study refinement
  ParameterFileInput study_input;
  CLI::App *study = app.add_subcommand("study", "Studies of a scene.");
  study->require_subcommand(1);
  CLI::App *refinement = add_parameter_file_command(
    *study, "refinement",
    "Refinement study: runs the scene and writes, besides the run's output, "
    "refinement.csv (one row per refinement cycle: errors of the "
    "refraction point, of the zone's centre line on the interface, L1 "
    "error of u against the exact two-valued field, dissipation error, "
    "observed rates), refinement_rates.csv (least-squares rates over the "
    "last half of the cycles) and refinement.png. The resolutions are the "
    "cycles of subsection Mesh refinement; the eps schedule that of "
    "subsection Nonlinear solver.",
    study_input, &continuum::parameter_documentation);

  // shearzone bench continuum | dem
  CLI::App *bench = app.add_subcommand("bench", "Benchmarks that print figures.");
  bench->require_subcommand(1);
  continuum::BenchOptions bench_continuum_options;
  CLI::App *bench_continuum = bench->add_subcommand(
    "continuum",
    "Error against run time and peak memory of the solver's strategies and "
    "of the peers found here (FreeFem++, Rheolef), one process each "
    "(bench.csv, bench.png).");
  bench_continuum
    ->add_option("SCENE", bench_continuum_options.scene,
                 "The scene (default: the installed default scene).");
  bench_continuum->add_option("--output", bench_continuum_options.output,
                              "The output directory.")
    ->capture_default_str();
  bench_continuum->add_flag("--quick", bench_continuum_options.quick,
                            "Fewer cases (a test of the pipeline).");
  add_set_option(*bench_continuum, bench_continuum_options.overrides);
  particles::BenchDemOptions bench_dem_options;
  CLI::App *bench_dem = bench->add_subcommand(
    "dem",
    "DEM speed in particle-steps/s of a dense sheared box, on one and two "
    "threads, against LAMMPS on the same system when found.");
  bench_dem->add_option("--sizes", bench_dem_options.sizes,
                        "Sphere counts, comma-separated.")
    ->capture_default_str()
    ->delimiter(',');
  bench_dem->add_option("--steps", bench_dem_options.steps,
                        "Timed steps per run.")
    ->capture_default_str();
  bench_dem->add_option("--repeat", bench_dem_options.repeat,
                        "Rounds, one after the other (the best of each is "
                        "reported).")
    ->capture_default_str();
  bench_dem->add_option("--lammps", bench_dem_options.lammps,
                        "The LAMMPS executable (default: the one found at "
                        "configure time).");
  bench_dem->add_option("--keep", bench_dem_options.keep,
                        "Keep the LAMMPS inputs and logs in this directory.");
  bench_dem->add_flag("--one-thread", bench_dem_options.one_thread,
                      "Time one thread only.");
  bench_dem->add_flag("--per-core", bench_dem_options.per_core,
                      "Also time one thread pinned to each of the first two "
                      "CPUs.");
  bench_dem->add_option("--pair-kernel", bench_dem_options.pair_kernel,
                        "The pair kernel.")
    ->capture_default_str()
    ->check(CLI::IsMember({"automatic", "generic", "avx2", "avx512"}));

  // shearzone dem
  ParameterFileInput dem_input;
  CLI::App *dem = add_parameter_file_command(
    app, "dem",
    "Particle (DEM) run of a scene: writes the output directory of "
    "Output/Directory (timeseries.csv, summary.json, snapshots, "
    "parameters.prm, log.txt).",
    dem_input, &particles::parameter_documentation);
  // or the analysis of a LAMMPS deck that ran (here or elsewhere)
  std::string dem_import;
  dem->get_option("FILE")->required(false);
  dem->add_option("--import-lammps", dem_import,
                  "Analyse the split-cylinder deck DIR that LAMMPS ran "
                  "(OUTPUT/lammps of a run with Run/Engine = lammps) into "
                  "the outputs of a native run, in Output/Directory of the "
                  "deck's shearzone.prm with --set (not DIR's own).")
    ->excludes(dem->get_option("FILE"));

  // shearzone calibrate
  calibration::CalibrateOptions calibrate_options;
  std::string evaluate_table;
  double evaluate_mu = 0.;
  std::vector<double> evaluate_I;
  CLI::App *calibrate = app.add_subcommand(
    "calibrate",
    "Plane-shear calibration campaign: runs the points not yet finished "
    "(continuing from checkpoints), then writes points.csv, checks.csv, "
    "fits.csv, mu_eff.csv and the plots. With --evaluate, asks the "
    "calibrated law of a table instead.");
  calibrate->add_option("FILE", calibrate_options.input.file,
                        "The campaign's parameter file.");
  calibrate->add_flag("--report", calibrate_options.report_only,
                      "Only write the tables from the points finished so "
                      "far.");
  calibrate
    ->add_option("--time-limit", calibrate_options.time_limit,
                 "Wall seconds, instead of the file's 'Time limit'.")
    ->check(CLI::NonNegativeNumber);
  add_set_option(*calibrate, calibrate_options.input.overrides);
  CLI::Option *evaluate =
    calibrate->add_option("--evaluate", evaluate_table,
                          "The calibration table (mu_eff.csv) to ask: prints "
                          "mu_eff(mu, I) of the law the table adopted for "
                          "the material, with its standard error.");
  CLI::Option *evaluate_mu_option =
    calibrate->add_option("--mu", evaluate_mu,
                          "With --evaluate: the material's microscopic "
                          "friction.");
  CLI::Option *evaluate_I_option =
    calibrate
      ->add_option("--inertial-number", evaluate_I,
                   "With --evaluate: inertial numbers (comma-separated; 0: "
                   "the quasi-static limit).")
      ->delimiter(',');
  evaluate_mu_option->needs(evaluate);
  evaluate_I_option->needs(evaluate);
  calibrate->footer(parameters_footer(&calibration::parameter_documentation));

  // shearzone validate
  validation::ValidateOptions validate_options;
  CLI::App *validate = app.add_subcommand(
    "validate",
    "Validation campaign: the DEM split-cylinder runs it declares beside "
    "each continuum model and Snell's law with the calibrated frictions. "
    "Computes what is missing (calibration points, DEM runs continuing "
    "from their checkpoints, continuum solves), then writes "
    "DIR/report/index.html, report.md and report.json.");
  validate->add_option("FILE", validate_options.input.file,
                       "The campaign's parameter file.")
    ->required();
  CLI::Option *plan_flag =
    validate->add_flag("--plan", validate_options.plan,
                       "Print every run the campaign needs, which exist and "
                       "the estimated cost of the rest; compute nothing.");
  validate->add_flag("--report", validate_options.report_only,
                     "Only regenerate the report from what exists.")
    ->excludes(plan_flag);
  validate->add_option("--jobs", validate_options.jobs,
                       "Runs at the same time, instead of the file's "
                       "Campaign/Jobs.")
    ->check(CLI::Range(1, 64));
  add_set_option(*validate, validate_options.input.overrides);
  validate->footer(parameters_footer(&validation::parameter_documentation));

  CLI::App *version = app.add_subcommand(
    "version", "Print the git revision of this build (as --version).");

  // a usage error: the message, the command's usage line, where the help is
  const auto usage_error = [&](const std::string &message,
                               const CLI::App &command) {
    if (root)
      {
        std::string name;
        for (const CLI::App *c = &command; c; c = c->get_parent())
          name = c->get_name() + (name.empty() ? "" : " " + name);
        std::cerr << "shearzone: " << message << "\n"
                  << CLI::Formatter().make_usage(&command, name)
                  << "Run '" << name << " --help' for every option"
                  << (command.get_option_no_throw("--set") ? " and parameter" : "")
                  << ".\n";
      }
    return static_cast<int>(bad_input);
  };
  try
    {
      app.parse(argc, argv);
    }
  catch (const CLI::CallForHelp &e)
    {
      if (root)
        app.exit(e);
      return success;
    }
  catch (const CLI::CallForAllHelp &e)
    {
      if (root)
        app.exit(e);
      return success;
    }
  catch (const CLI::CallForVersion &)
    {
      if (root)
        std::cout << revision() << std::endl;
      return success;
    }
  catch (const CLI::ParseError &e)
    {
      // the usage of the command that was named, else of shearzone
      CLI::App *named = &app;
      for (CLI::App *c = &app;;)
        {
          const std::vector<CLI::App *> subs = c->get_subcommands();
          if (subs.empty())
            break;
          named = c = subs.front();
        }
      return usage_error(e.what(), *named);
    }

  if (*version)
    {
      if (root)
        std::cout << revision() << std::endl;
      return success;
    }
  if (*run)
    return continuum::run_command(run_input, MPI_COMM_WORLD);
  if (*refinement)
    return continuum::study_command(study_input, MPI_COMM_WORLD);
  if (*bench_continuum)
    return continuum::bench_command(bench_continuum_options, MPI_COMM_WORLD);
  if (*bench_dem)
    return report_errors("bench dem", MPI_COMM_WORLD, [&]() {
      return particles::bench_command(bench_dem_options);
    });
  if (*dem)
    {
      if (!dem_import.empty())
        return particles::dem_import_command(dem_import, dem_input.overrides);
      if (dem_input.file.empty())
        return usage_error("FILE (or --import-lammps DIR) is required", *dem);
      return particles::dem_command(dem_input);
    }
  if (*validate)
    return report_errors("validate", MPI_COMM_WORLD, [&]() {
      return validation::validate_command(validate_options);
    });
  if (*calibrate)
    {
      if (*evaluate)
        {
          if (!calibrate_options.input.file.empty() ||
              calibrate_options.report_only ||
              calibrate_options.time_limit >= 0. ||
              !calibrate_options.input.overrides.empty())
            return usage_error("--evaluate takes no campaign FILE, --report, "
                               "--time-limit or --set",
                               *calibrate);
          if (!*evaluate_mu_option || evaluate_I.empty())
            return usage_error("--evaluate needs --mu M and "
                               "--inertial-number I",
                               *calibrate);
          return calibration::evaluate_command(evaluate_table, evaluate_mu,
                                               evaluate_I);
        }
      if (calibrate_options.input.file.empty())
        return usage_error("FILE is required (or --evaluate TABLE)",
                           *calibrate);
      return calibration::calibrate_command(calibrate_options);
    }
  return usage_error("no command", app);
}
