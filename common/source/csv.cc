// CSV tables with one precision policy.
#include <shearzone/common/csv.h>
#include <shearzone/common/files.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace shearzone
{
  namespace
  {
    std::string quoted(const std::string &s)
    {
      if (s.find_first_of(",\"\n\r") == std::string::npos)
        return s;
      std::string q = "\"";
      for (const char c : s)
        q += c == '"' ? std::string("\"\"") : std::string(1, c);
      return q + "\"";
    }
  } // namespace

  CsvWriter::CsvWriter(std::vector<std::string> columns_in)
    : columns(std::move(columns_in))
    , body(header(columns))
  {}

  std::string CsvWriter::header(const std::vector<std::string> &columns)
  {
    std::string text;
    for (std::size_t k = 0; k < columns.size(); ++k)
      text += (k ? "," : "") + quoted(columns[k]);
    return text + "\n";
  }

  std::string CsvWriter::line(const std::vector<CsvCell> &row)
  {
    std::string text;
    for (std::size_t k = 0; k < row.size(); ++k)
      {
        if (k)
          text += ',';
        if (const double *x = std::get_if<double>(&row[k]))
          text += format(*x);
        else if (const long long *i = std::get_if<long long>(&row[k]))
          text += std::to_string(*i);
        else
          text += quoted(std::get<std::string>(row[k]));
      }
    return text + '\n';
  }

  std::string CsvWriter::format(const double x)
  {
    if (std::isnan(x))
      return "nan";
    if (std::isinf(x))
      return x > 0 ? "inf" : "-inf";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.10g", x);
    return buffer;
  }

  void CsvWriter::add_row(const std::vector<CsvCell> &row)
  {
    if (row.size() != columns.size())
      throw std::invalid_argument("CSV row of " + std::to_string(row.size()) +
                                  " cells for " +
                                  std::to_string(columns.size()) + " columns");
    body += line(row);
    ++n_rows;
  }

  void CsvWriter::write(const std::string &file) const
  {
    write_file_atomically(file, body);
  }
} // namespace shearzone
