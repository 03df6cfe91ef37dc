#pragma once
/**
 * @file csv.h
 * The one way the project writes a CSV table: a header line with the
 * column names, then one line per row, no comment lines. Numbers are
 * written with 10 significant digits (%.10g): enough for every measured
 * quantity, and tables that diff cleanly between runs. Non-finite numbers
 * are written as "nan", "inf" or "-inf" (Python's float() and numpy read
 * them). Text cells are quoted when they hold a comma, a quote or a line
 * break (RFC 4180).
 */

#include <cstddef>
#include <string>
#include <variant>
#include <vector>

namespace shearzone
{
  /// One cell: a number, an integer or a text.
  using CsvCell = std::variant<double, long long, std::string>;

  /// A CSV table built in memory and written atomically.
  class CsvWriter
  {
  public:
    /// A table with these columns.
    explicit CsvWriter(std::vector<std::string> columns);

    /// Add a row; throws std::invalid_argument unless it has one cell per
    /// column.
    void add_row(const std::vector<CsvCell> &row);

    /// Rows so far.
    std::size_t size() const { return n_rows; }

    /// The table's text.
    const std::string &text() const { return body; }

    /// Write the table to @p file atomically; throws OutputError.
    void write(const std::string &file) const;

    /// A number as the table writes it.
    static std::string format(double x);

    /// One line of cells as the table writes it (with its line break), for
    /// a table that is appended to as a run goes.
    static std::string line(const std::vector<CsvCell> &cells);

    /// The header line of these columns (with its line break).
    static std::string header(const std::vector<std::string> &columns);

  private:
    std::vector<std::string> columns;
    std::string body;
    std::size_t n_rows = 0;
  };
} // namespace shearzone
