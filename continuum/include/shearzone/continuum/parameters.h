#pragma once
/**
 * @file parameters.h
 * Parameters of a continuum run. Each group declares and parses its own
 * subsection of a deal.II parameter file; RunParameters gathers them and
 * checks the combinations before any computation starts.
 */

#include <deal.II/base/parameter_handler.h>

#include <shearzone/common/parameters.h>
#include <shearzone/rheology/mu_i.h>

#include <string>
#include <vector>

namespace shearzone::continuum
{
  /// subsection Geometry
  struct GeometryParameters
  {
    /// disk radius R (m)
    double radius = 1.;
    /// interface angle alpha (degrees), 0 <= alpha < 90
    double interface_angle_deg = 30.;
    /// signed interface offset c from the axis (m), |c| < R
    double interface_offset = 0.;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Material 1, subsection Material 2
  struct MaterialParameters
  {
    /// the friction law of the material: the mu(I) law of the entries, or
    /// a calibrated material's adopted form (mu(I) or power law)
    rheology::FrictionLaw law;
    /// grain diameter d (m)
    double grain_diameter = 1e-3;
    /// grain density rho_s (kg/m^3)
    double grain_density = 2500.;
    /// the calibrated material ("mu = 0.5": the microscopic friction of the
    /// DEM calibration), empty if the frictions are given directly
    std::string calibrated;
    /// the nonlocal amplitude A (Rheology/Model = nonlocal): the
    /// cooperativity length is A d
    double nonlocal_amplitude = 0.48;
    /// true if Nonlocal amplitude was left empty for a calibrated material:
    /// A is then the calibration table's
    bool amplitude_from_table = false;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm, const std::string &section);
    /**
     * Take the law from the calibration table @p table (mu_eff.csv of
     * `shearzone calibrate`, read by rheology::CalibrationTable): the row
     * of the microscopic friction named by @p calibrated; with
     * @p quasi_static mu_s = the table's quasi-static mu_eff, otherwise the
     * form the table adopted for that material (the mu(I) law, or the
     * power law mu_0 + a I^b). With amplitude_from_table, A is the
     * table's nonlocal_A. Throws InputError naming @p section if the
     * table or the row is missing, the law is not constrained, or the
     * nonlocal model (@p nonlocal) needs an A the table does not have.
     */
    void apply_calibration(const std::string &table, bool quasi_static,
                           bool nonlocal, const std::string &section);
    void check(const std::string &section) const;
  };

