#include <deal.II/base/exceptions.h>

#include <shearzone/continuum/output.h>
#include <shearzone/continuum/parameters.h>
#include <shearzone/rheology/calibration_table.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace shearzone::continuum
{
  using dealii::ParameterHandler;
  using dealii::Patterns::Anything;
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;

  void GeometryParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Geometry");
    prm.declare_entry("Radius", "1", Double(), "Disk radius R (m), > 0.");
    prm.declare_entry("Interface angle",
                      "30",
                      Double(),
                      "Angle alpha between the normal of the cut plane and "
                      "the material interface (degrees), 0 <= alpha < 90.");
    prm.declare_entry("Interface offset",
                      "0",
                      Double(),
                      "Signed offset c of the interface from the axis along "
                      "its normal n = (cos alpha, -sin alpha) (m), |c| < R.");
    prm.leave_subsection();
  }

  void GeometryParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Geometry");
    radius = prm.get_double("Radius");
    interface_angle_deg = prm.get_double("Interface angle");
    interface_offset = prm.get_double("Interface offset");
    prm.leave_subsection();
  }

  void GeometryParameters::check() const
  {
    require_parameter(radius > 0., "Geometry", "Radius", radius, "be > 0 (m)");
    require_parameter(interface_angle_deg >= 0. && interface_angle_deg < 90.,
            "Geometry",
            "Interface angle",
            interface_angle_deg,
            "lie in [0, 90) degrees");
    std::ostringstream range;
    range << "satisfy |offset| < Radius = " << radius << " (m)";
    require_parameter(std::abs(interface_offset) < radius,
            "Geometry",
            "Interface offset",
            interface_offset,
            range.str());
  }

  void MaterialParameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("Static friction",
                      "0.38",
                      Double(),
                      "Quasi-static effective friction mu_s (dimensionless), "
                      "0 < mu_s <= 10. Material 1 is the one holding the cut point A.");
    prm.declare_entry("Friction increment",
                      "0.26",
                      Double(),
                      "mu_2 - mu_s of the mu(I) law (dimensionless), in [0, 10]; "
                      "used only when Rheology/Model = mu(I).");
    prm.declare_entry("Reference inertial number",
                      "0.279",
                      Double(),
                      "I_0 of the mu(I) law (dimensionless), in (0, 1000].");
    prm.declare_entry("Calibrated material",
                      "",
                      Anything(),
                      "A material of the DEM calibration, named by its "
                      "microscopic friction: 'mu = 0.5'. Its frictions then "
                      "come from the table of subsection Calibration "
                      "(quasi-static: mu_s = the table's mu_eff; mu(I): the "
                      "law the table adopted for that material, the mu(I) "
                      "law or the power law mu_0 + a I^b), and Static "
                      "friction, "
                      "Friction increment and Reference inertial number "
                      "must be left unset. Empty: the frictions below.");
    prm.declare_entry("Grain diameter", "1e-3", Double(), "d (m), > 0.");
    prm.declare_entry("Nonlocal amplitude",
                      "",
                      Anything(),
                      "A of the nonlocal granular fluidity model "
                      "(dimensionless), in (0, 100]; the cooperativity "
                      "length is A d. Used only when Rheology/Model = "
                      "nonlocal. Empty: a Calibrated material's A from the "
                      "calibration table (column nonlocal_A, written by "
                      "`shearzone calibrate` from the Campaign/Nonlocal "
                      "amplitudes fits), otherwise 0.48 (Henann and "
                      "Kamrin's glass beads).");
    prm.declare_entry("Grain density",
                      "2500",
                      Double(),
                      "Density rho_s of the grain material (kg/m^3), > 0.");
  }

  void MaterialParameters::parse(ParameterHandler &prm, const std::string &s)
  {
    prm.enter_subsection(s);
    rheology::MuI mu_i;
    mu_i.mu_s = prm.get_double("Static friction");
    mu_i.mu_2 = mu_i.mu_s + prm.get_double("Friction increment");
    mu_i.I_0 = prm.get_double("Reference inertial number");
    law = mu_i;
    grain_diameter = prm.get_double("Grain diameter");
    grain_density = prm.get_double("Grain density");
    calibrated = prm.get("Calibrated material");
    const std::string amplitude = prm.get("Nonlocal amplitude");
    amplitude_from_table = amplitude.empty() && !calibrated.empty();
    if (amplitude.empty())
      nonlocal_amplitude = 0.48;
    else
      {
        const std::vector<double> a =
          parse_number_list(amplitude, s, "Nonlocal amplitude");
        if (a.size() != 1)
          throw InputError("Parameter 'Nonlocal amplitude' in subsection '" +
                           s + "' is '" + amplitude + "'. Fix: one number "
                           "in (0, 100], or empty (the calibration table's "
                           "A for a calibrated material).");
        nonlocal_amplitude = a[0];
      }
    if (!calibrated.empty())
      for (const auto &[entry, default_value] :
           {std::pair<const char *, const char *>{"Static friction", "0.38"},
            {"Friction increment", "0.26"},
            {"Reference inertial number", "0.279"}})
        if (prm.get(entry) != default_value)
          throw InputError("Subsection '" + s + "' names the calibrated "
                           "material '" + calibrated + "' and also sets '" +
                           entry + "'. Fix: give one of them: the calibrated "
                           "material takes its frictions from the table.");
    prm.leave_subsection();
  }

  void MaterialParameters::apply_calibration(const std::string &table,
                                             const bool quasi_static,
                                             const bool nonlocal,
                                             const std::string &section)
  {
    const double mu = rheology::parse_calibrated_name(calibrated, section);
    const rheology::CalibrationTable t =
      rheology::CalibrationTable::read(table);
    const rheology::CalibratedMaterial &row =
      t.find(mu, "'Calibrated material' in subsection '" + section + "'");
    if (amplitude_from_table && row.has_nonlocal_amplitude())
      nonlocal_amplitude = row.nonlocal_amplitude;
    else if (amplitude_from_table && nonlocal)
      throw InputError("Parameter 'Nonlocal amplitude' in subsection '" +
                       section + "' is empty, and the calibration table '" +
                       table + "' has no nonlocal amplitude for '" +
                       calibrated + "'. Fix: set Nonlocal amplitude, or "
                       "pool the amplitude fits into the table with "
                       "`shearzone calibrate CAMPAIGN.prm --report` and "
                       "Campaign/Nonlocal amplitudes.");
    if (quasi_static)
      {
        rheology::MuI mu_i = law.mu_i;
        mu_i.mu_s = row.mu_eff();
        mu_i.mu_2 = mu_i.mu_s;
        law = mu_i;
        return;
      }
    if (row.form == rheology::LawForm::mu_i &&
        (!std::isfinite(row.mu_i.I_0) || !std::isfinite(row.I_0_error) ||
         row.mu_i.I_0 > 1e2))
      throw InputError("The calibration table '" + table + "' has no "
                       "constrained I_0 for '" + calibrated + "' (I_0 = " +
                       std::to_string(row.mu_i.I_0) + "): the measured "
                       "points do not fix the mu(I) law. Fix: Rheology/Model "
                       "= quasi-static, or calibrate at more inertial "
                       "numbers.");
    law = row.law();
  }

  void MaterialParameters::check(const std::string &s) const
  {
    // effective frictions of granular materials lie below 1; the bound
    // keeps the solver's scales (p mu V R) meaningful
    const double max_friction = 10.;
    if (law.form == rheology::LawForm::power_law)
      {
        const rheology::PowerLaw &pl = law.power;
        const std::string from =
          " (the calibrated power law of '" + calibrated + "')";
        require_parameter(pl.mu_0 > 0. && pl.mu_0 <= max_friction, s,
                          "Calibrated material", pl.mu_0,
                          "give mu_0 in (0, 10]" + from);
        require_parameter(pl.a >= 0. && pl.a <= max_friction, s,
                          "Calibrated material", pl.a,
                          "give a in [0, 10]" + from);
        require_parameter(pl.b > 0. && pl.b <= 10., s, "Calibrated material",
                          pl.b, "give b in (0, 10]" + from);
      }
    else
      {
        const rheology::MuI &mi = law.mu_i;
        require_parameter(mi.mu_s > 0. && mi.mu_s <= max_friction, s,
                          "Static friction", mi.mu_s, "lie in (0, 10]");
        require_parameter(mi.mu_2 >= mi.mu_s &&
                            mi.mu_2 - mi.mu_s <= max_friction,
                          s,
                          "Friction increment",
                          mi.mu_2 - mi.mu_s,
                          "lie in [0, 10]");
        require_parameter(mi.I_0 > 0. && mi.I_0 <= 1e3, s,
                          "Reference inertial number", mi.I_0,
                          "lie in (0, 1000]");
      }
    require_parameter(grain_diameter > 0., s, "Grain diameter", grain_diameter,
            "be > 0 (m)");
    require_parameter(grain_density > 0., s, "Grain density", grain_density,
            "be > 0 (kg/m^3)");
    require_parameter(nonlocal_amplitude > 0. && nonlocal_amplitude <= 100., s,
                      "Nonlocal amplitude", nonlocal_amplitude,
                      "lie in (0, 100]");
  }

  void LoadingParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Rheology");
    prm.declare_entry("Model",
                      "quasi-static",
                      Selection("quasi-static|mu(I)|nonlocal"),
                      "quasi-static: mu = mu_s, independent of the shear "
                      "rate; mu(I): mu_s + (mu_2 - mu_s)/(I_0/I + 1) with "
                      "I = gamma_dot d / sqrt(p / rho_s) (a calibrated "
                      "material: its adopted law of I); nonlocal: the "
                      "nonlocal granular fluidity model with that local "
                      "law and each material's Nonlocal amplitude "
                      "(continuum/README.md, 'The nonlocal model'; its "
                      "solver: subsection Nonlocal model).");
    prm.leave_subsection();
    prm.enter_subsection("Loading");
    prm.declare_entry("Pressure", "1000", Double(), "Pressure p (Pa), > 0.");
    prm.declare_entry("Wall speed",
                      "0.01",
                      Double(),
                      "Relative speed V of the wall halves (m/s), > 0: "
                      "u = +V/2 on y > 0 and -V/2 on y < 0.");
    prm.leave_subsection();
  }

  void LoadingParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Rheology");
    quasi_static = prm.get("Model") == "quasi-static";
    nonlocal = prm.get("Model") == "nonlocal";
    prm.leave_subsection();
    prm.enter_subsection("Loading");
    pressure = prm.get_double("Pressure");
    wall_speed = prm.get_double("Wall speed");
    prm.leave_subsection();
  }

  void LoadingParameters::check() const
  {
    require_parameter(pressure > 0., "Loading", "Pressure", pressure, "be > 0 (Pa)");
    require_parameter(wall_speed > 0., "Loading", "Wall speed", wall_speed,
            "be > 0 (m/s)");
  }

  void SolverParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Nonlinear solver");
    prm.declare_entry("Initial regularisation",
                      "10",
                      Double(),
                      "First eps of the continuation (units of V/R), > 0. "
                      "The shear rate is regularised as "
                      "sqrt(|grad u|^2 + eps^2).");
    prm.declare_entry("Final regularisation",
                      "1e-4",
                      Double(),
                      "Last eps of the continuation (units of V/R), > 0 and "
                      "<= Initial regularisation.");
    prm.declare_entry("Regularisation reduction",
                      "0.1",
                      Double(),
                      "Factor between consecutive eps, in (0, 1).");
    prm.declare_entry("Tolerance",
                      "1e-5",
                      Double(),
                      "Newton stops when the decrement lambda^2/2 (the "
                      "predicted decrease of the dissipation) is below this "
                      "times p mu_max V R; > 0.");
    prm.declare_entry("Intermediate tolerance",
                      "1e-3",
                      Double(),
                      "Tolerance of the intermediate eps of the continuation, "
                      "whose solutions only start the next eps (every mesh's "
                      "solve at the final eps goes to Tolerance); "
                      ">= Tolerance.");
    prm.declare_entry("Maximum Newton iterations",
                      "60",
                      Integer(1),
                      "Newton iterations allowed per continuation step.");
    prm.declare_entry("Armijo constant",
                      "1e-4",
                      Double(),
                      "Sufficient-decrease constant of the backtracking line "
                      "search, in (0, 0.5).");
    prm.declare_entry("Minimum step length",
                      "1e-10",
                      Double(),
                      "The line search reports failure below this step, in "
                      "(0, 1).");
    prm.declare_entry("Newton variant",
                      "primal-dual",
                      Selection("primal-dual|primal"),
                      "primal: Newton on the Euler-Lagrange equations; "
                      "primal-dual: the tangent uses a dual variable "
                      "w ~ grad u / s updated by its own Newton step "
                      "(Chan, Golub, Mulet 1999), which needs far fewer "
                      "iterations when eps is small. Both use the same "
                      "residual and line search on the dissipation.");
    prm.declare_entry("Linear solver",
                      "direct",
                      Selection("direct|cg-amg"),
                      "direct: MUMPS; cg-amg: CG preconditioned by BoomerAMG.");
    prm.leave_subsection();
  }

  void SolverParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Nonlinear solver");
    initial_regularisation = prm.get_double("Initial regularisation");
    final_regularisation = prm.get_double("Final regularisation");
    regularisation_reduction = prm.get_double("Regularisation reduction");
    tolerance = prm.get_double("Tolerance");
    intermediate_tolerance = prm.get_double("Intermediate tolerance");
    max_iterations = prm.get_integer("Maximum Newton iterations");
    armijo = prm.get_double("Armijo constant");
    min_step = prm.get_double("Minimum step length");
    linear_solver = prm.get("Linear solver");
    newton_variant = prm.get("Newton variant");
    prm.leave_subsection();
  }

  void SolverParameters::check() const
  {
    const std::string s = "Nonlinear solver";
    require_parameter(initial_regularisation > 0., s, "Initial regularisation",
            initial_regularisation, "be > 0 (units of V/R)");
    require_parameter(final_regularisation > 0. &&
              final_regularisation <= initial_regularisation,
            s, "Final regularisation", final_regularisation,
            "be > 0 and <= Initial regularisation (units of V/R)");
    require_parameter(regularisation_reduction > 0. && regularisation_reduction < 1.,
            s, "Regularisation reduction", regularisation_reduction,
            "lie in (0, 1)");
    require_parameter(tolerance > 0., s, "Tolerance", tolerance, "be > 0");
    require_parameter(intermediate_tolerance >= tolerance, s, "Intermediate tolerance",
            intermediate_tolerance, "be >= Tolerance");
    require_parameter(armijo > 0. && armijo < 0.5, s, "Armijo constant", armijo,
            "lie in (0, 0.5)");
    require_parameter(min_step > 0. && min_step < 1., s, "Minimum step length",
            min_step, "lie in (0, 1)");
  }

  void NonlocalParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Nonlocal model");
    prm.declare_entry("Initial length",
                      "0.05",
                      Double(),
                      "The continuation in the amplitude starts with every "
                      "material's A d scaled so that the largest A d is this "
                      "(units of R; none where A d / R is larger), and "
                      "divides it by 1 / Amplitude reduction per step; in "
                      "(0, 10].");
    prm.declare_entry("Initial rate scale",
                      "0.01",
                      Double(),
                      "After the continuation in the amplitude, one in the "
                      "rate scale kappa = d sqrt(rho_s / p) V / R (the "
                      "walls' inertial number over R / d) starts with every "
                      "material's kappa scaled so that the largest is this "
                      "(none where it is larger) and reduces it by the "
                      "same factor per step: slow flow, where mu is close "
                      "to mu_s in the zone, is reached from faster flow; "
                      "in (0, 10].");
    prm.declare_entry("Amplitude reduction", "0.5", Double(),
                      "Factor between consecutive amplitudes (and rate "
                      "scales) of the continuations, in (0, 1); a failed "
                      "step is retried at half its length on the "
                      "logarithmic scale.");
    prm.declare_entry("Tolerance", "1e-8", Double(),
                      "Newton stops when the largest update of g (relative "
                      "to its largest value) and of psi (relative to its "
                      "range) fall below this, or the residual's norm "
                      "below 1e-3 of it; in (0, 1e-2].");
    prm.declare_entry("Fluidity floor", "1e-6", Double(),
                      "delta of the floored fluidity g^ = delta + (g + "
                      "sqrt(g^2 + delta^2)) / 2 in the stress equation "
                      "(units of V/R), in (0, 1e-2].");
    prm.declare_entry("Stress regularisation", "1e-6", Double(),
                      "eps of mu = sqrt(|tau|^2 + eps^2), in (0, 1e-2].");
    prm.declare_entry("Friction smoothing", "1e-4", Double(),
                      "eta of |mu - mu_s| and (mu - mu_s)_+ smoothed over "
                      "eta, in (0, 1e-2].");
    prm.declare_entry("Refine fraction", "0.3", Double(),
                      "Fraction of the cells refined per adaptive cycle, "
                      "those where Kelly's estimators of psi and g (each "
                      "over its largest) are largest; in (0, 1). Mesh "
                      "refinement/Strategy = uniform refines every cell.");
    prm.declare_entry("Coarsen fraction", "0.03", Double(),
                      "Fraction of the cells coarsened per adaptive cycle, "
                      "in [0, 1 - Refine fraction).");
    prm.declare_entry("Continuation cell size", "0", Double(),
                      "The adaptive continuation: after each converged step "
                      "of the continuations, the cells where the fluidity "
                      "is not negligible (above 1e-2 of its mean over the "
                      "disk) and larger than this many cooperative lengths "
                      "A d of the next step are refined (cell size: "
                      "diameter / sqrt 2), and the step solved again on the "
                      "refined mesh; 0: the continuations run on the "
                      "initial mesh. Small d / R needs it (about 2); in [0, "
                      "100].");
    prm.declare_entry("Continuation maximum level", "12", Integer(0, 30),
                      "The finest refinement level of the coarse mesh's "
                      "cells the adaptive continuation refines to (the "
                      "adaptive cycles then refine up to one level more "
                      "per cycle from the finest level reached).");
    prm.declare_entry("Linear solver", "direct", Selection("direct|gmres-amg"),
                      "Newton's linear systems: direct, MUMPS's LU; "
                      "gmres-amg, GMRES preconditioned by the block "
                      "Gauss-Seidel of the stress-function and fluidity "
                      "blocks (PETSc's field split), each block by one "
                      "V-cycle of BoomerAMG (results/nonlocal-bench "
                      "measures both).");
    prm.leave_subsection();
  }

  void NonlocalParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Nonlocal model");
    initial_length = prm.get_double("Initial length");
    initial_rate_scale = prm.get_double("Initial rate scale");
    amplitude_reduction = prm.get_double("Amplitude reduction");
    tolerance = prm.get_double("Tolerance");
    fluidity_floor = prm.get_double("Fluidity floor");
    stress_regularisation = prm.get_double("Stress regularisation");
    friction_smoothing = prm.get_double("Friction smoothing");
    refine_fraction = prm.get_double("Refine fraction");
    coarsen_fraction = prm.get_double("Coarsen fraction");
    continuation_cell_size = prm.get_double("Continuation cell size");
    continuation_max_level = prm.get_integer("Continuation maximum level");
    linear_solver = prm.get("Linear solver");
    prm.leave_subsection();
  }

  void NonlocalParameters::check() const
  {
    const std::string s = "Nonlocal model";
    require_parameter(initial_length > 0. && initial_length <= 10., s,
                      "Initial length", initial_length,
                      "lie in (0, 10] (units of R)");
    require_parameter(initial_rate_scale > 0. && initial_rate_scale <= 10., s,
                      "Initial rate scale", initial_rate_scale, "lie in (0, 10]");
    require_parameter(amplitude_reduction > 0. && amplitude_reduction < 1., s,
                      "Amplitude reduction", amplitude_reduction,
                      "lie in (0, 1)");
    require_parameter(tolerance > 0. && tolerance <= 1e-2, s, "Tolerance",
                      tolerance, "lie in (0, 1e-2]");
    for (const auto &[entry, value] :
         {std::pair<const char *, double>{"Fluidity floor", fluidity_floor},
          {"Stress regularisation", stress_regularisation},
          {"Friction smoothing", friction_smoothing}})
      require_parameter(value > 0. && value <= 1e-2, s, entry, value,
                        "lie in (0, 1e-2]");
    require_parameter(refine_fraction > 0. && refine_fraction < 1., s,
                      "Refine fraction", refine_fraction, "lie in (0, 1)");
    require_parameter(coarsen_fraction >= 0. &&
                        coarsen_fraction < 1. - refine_fraction,
                      s, "Coarsen fraction", coarsen_fraction,
                      "lie in [0, 1 - Refine fraction)");
    require_parameter(continuation_cell_size >= 0. && continuation_cell_size <= 100.,
                      s, "Continuation cell size", continuation_cell_size,
                      "lie in [0, 100] (0: no refinement in the continuation)");
  }

  void RefinementParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Mesh refinement");
    prm.declare_entry("Coarse cell size",
                      "0.125",
                      Double(),
                      "Target cell size of the generated coarse mesh (units "
                      "of R), in (0, 1]. The rigid blocks stay at this size "
                      "(after Initial refinements); it must resolve the "
                      "thinnest material region with well-shaped cells "
                      "(continuum/README.md, 'Initial mesh').");
    prm.declare_entry("Coarse mesh",
                      "quadrilaterals",
                      Selection("quadrilaterals|subdivided triangles"),
                      "quadrilaterals: gmsh's frontal triangulation "
                      "recombined into quadrilaterals; subdivided triangles: "
                      "each triangle split into three quadrilaterals turned "
                      "by 120 degrees against each other (see "
                      "continuum/README.md, 'Initial mesh').");
    prm.declare_entry("Initial refinements",
                      "0",
                      Integer(0, 12),
                      "Global refinements of the coarse mesh before the "
                      "first solve.");
    prm.declare_entry("Adaptive cycles",
                      "4",
                      Integer(0, 20),
                      "Refinement cycles after the continuation on the "
                      "initial mesh; each refines the shear zone by one "
                      "level (every cell with Strategy = uniform).");
    prm.declare_entry("Maximum cycles",
                      "8",
                      Integer(0, 20),
                      "After Adaptive cycles, refine further, up to this "
                      "many cycles in all, while the estimated uncertainty "
                      "of phi1, phi2 exceeds Target angle accuracy; >= "
                      "Adaptive cycles.");
    prm.declare_entry("Target angle accuracy",
                      "0.05",
                      Double(),
                      "Target of the estimated uncertainty of phi1 and phi2 "
                      "(degrees), >= 0: the change of the reported angles "
                      "(see Refraction point estimate) since the previous "
                      "cycle; for the largest shear rate also their "
                      "difference from the centre line's. 0: exactly "
                      "Adaptive cycles. A run that ends above the target "
                      "says so.");
    prm.declare_entry("Refraction point estimate",
                      "extrapolated centre line",
                      Selection("extrapolated centre line|centre line|"
                                "largest shear rate"),
                      "What phi1, phi2 and the refraction point are "
                      "reported from. extrapolated centre line: the point "
                      "where u changes sign on the interface, extrapolated "
                      "to zero cell size from the last two cycles "
                      "(Richardson, first order in the finest cell size); "
                      "centre line: that point on the last mesh; largest "
                      "shear rate: the paper's definition on the last mesh. "
                      "summary.json has all three (see continuum/README.md, "
                      "'Which refraction point').");
    prm.declare_entry("Strategy",
                      "adaptive",
                      Selection("adaptive|uniform"),
                      "adaptive: each cycle refines the zone and its buffer "
                      "and coarsens the rest; uniform: each cycle refines "
                      "every cell (for refinement studies).");
    prm.declare_entry("Zone threshold",
                      "0.15",
                      Double(),
                      "A cell belongs to the zone when u varies over it by "
                      "more than this fraction of V; in (0, 1).");
    prm.declare_entry("Buffer layers",
                      "1",
                      Integer(0, 10),
                      "Layers of cells around the zone refined with it, so "
                      "that the zone can still move on the finer mesh.");
    prm.declare_entry("Polynomial degree",
                      "2",
                      Integer(1, 4),
                      "Degree p of the continuous Lagrange elements Q_p for "
                      "u, 1 to 4. Higher degrees narrow the discrete zone "
                      "at a given cell size (see results/continuum-bench).");
    prm.leave_subsection();
  }

  void RefinementParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Mesh refinement");
    coarse_cell_size = prm.get_double("Coarse cell size");
    subdivided_triangles = prm.get("Coarse mesh") == "subdivided triangles";
    initial_refinements = prm.get_integer("Initial refinements");
    adaptive_cycles = prm.get_integer("Adaptive cycles");
    maximum_cycles = prm.get_integer("Maximum cycles");
    target_angle_accuracy = prm.get_double("Target angle accuracy");
    refraction_point_estimate = prm.get("Refraction point estimate");
    uniform = prm.get("Strategy") == "uniform";
    zone_threshold = prm.get_double("Zone threshold");
    buffer_layers = prm.get_integer("Buffer layers");
    polynomial_degree = prm.get_integer("Polynomial degree");
    prm.leave_subsection();
  }

  void RefinementParameters::check() const
  {
    const std::string s = "Mesh refinement";
    require_parameter(coarse_cell_size > 0. && coarse_cell_size <= 1., s,
            "Coarse cell size", coarse_cell_size, "lie in (0, 1] (units of R)");
    require_parameter(zone_threshold > 0. && zone_threshold < 1., s, "Zone threshold",
            zone_threshold, "lie in (0, 1)");
    require_parameter(target_angle_accuracy >= 0., s, "Target angle accuracy",
            target_angle_accuracy, "be >= 0 (degrees; 0 switches it off)");
    require_parameter(maximum_cycles >= adaptive_cycles, s, "Maximum cycles",
            maximum_cycles,
            "be at least Adaptive cycles (" + std::to_string(adaptive_cycles) +
              ")");
  }

  void OutputParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    prm.declare_entry("Directory",
                      "output",
                      dealii::Patterns::DirectoryName(),
                      "Output directory. It is staged as DIRECTORY.partial "
                      "and renamed when the run has succeeded; an existing "
                      "DIRECTORY is kept as DIRECTORY.previous.");
    prm.declare_entry("Write fields", "true", Bool(),
                      "Write VTU/PVTU fields for ParaView.");
    prm.declare_entry("Write image", "true", Bool(),
                      "Write shear_rate.png (Python 3 with matplotlib).");
    prm.declare_entry("Sample grid points", "0", Integer(0),
                      "Points per axis of a regular grid over the square "
                      "[-R, R]^2 on which the solution is sampled into "
                      "grid.csv (0: no grid.csv), 0 or 2 to 10001 (see "
                      "continuum/README.md, 'Outputs').");
    prm.declare_entry("Zone width stations", "0.25, 0.5, 0.75", Anything(),
                      "Stations of summary.json's zone_width_over_d: "
                      "fractions, each in (0, 1), of each segment of the "
                      "centre line A -> P -> B from the refraction point P "
                      "(as the validation report's Stations).");
    prm.declare_entry("Verbosity", "1", Integer(0, 2),
                      "0: continuation steps only; 1: Newton iterations; "
                      "2: line-search details.");
    prm.leave_subsection();
  }

  void OutputParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    directory = prm.get("Directory");
    write_fields = prm.get_bool("Write fields");
    write_image = prm.get_bool("Write image");
    sample_grid_points = prm.get_integer("Sample grid points");
    verbosity = prm.get_integer("Verbosity");
    stations = parse_number_list(prm.get("Zone width stations"), "Output",
                                 "Zone width stations");
    prm.leave_subsection();
  }

  void OutputParameters::check() const
  {
    output_directory_name(directory);
    // one point per axis has no spacing; the upper bound keeps the table
    // (n^2 rows) within memory
    require_parameter(sample_grid_points == 0 ||
                        (sample_grid_points >= 2 && sample_grid_points <= 10001),
                      "Output", "Sample grid points", sample_grid_points,
                      "be 0 (no grid.csv) or between 2 and 10001");
    if (stations.empty())
      throw InputError("Parameter 'Zone width stations' in subsection "
                       "'Output' is empty. Fix: e.g. '0.25, 0.5, 0.75'.");
    for (const double f : stations)
      require_parameter(f > 0. && f < 1., "Output", "Zone width stations", f,
                        "list fractions in (0, 1)");
  }

  void RunParameters::declare(ParameterHandler &prm)
  {
    GeometryParameters::declare(prm);
    for (const char *s : {"Material 1", "Material 2"})
      {
        prm.enter_subsection(s);
        MaterialParameters::declare(prm);
        prm.leave_subsection();
      }
    prm.enter_subsection("Calibration");
    prm.declare_entry("Table",
                      "results/calibration/mu_eff.csv",
                      Anything(),
                      "The table of calibrated materials (mu_eff.csv of "
                      "`shearzone calibrate`), read when a material names "
                      "a 'Calibrated material'; relative to the working "
                      "directory.");
    prm.leave_subsection();
    LoadingParameters::declare(prm);
    SolverParameters::declare(prm);
    NonlocalParameters::declare(prm);
    RefinementParameters::declare(prm);
    OutputParameters::declare(prm);
  }

  void RunParameters::parse(ParameterHandler &prm)
  {
    geometry.parse(prm);
    material[0].parse(prm, "Material 1");
    material[1].parse(prm, "Material 2");
    loading.parse(prm);
    prm.enter_subsection("Calibration");
    calibration_table = prm.get("Table");
    prm.leave_subsection();
    for (unsigned int m = 0; m < 2; ++m)
      if (!material[m].calibrated.empty())
        material[m].apply_calibration(calibration_table, loading.quasi_static,
                                      loading.nonlocal,
                                      m == 0 ? "Material 1" : "Material 2");
    solver.parse(prm);
    nonlocal.parse(prm);
    refinement.parse(prm);
    output.parse(prm);
  }

  void RunParameters::check() const
  {
    geometry.check();
    material[0].check("Material 1");
    material[1].check("Material 2");
    loading.check();
    solver.check();
    nonlocal.check();
    refinement.check();
    if (loading.nonlocal)
      for (unsigned int m = 0; m < 2; ++m)
        {
          const rheology::FrictionLaw &law = material[m].law;
          const bool rate_dependent =
            law.form == rheology::LawForm::power_law ?
              law.power.a > 0. :
              law.mu_i.mu_2 > law.mu_i.mu_s;
          require_parameter(rate_dependent, m == 0 ? "Material 1" : "Material 2",
                            "Friction increment",
                            law.form == rheology::LawForm::power_law ?
                              law.power.a :
                              law.mu_i.mu_2 - law.mu_i.mu_s,
                            "be > 0 with Rheology/Model = nonlocal (the local "
                            "fluidity inverts the rate-dependent law)");
        }
    output.check();
  }

  rheology::DissipationPotential RunParameters::potential(unsigned int m) const
  {
    const MaterialParameters &mat = material[m];
    const double k =
      loading.quasi_static ?
        0. :
        mat.grain_diameter * std::sqrt(mat.grain_density / loading.pressure);
    return rheology::DissipationPotential(mat.law, k);
  }

  void read_parameters(const std::string &file_or_text,
                       ParameterHandler &prm,
                       RunParameters &params,
                       const bool is_text,
                       const std::vector<std::string> &overrides)
  {
    RunParameters::declare(prm);
    parse_parameter_input(file_or_text, prm, is_text, "run", overrides);
    params.parse(prm);
    params.check();
  }
} // namespace shearzone::continuum
