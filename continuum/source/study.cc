// `shearzone study refinement FILE.prm`: refinement studies.
#include <deal.II/base/mpi.h>

#include <shearzone/continuum/output.h>
#include <shearzone/common/csv.h>
#include <shearzone/continuum/run.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace shearzone::continuum
{
  using nlohmann::json;

  namespace
  {
    /// Error columns of refinement.csv: name and key in a cycle's errors.
    const std::vector<std::pair<std::string, std::string>> error_columns = {
      {"refraction_point_error", "refraction_point_over_R"},
      {"largest_shear_rate_point_error", "largest_shear_rate_point_over_R"},
      {"zero_crossing_error", "zero_crossing_over_R"},
      {"u_l1_error", "u_l1"},
      {"dissipation_error", "dissipation_relative"}};

    double value_or_nan(const json &j, const std::string &key)
    {
      return j.contains(key) && j[key].is_number() ? j[key].get<double>() :
                                                      std::nan("");
    }

  } // namespace

  std::string refinement_table(const json &summary)
  {
    std::vector<std::string> header = {
      "cycle",           "cells",         "dofs",
      "min_cell_size",   "newton_iterations", "cycle_seconds",
      "cumulative_seconds", "phi1_deg",   "phi2_deg",
      "phi1_error_deg",  "phi2_error_deg"};
    for (const auto &column : error_columns)
      header.push_back(column.first);
    for (const auto &column : error_columns)
      header.push_back("rate_" + column.first);
    CsvWriter csv(header);
    double cumulative = 0.;
    const json *previous = nullptr;
    const std::string key =
      errors_key(summary["rheology"].get<std::string>() == "quasi-static");
    for (const json &c : summary["cycles"])
      {
        cumulative += c["wall_seconds"].get<double>();
        const json e = c.value(key, json::object());
        std::vector<CsvCell> row = {
          c["cycle"].get<long long>(),
          c["cells"].get<long long>(),
          c["dofs"].get<long long>(),
          c["min_cell_size"].get<double>(),
          c["newton_iterations"].get<long long>(),
          c["wall_seconds"].get<double>(),
          cumulative,
          value_or_nan(c, "phi1_deg"),
          value_or_nan(c, "phi2_deg"),
          value_or_nan(e, "phi1_deg"),
          value_or_nan(e, "phi2_deg")};
        for (const auto &[name, name_key] : error_columns)
          row.push_back(std::abs(value_or_nan(e, name_key)));
        // the observed rate from the cycle before (none for the first)
        for (const auto &[name, name_key] : error_columns)
          if (previous)
            {
              const double e0 =
                std::abs(value_or_nan(previous->value(key, json::object()),
                                      name_key));
              const double e1 = std::abs(value_or_nan(e, name_key));
              const double h0 = (*previous)["min_cell_size"].get<double>();
              const double h1 = c["min_cell_size"].get<double>();
              row.push_back(std::log(e0 / e1) / std::log(h0 / h1));
            }
          else
            row.push_back(std::string());
        csv.add_row(row);
        previous = &c;
      }
    return csv.text();
  }

  std::string fitted_rates(const json &summary)
  {
    const json &cycles = summary["cycles"];
    const std::size_t n = cycles.size();
    // the last half of the cycles, at least three
    const std::size_t first = n >= 6 ? n / 2 : (n > 3 ? n - 3 : 0);
    const std::string key =
      errors_key(summary["rheology"].get<std::string>() == "quasi-static");
    // the least-squares slope of log(error) against log(h) over the cycles
    // first_cycle to last_cycle
    CsvWriter csv({"quantity", "first_cycle", "last_cycle", "points",
                   "fitted_rate", "finest_error"});
    for (const auto &[name, name_key] : error_columns)
      {
        double sx = 0., sy = 0., sxx = 0., sxy = 0., last = std::nan("");
        unsigned int m = 0;
        for (std::size_t k = first; k < n; ++k)
          {
            const double e = std::abs(
              value_or_nan(cycles[k].value(key, json::object()), name_key));
            const double h = cycles[k]["min_cell_size"].get<double>();
            last = e;
            if (!(e > 0.) || !std::isfinite(e) || !(h > 0.))
              continue;
            const double x = std::log(h), y = std::log(e);
            sx += x, sy += y, sxx += x * x, sxy += x * y, ++m;
          }
        const double d = m * sxx - sx * sx;
        const double rate =
          m >= 2 && d > 0. ? (m * sxy - sx * sy) / d : std::nan("");
        csv.add_row({name, static_cast<long long>(first),
                     static_cast<long long>(n ? n - 1 : 0),
                     static_cast<long long>(m), rate, last});
      }
    return csv.text();
  }

  int study_command(const ParameterFileInput &input, MPI_Comm comm)
  {
    return run_reporting_errors(
      "study refinement", input, comm,
      [](const std::string &dir, const json &summary) {
        const std::string table = refinement_table(summary),
                          rates = fitted_rates(summary);
        write_file_atomically(dir + "/refinement.csv", table);
        write_file_atomically(dir + "/refinement_rates.csv", rates);
        std::cout << "refinement study:\n"
                  << table << "fitted rates:\n"
                  << rates;
        draw_with_script("plot_refinement.py", dir);
      });
  }
} // namespace shearzone::continuum