  /// subsection Rheology and subsection Loading
  struct LoadingParameters
  {
    /// true: mu = mu_s (rate independent); false: the full mu(I) law
    /// (locally, or in the nonlocal model's local fluidity)
    bool quasi_static = true;
    /// true: the nonlocal granular fluidity model (nonlocal.h)
    bool nonlocal = false;
    /// Rheology/Model as written: quasi-static, mu(I) or nonlocal
    std::string model_name() const
    {
      return nonlocal ? "nonlocal" : quasi_static ? "quasi-static" : "mu(I)";
    }
    /// confining pressure p (Pa)
    double pressure = 1e3;
    /// relative wall speed V (m/s): u = +V/2 on y > 0, -V/2 on y < 0
    double wall_speed = 1e-2;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Nonlinear solver
  struct SolverParameters
  {
    /// first regularisation eps of the continuation, in units of V/R
    double initial_regularisation = 10.;
    /// last regularisation eps, in units of V/R
    double final_regularisation = 1e-4;
    /// factor between consecutive eps of the continuation, in (0, 1)
    double regularisation_reduction = 0.1;
    /// Newton stops when the decrement lambda^2/2 falls below this times
    /// the dissipation scale p mu_max V R
    double tolerance = 1e-5;
    /// the same for the intermediate eps and the coarser meshes, whose
    /// solutions only start the next solve
    double intermediate_tolerance = 1e-3;
    /// Newton iterations allowed per continuation step
    unsigned int max_iterations = 60;
    /// Armijo sufficient-decrease constant of the line search
    double armijo = 1e-4;
    /// the line search gives up below this step length
    double min_step = 1e-10;
    /// "primal-dual" (Chan-Golub-Mulet) or "primal" Newton
    std::string newton_variant = "primal-dual";
    /// "direct" (MUMPS) or "cg-amg" (CG with BoomerAMG)
    std::string linear_solver = "direct";

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Nonlocal model: the nonlocal model's solver
  struct NonlocalParameters
  {
    /// the continuation's first cooperativity length (units of R): every
    /// material's A d / R scaled so that the largest is this (or not at
    /// all where it is larger already)
    double initial_length = 0.05;
    /// the rate continuation's first kappa = d sqrt(rho_s / p) V / R (every
    /// material's scaled so that the largest is this, or not at all where
    /// it is larger already)
    double initial_rate_scale = 0.01;
    /// the factor between consecutive amplitudes of the continuation
    double amplitude_reduction = 0.5;
    /// Newton's relative tolerance (nonlocal.h, solve_newton)
    double tolerance = 1e-8;
    /// the regularisations (units of V/R for the floor; dimensionless)
    double fluidity_floor = 1e-6, stress_regularisation = 1e-6,
           friction_smoothing = 1e-4;
    /// the fractions of cells refined and coarsened per adaptive cycle
    double refine_fraction = 0.3, coarsen_fraction = 0.03;
    /// the adaptive continuation: cells where g matters refined to at
    /// most this many cooperative lengths A d of the next step (0: off)
    double continuation_cell_size = 0.;
    /// the finest level the adaptive continuation refines to
    unsigned int continuation_max_level = 12;
    /// Newton's linear solver: "direct" (MUMPS) or "gmres-amg"
    std::string linear_solver = "direct";

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Mesh refinement
  struct RefinementParameters
  {
    /// target cell size of the generated coarse mesh, in units of R
    double coarse_cell_size = 0.125;
    /// generate the coarse mesh as triangles split into three
    /// quadrilaterals each, instead of recombined quadrilaterals
    bool subdivided_triangles = false;
    /// global refinements of the coarse mesh before the first solve
    unsigned int initial_refinements = 0;
    /// refinement cycles after the first solve (at least)
    unsigned int adaptive_cycles = 4;
    /// more cycles, up to this total, while the estimated angle
    /// uncertainty exceeds target_angle_accuracy
    unsigned int maximum_cycles = 8;
    /// target of the estimated angle uncertainty (degrees); 0: exactly
    /// adaptive_cycles cycles
    double target_angle_accuracy = 0.05;
    /// what phi1, phi2 and the refraction point are reported from (and
    /// what the target's estimate follows): "extrapolated centre line"
    /// (Richardson extrapolation to zero cell size of the zone's centre
    /// line on the interface, from the last two cycles), "centre line" (the
    /// last cycle's centre line) or "largest shear rate" (the paper's
    /// definition on the last cycle's mesh)
    std::string refraction_point_estimate = "extrapolated centre line";
    /// refine every cell in each cycle instead of the zone (studies)
    bool uniform = false;
    /// a cell belongs to the zone if u varies over it by more than this
    /// fraction of V
    double zone_threshold = 0.15;
    /// layers of cells around the zone refined with it (room to move)
    unsigned int buffer_layers = 1;
    /// degree p of the Lagrange elements Q_p for u
    unsigned int polynomial_degree = 2;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Output
  struct OutputParameters
  {
    /// output directory; written atomically (staged, then renamed)
    std::string directory = "output";
    /// write VTU/PVTU fields
    bool write_fields = true;
    /// write a PNG of the shear-rate map (needs Python 3 with matplotlib)
    bool write_image = true;
    /// points per axis of the regular grid over [-R, R]^2 sampled into
    /// grid.csv; 0: no grid.csv
    unsigned int sample_grid_points = 0;
    /// the stations of summary.json's zone widths (fractions of each
    /// segment of the centre line from the refraction point)
    std::vector<double> stations{0.25, 0.5, 0.75};
    /// print Newton iterations (1) or only continuation steps (0)
    unsigned int verbosity = 1;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// All parameters of `shearzone run`.
  struct RunParameters
  {
    GeometryParameters geometry;
    MaterialParameters material[2];
    /// subsection Calibration: the table of calibrated materials
    std::string calibration_table = "results/calibration/mu_eff.csv";
    LoadingParameters loading;
    SolverParameters solver;
    NonlocalParameters nonlocal;
    RefinementParameters refinement;
    OutputParameters output;

    /// Declare every subsection.
    static void declare(dealii::ParameterHandler &prm);
    /// Read the values from a ParameterHandler that has parsed its input.
    void parse(dealii::ParameterHandler &prm);
    /// Check each value and their combinations; throws InputError.
    void check() const;

    /// Dissipation potential of material m (0 or 1) under these loads.
    rheology::DissipationPotential potential(unsigned int m) const;
  };

  /**
   * Parse a parameter file (or, if @p is_text, the text itself) and the
   * `--set` @p overrides into @p params, with @p prm holding every
   * declared entry afterwards. Throws InputError naming the problem;
   * nothing is computed or written.
   */
  void read_parameters(const std::string &file_or_text,
                       dealii::ParameterHandler &prm,
                       RunParameters &params,
                       bool is_text = false,
                       const std::vector<std::string> &overrides = {});
} // namespace shearzone::continuum
