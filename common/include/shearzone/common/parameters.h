#pragma once
/**
 * @file parameters.h
 * Reading deal.II parameter files the same way in every command: the file
 * (or a text), then the command line's `--set SECTION/ENTRY=VALUE`
 * overrides, each validated like a line of the file; errors quote the
 * offending line and name the fix.
 */

#include <deal.II/base/parameter_handler.h>

#include <shearzone/common/errors.h>

#include <string>
#include <vector>

namespace shearzone
{
  /**
   * One `--set` override: "A/B/ENTRY=VALUE" sets ENTRY of subsection B of
   * subsection A to VALUE (the text after the first '='; it may itself
   * hold '=' and '/', as in `Material 1/Calibrated material=mu = 0`).
   */
  struct ParameterOverride
  {
    /// the subsections, outermost first (empty for a top-level entry)
    std::vector<std::string> sections;
    /// the entry's name
    std::string entry;
    /// the value, as it would stand in the file
    std::string value;
    /// the override as given
    std::string text;

    /// Parse "A/B/ENTRY=VALUE"; throws InputError naming the problem.
    static ParameterOverride parse(const std::string &text);
  };

  /**
   * Parse a parameter file (or, if @p is_text, the text itself) into
   * @p prm, whose entries are declared, then apply @p overrides in order.
   * A malformed line, an unknown entry or a value outside its pattern,
   * in the file or in an override, throws InputError quoting the line (or
   * the override) and pointing to `shearzone COMMAND --help`.
   */
  void parse_parameter_input(const std::string &file_or_text,
                             dealii::ParameterHandler &prm,
                             bool is_text,
                             const std::string &command,
                             const std::vector<std::string> &overrides = {});

  /**
   * Throw InputError unless @p ok and @p value is finite: the message names
   * the entry, its subsection, the value, what is @p allowed, and the fix.
   */
  void require_parameter(bool ok,
                         const std::string &section,
                         const std::string &entry,
                         double value,
                         const std::string &allowed);

  /**
   * The numbers of a comma-separated list (empty items skipped); throws
   * InputError naming @p entry of @p section and the item that is not a
   * number.
   */
  std::vector<double> parse_number_list(const std::string &text,
                                        const std::string &section,
                                        const std::string &entry);

  /**
   * Every entry @p declare declares, with its documentation and default,
   * as a parameter file (the end of a command's --help).
   */
  std::string parameter_listing(void (*declare)(dealii::ParameterHandler &));
} // namespace shearzone
