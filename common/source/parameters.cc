// Parameter files and --set overrides, read alike by every command.
#include <deal.II/base/exceptions.h>

#include <shearzone/common/parameters.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace shearzone
{
  using dealii::ParameterHandler;

  namespace
  {
    std::string trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t");
      if (b == std::string::npos)
        return "";
      const auto e = s.find_last_not_of(" \t");
      return s.substr(b, e - b + 1);
    }

    /// deal.II's message of an exception, without its file and line.
    std::string message_of(const dealii::ExceptionBase &e)
    {
      std::ostringstream info;
      e.print_info(info);
      return info.str();
    }

    void apply(ParameterHandler &prm,
               const ParameterOverride &o,
               const std::string &command)
    {
      std::string path;
      for (const std::string &s : o.sections)
        path += s + "/";
      path = path.empty() ? std::string("(top level)") :
                            path.substr(0, path.size() - 1);
      const auto fail = [&](const std::string &why) {
        throw InputError("--set '" + o.text + "': " + why + " Fix: give "
                         "SECTION/ENTRY=VALUE with an entry that `shearzone " +
                         command + " --help` lists (here subsection '" + path +
                         "', entry '" + o.entry + "').");
      };
      unsigned int entered = 0;
      try
        {
          for (const std::string &s : o.sections)
            {
              prm.enter_subsection(s);
              ++entered;
            }
          prm.set(o.entry, o.value);
        }
      catch (const ParameterHandler::ExcEntryUndeclared &)
        {
          for (; entered > 0; --entered)
            prm.leave_subsection();
          fail("there is no such entry.");
        }
      catch (const ParameterHandler::ExcValueDoesNotMatchPattern &e)
        {
          for (; entered > 0; --entered)
            prm.leave_subsection();
          std::string why = trim(message_of(e));
          for (char &c : why)
            if (c == '\n')
              c = ' ';
          throw InputError("--set '" + o.text + "': the value '" + o.value +
                           "' is not allowed for entry '" + o.entry +
                           "' of subsection '" + path + "' (" + why +
                           "). Fix: a value of the form `shearzone " +
                           command + " --help` gives for it.");
        }
      catch (const dealii::ExceptionBase &e)
        {
          for (; entered > 0; --entered)
            prm.leave_subsection();
          fail(trim(message_of(e)));
        }
      for (; entered > 0; --entered)
        prm.leave_subsection();
    }
  } // namespace

  ParameterOverride ParameterOverride::parse(const std::string &text)
  {
    ParameterOverride o;
    o.text = text;
    const auto eq = text.find('=');
    if (eq == std::string::npos)
      throw InputError("--set '" + text + "' has no '='. Fix: --set "
                       "SECTION/ENTRY=VALUE, e.g. --set "
                       "'Geometry/Interface angle=45'.");
    const std::string path = text.substr(0, eq);
    o.value = trim(text.substr(eq + 1));
    std::stringstream in(path);
    std::string part;
    std::vector<std::string> parts;
    while (std::getline(in, part, '/'))
      parts.push_back(trim(part));
    if (parts.empty() || parts.back().empty())
      throw InputError("--set '" + text + "' names no entry before '='. "
                       "Fix: --set SECTION/ENTRY=VALUE.");
    for (const std::string &p : parts)
      if (p.empty())
        throw InputError("--set '" + text + "' has an empty subsection name. "
                         "Fix: --set SECTION/ENTRY=VALUE, subsections "
                         "separated by one '/'.");
    o.entry = parts.back();
    parts.pop_back();
    o.sections = parts;
    return o;
  }

  void parse_parameter_input(const std::string &file_or_text,
                             ParameterHandler &prm,
                             const bool is_text,
                             const std::string &command,
                             const std::vector<std::string> &overrides)
  {
    // the overrides' syntax first: a typo there stops before any reading
    std::vector<ParameterOverride> parsed;
    for (const std::string &o : overrides)
      parsed.push_back(ParameterOverride::parse(o));
    try
      {
        if (is_text)
          prm.parse_input_from_string(file_or_text, "", false);
        else
          {
            std::ifstream in(file_or_text);
            if (!in)
              throw InputError("Cannot open the parameter file '" +
                               file_or_text + "'. Fix: give an existing file.");
            prm.parse_input(in, file_or_text, "", false);
          }
      }
    catch (const dealii::ExceptionBase &e)
      {
        std::string info = message_of(e);
        // Quote the offending line, which deal.II names only by number.
        const auto pos = info.find("Line <");
        if (pos != std::string::npos)
          {
            const unsigned int line = std::atoi(info.c_str() + pos + 6);
            std::istringstream all(is_text ? file_or_text : "");
            std::ifstream file;
            if (!is_text)
              file.open(file_or_text);
            std::istream &in = is_text ? static_cast<std::istream &>(all) :
                                         static_cast<std::istream &>(file);
            std::string l;
            for (unsigned int k = 0; k < line && std::getline(in, l); ++k)
              ;
            info += "    The line reads: '" + l + "'\n";
          }
        throw InputError("Error in the parameter file '" +
                         (is_text ? std::string("<text>") : file_or_text) +
                         "':\n" + info +
                         "Fix the entry named above; `shearzone " + command +
                         " --help` lists every parameter with its range.");
      }
    for (const ParameterOverride &o : parsed)
      apply(prm, o, command);
  }

  void require_parameter(const bool ok,
                         const std::string &section,
                         const std::string &entry,
                         const double value,
                         const std::string &allowed)
  {
    if (ok && std::isfinite(value))
      return;
    std::ostringstream msg;
    msg << "Parameter '" << entry << "' in subsection '" << section
        << "' has the value " << value << ", which is not allowed: it must "
        << allowed << ". Fix the entry 'set " << entry
        << " = ...' in 'subsection " << section << "'.";
    throw InputError(msg.str());
  }

  std::string parameter_listing(void (*declare)(ParameterHandler &))
  {
    std::ostringstream text;
    ParameterHandler prm;
    declare(prm);
    prm.print_parameters(text, ParameterHandler::PRM);
    return text.str();
  }
  std::vector<double> parse_number_list(const std::string &text,
                                        const std::string &section,
                                        const std::string &entry)
  {
    std::vector<double> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ','))
      {
        if (item.find_first_not_of(" \t") == std::string::npos)
          continue;
        char *end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        while (end && *end == ' ')
          ++end;
        if (end == item.c_str() || (end && *end != '\0') || !std::isfinite(v))
          throw InputError("Parameter '" + entry + "' in subsection '" +
                           section + "' holds '" + item +
                           "', which is not a number. Fix: a comma-"
                           "separated list of numbers.");
        out.push_back(v);
      }
    return out;
  }

} // namespace shearzone
