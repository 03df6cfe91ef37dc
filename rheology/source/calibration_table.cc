// The calibration table mu_eff.csv: one typed reader and writer.
#include <shearzone/common/csv.h>
#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/rheology/calibration_table.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace shearzone::rheology
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// The columns, in the order written. The covariance columns may be
    /// missing in a table that is read.
    const std::vector<std::string> &columns()
    {
      static const std::vector<std::string> c = {
        "mu",          "mu_eff",        "mu_eff_err",  "mu_eff_form",
        "mu_s",        "mu_s_err",      "mu_2",        "mu_2_err",
        "I_0",         "I_0_err",       "chi2_mu_i",   "power_mu_0",
        "power_mu_0_err", "power_a",    "power_a_err", "power_b",
        "power_b_err", "chi2_power",    "points",      "I_min",
        "I_max"};
      return c;
    }

    /// The upper triangle of a covariance: "00", "01", "02", "11", "12", "22".
    const std::vector<std::pair<int, int>> &triangle()
    {
      static const std::vector<std::pair<int, int>> t = {
        {0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
      return t;
    }

    /// The optional columns of the nonlocal amplitude, written last.
    const std::vector<std::string> &amplitude_columns()
    {
      static const std::vector<std::string> c = {
        "nonlocal_A", "nonlocal_A_err", "nonlocal_A_runs"};
      return c;
    }

    std::string covariance_column(const std::string &fit, const int i,
                                  const int j)
    {
      return fit + "_cov_" + std::to_string(i) + std::to_string(j);
    }

    /// The fields of one CSV line (no quoting: the table has none).
    std::vector<std::string> split(const std::string &line)
    {
      std::vector<std::string> out;
      std::string item;
      std::stringstream ss(line);
      while (std::getline(ss, item, ','))
        out.push_back(item);
      if (!line.empty() && line.back() == ',')
        out.emplace_back();
      return out;
    }

    /// The column of each name of a header line.
    std::map<std::string, std::size_t>
    column_index(const std::vector<std::string> &header)
    {
      std::map<std::string, std::size_t> index;
      for (std::size_t k = 0; k < header.size(); ++k)
        index[header[k]] = k;
      return index;
    }

    Covariance unknown_covariance()
    {
      Covariance c;
      for (auto &row : c)
        row.fill(nan);
      return c;
    }

    /// Linearised standard error of c_0 + c_1 g(theta) with gradient @p g.
    double propagate(const Covariance &c, const std::array<double, 3> &g)
    {
      double v = 0.;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          v += g[i] * c[i][j] * g[j];
      return std::sqrt(std::max(v, 0.));
    }
  } // namespace

  bool CalibratedMaterial::has_nonlocal_amplitude() const
  {
    return std::isfinite(nonlocal_amplitude);
  }

  FrictionLaw CalibratedMaterial::law() const
  {
    return form == LawForm::power_law ? FrictionLaw(power) : FrictionLaw(mu_i);
  }

  double CalibratedMaterial::mu_eff() const
  {
    return law().static_friction();
  }

  double CalibratedMaterial::mu_eff_error() const
  {
    return form == LawForm::power_law ? mu_0_error : mu_s_error;
  }

  double CalibratedMaterial::evaluate(const double I) const
  {
    return law().mu(I);
  }

  double CalibratedMaterial::standard_error(const double I) const
  {
    if (I == 0.)
      return mu_eff_error();
    if (form == LawForm::power_law)
      {
        // d/d(mu_0, a, b) of mu_0 + a I^b
        const double g = std::pow(I, power.b);
        return propagate(power_covariance, {1., g, power.a * g * std::log(I)});
      }
    if (std::isinf(I_0_error))
      return HUGE_VAL;
    // d/d(mu_s, mu_2 - mu_s, I_0) of mu_s + (mu_2 - mu_s) I / (I_0 + I)
    const double c1 = mu_i.mu_2 - mu_i.mu_s, q = I / (mu_i.I_0 + I);
    return propagate(mu_i_covariance, {1., q, -c1 * q / (mu_i.I_0 + I)});
  }

  double parse_calibrated_name(const std::string &text,
                               const std::string &section)
  {
    std::string name;
    for (const char c : text)
      if (c != ' ')
        name += c;
    char *end = nullptr;
    const double mu = name.rfind("mu=", 0) == 0 ?
                        std::strtod(name.c_str() + 3, &end) :
                        nan;
    if (!std::isfinite(mu) || !end || *end != '\0' || end == name.c_str() + 3)
      throw InputError("Parameter 'Calibrated material' in subsection '" +
                       section + "' is '" + text + "'. Fix: name a material "
                       "by its microscopic friction, as 'mu = 0.5'.");
    return mu;
  }

  CalibrationTable CalibrationTable::read(const std::string &file)
  {
    std::ifstream in(file);
    if (!in)
      throw InputError("The calibration table '" + file + "' cannot be read. "
                       "Fix: run `shearzone calibrate CAMPAIGN.prm`, or name "
                       "the mu_eff.csv it wrote.");
    CalibrationTable table;
    table.file = file;
    std::string line;
    if (!std::getline(in, line))
      throw InputError("The calibration table '" + file + "' is empty. Fix: "
                       "name the mu_eff.csv that `shearzone calibrate` "
                       "wrote.");
    const std::vector<std::string> header = split(line);
    const std::map<std::string, std::size_t> index = column_index(header);
    for (const std::string &c : columns())
      if (!index.count(c))
        throw InputError("The calibration table '" + file + "' has no "
                         "column '" + c + "' (line 1). Fix: name the "
                         "mu_eff.csv that `shearzone calibrate` writes, or "
                         "regenerate it with `shearzone calibrate "
                         "CAMPAIGN.prm --report`.");
    for (const std::string fit : {"mu_i", "power"})
      for (const auto &[i, j] : triangle())
        table.has_covariances =
          table.has_covariances && index.count(covariance_column(fit, i, j));

    unsigned int line_number = 1;
    while (std::getline(in, line))
      {
        ++line_number;
        if (line.empty())
          continue;
        const std::vector<std::string> row = split(line);
        const auto where = [&](const std::string &column) {
          return "'" + file + "', line " + std::to_string(line_number) +
                 ", column " + std::to_string(index.at(column) + 1) + " ('" +
                 column + "')";
        };
        if (row.size() != header.size())
          throw InputError("The calibration table '" + file + "', line " +
                           std::to_string(line_number) + ", has " +
                           std::to_string(row.size()) + " fields for " +
                           std::to_string(header.size()) + " columns. Fix: "
                           "regenerate it with `shearzone calibrate "
                           "CAMPAIGN.prm --report`.");
        const auto number = [&](const std::string &column) {
          const std::string &text = row[index.at(column)];
          errno = 0;
          char *end = nullptr;
          const double x = std::strtod(text.c_str(), &end);
          if (text.empty() || end != text.c_str() + text.size() ||
              std::isnan(x))
            throw InputError("The calibration table " + where(column) +
                             ": '" + text + "' is not a number. Fix: "
                             "regenerate the table with `shearzone calibrate "
                             "CAMPAIGN.prm --report`.");
          return x;
        };
        // a standard error: >= 0, infinite when the fit leaves the
        // parameter unconstrained
        const auto error = [&](const std::string &column) {
          const double x = number(column);
          if (!(x >= 0.))
            throw InputError("The calibration table " + where(column) +
                             ": '" + row[index.at(column)] + "' is not a "
                             "standard error (>= 0). Fix: regenerate the "
                             "table with `shearzone calibrate CAMPAIGN.prm "
                             "--report`.");
          return x;
        };
        const auto finite = [&](const std::string &column) {
          const double x = number(column);
          if (!std::isfinite(x))
            throw InputError("The calibration table " + where(column) +
                             ": '" + row[index.at(column)] + "' must be "
                             "finite. Fix: regenerate the table with "
                             "`shearzone calibrate CAMPAIGN.prm --report`.");
          return x;
        };
        CalibratedMaterial m;
        m.mu = finite("mu");
        const std::string form = row[index.at("mu_eff_form")];
        if (form == "power law")
          m.form = LawForm::power_law;
        else if (form == "mu(I)")
          m.form = LawForm::mu_i;
        else
          throw InputError("The calibration table " + where("mu_eff_form") +
                           ": '" + form + "' is not a law's form. Fix: "
                           "'mu(I)' or 'power law'.");
        m.mu_i.mu_s = finite("mu_s");
        m.mu_s_error = error("mu_s_err");
        m.mu_i.mu_2 = finite("mu_2");
        m.mu_2_error = error("mu_2_err");
        m.mu_i.I_0 = finite("I_0");
        m.I_0_error = error("I_0_err");
        m.chi2_mu_i = finite("chi2_mu_i");
        m.power.mu_0 = finite("power_mu_0");
        m.mu_0_error = error("power_mu_0_err");
        m.power.a = finite("power_a");
        m.a_error = error("power_a_err");
        m.power.b = finite("power_b");
        m.b_error = error("power_b_err");
        m.chi2_power = finite("chi2_power");
        const double points = finite("points");
        if (points < 0. || points != std::floor(points))
          throw InputError("The calibration table " + where("points") +
                           ": '" + row[index.at("points")] + "' is not a "
                           "count of points.");
        m.points = static_cast<int>(points);
        m.I_min = finite("I_min");
        m.I_max = finite("I_max");
        // mu_eff and its error are the adopted law's c_0: a table whose
        // columns disagree was edited by hand
        const double mu_eff = finite("mu_eff");
        if (std::fabs(mu_eff - m.mu_eff()) > 1e-9 * (1. + std::fabs(mu_eff)))
          throw InputError("The calibration table " + where("mu_eff") +
                           ": mu_eff = " + row[index.at("mu_eff")] +
                           " is not the quasi-static value of the adopted " +
                           form + " law (" + CsvWriter::format(m.mu_eff()) +
                           "). Fix: regenerate the table with `shearzone "
                           "calibrate CAMPAIGN.prm --report`.");
        m.mu_i_covariance = unknown_covariance();
        m.power_covariance = unknown_covariance();
        if (table.has_covariances)
          for (const std::string fit : {"mu_i", "power"})
            for (const auto &[i, j] : triangle())
              {
                Covariance &c =
                  fit == "mu_i" ? m.mu_i_covariance : m.power_covariance;
                c[i][j] = c[j][i] = number(covariance_column(fit, i, j));
              }
        // the nonlocal amplitude: empty cells (or no columns) where A
        // was not calibrated, else A > 0 and its standard error
        if (index.count("nonlocal_A") && !row[index.at("nonlocal_A")].empty())
          {
            for (const std::string &c : amplitude_columns())
              if (!index.count(c))
                throw InputError("The calibration table '" + file + "' has "
                                 "the column 'nonlocal_A' but not '" + c +
                                 "'. Fix: regenerate it with `shearzone "
                                 "calibrate CAMPAIGN.prm --report`.");
            m.nonlocal_amplitude = finite("nonlocal_A");
            if (!(m.nonlocal_amplitude > 0.))
              throw InputError("The calibration table " + where("nonlocal_A") +
                               ": '" + row[index.at("nonlocal_A")] + "' is not "
                               "an amplitude (> 0). Fix: regenerate the table "
                               "with `shearzone calibrate CAMPAIGN.prm "
                               "--report`.");
            m.nonlocal_amplitude_error = error("nonlocal_A_err");
            m.nonlocal_amplitude_runs = row[index.at("nonlocal_A_runs")];
          }
        table.materials.push_back(m);
      }
    return table;
  }

  std::string CalibrationTable::text() const
  {
    std::vector<std::string> header = columns();
    for (const std::string fit : {"mu_i", "power"})
      for (const auto &[i, j] : triangle())
        header.push_back(covariance_column(fit, i, j));
    for (const std::string &c : amplitude_columns())
      header.push_back(c);
    CsvWriter csv(header);
    for (const CalibratedMaterial &m : materials)
      {
        std::vector<CsvCell> row = {
          m.mu,         m.mu_eff(),     m.mu_eff_error(),
          std::string(form_name(m.form)),
          m.mu_i.mu_s,  m.mu_s_error,   m.mu_i.mu_2,
          m.mu_2_error, m.mu_i.I_0,     m.I_0_error,
          m.chi2_mu_i,  m.power.mu_0,   m.mu_0_error,
          m.power.a,    m.a_error,      m.power.b,
          m.b_error,    m.chi2_power,   static_cast<long long>(m.points),
          m.I_min,      m.I_max};
        for (const Covariance *c : {&m.mu_i_covariance, &m.power_covariance})
          for (const auto &[i, j] : triangle())
            row.push_back((*c)[i][j]);
        if (m.has_nonlocal_amplitude())
          row.insert(row.end(), {m.nonlocal_amplitude,
                                 m.nonlocal_amplitude_error,
                                 m.nonlocal_amplitude_runs});
        else
          row.insert(row.end(), {std::string(), std::string(), std::string()});
        csv.add_row(row);
      }
    return csv.text();
  }

  void CalibrationTable::write(const std::string &name) const
  {
    write_file_atomically(name, text());
  }

  const CalibratedMaterial &CalibrationTable::find(const double mu,
                                                   const std::string &who) const
  {
    std::ostringstream known;
    for (const CalibratedMaterial &m : materials)
      {
        if (std::fabs(m.mu - mu) <= 1e-9 * (1. + std::fabs(mu)))
          return m;
        known << (known.tellp() > 0 ? ", " : "") << m.mu;
      }
    throw InputError("The calibration table '" + file + "' has no material "
                     "of microscopic friction mu = " + CsvWriter::format(mu) +
                     " (asked by " + who + "); it has mu = " +
                     (known.str().empty() ? std::string("(none)") :
                                            known.str()) +
                     ". Fix: name one of these, or calibrate mu = " +
                     CsvWriter::format(mu) + ".");
  }

  void CalibrationTable::add_nonlocal_amplitudes(const std::string &fits)
  {
    std::ifstream in(fits);
    if (!in)
      throw InputError("The amplitude fits '" + fits + "' cannot be read. "
                       "Fix: run results/nonlocal-calibration/fit.py, or name "
                       "the amplitudes.csv it wrote.");
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> header = split(line);
    const std::map<std::string, std::size_t> index = column_index(header);
    for (const std::string c : {"run", "material", "A", "A_err"})
      if (!index.count(c))
        throw InputError("The amplitude fits '" + fits + "' have no column '" +
                         c + "' (line 1). Fix: the columns run, material, A, "
                         "A_err.");
    struct Fit
    {
      double A, error;
      std::string run;
    };
    std::map<double, std::vector<Fit>> by_mu;
    unsigned int line_number = 1;
    while (std::getline(in, line))
      {
        ++line_number;
        if (line.empty())
          continue;
        const std::vector<std::string> row = split(line);
        const std::string where =
          "The amplitude fits '" + fits + "', line " + std::to_string(line_number);
        if (row.size() != header.size())
          throw InputError(where + ", have " + std::to_string(row.size()) +
                           " fields for " + std::to_string(header.size()) +
                           " columns.");
        const auto number = [&](const std::string &column) {
          const std::string &text = row[index.at(column)];
          char *end = nullptr;
          const double x = std::strtod(text.c_str(), &end);
          if (text.empty() || end != text.c_str() + text.size() ||
              !std::isfinite(x))
            throw InputError(where + ", column '" + column + "': '" + text +
                             "' is not a finite number.");
          return x;
        };
        const Fit f{number("A"), number("A_err"), row[index.at("run")]};
        if (!(f.A > 0.) || !(f.error > 0.))
          throw InputError(where + ": A = " + row[index.at("A")] +
                           " +- " + row[index.at("A_err")] + ". Fix: A > 0 "
                           "with a standard error > 0.");
        const double mu =
          parse_calibrated_name(row[index.at("material")], where);
        by_mu[find(mu, where).mu].push_back(f);
      }
    for (CalibratedMaterial &m : materials)
      {
        const auto it = by_mu.find(m.mu);
        if (it == by_mu.end())
          continue;
        double sw = 0., swa = 0.;
        std::string runs;
        for (const Fit &f : it->second)
          {
            const double w = 1. / (f.error * f.error);
            sw += w;
            swa += w * f.A;
            runs += (runs.empty() ? "" : ";") + f.run;
          }
        const double mean = swa / sw;
        double chi2 = 0.;
        for (const Fit &f : it->second)
          chi2 += std::pow((f.A - mean) / f.error, 2);
        const std::size_t n = it->second.size();
        const double birge =
          n > 1 ? std::max(1., std::sqrt(chi2 / static_cast<double>(n - 1))) : 1.;
        m.nonlocal_amplitude = mean;
        m.nonlocal_amplitude_error = birge / std::sqrt(sw);
        m.nonlocal_amplitude_runs = runs;
      }
  }
} // namespace shearzone::rheology
