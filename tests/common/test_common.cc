// The common library: CSV tables, --set overrides, the terminal's log,
// staged directories, child processes without a shell, the hash.
#include <deal.II/base/parameter_handler.h>

#include <shearzone/common/csv.h>
#include <shearzone/common/files.h>
#include <shearzone/common/hash.h>
#include <shearzone/common/log.h>
#include <shearzone/common/parameters.h>
#include <shearzone/common/process.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace shearzone;
namespace fs = std::filesystem;

namespace
{
  std::string slurp(const std::string &file)
  {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// A fresh directory under the system's temporary directory.
  std::string scratch(const std::string &name)
  {
    const fs::path p = fs::temp_directory_path() / ("shearzone-common-" + name);
    for (const std::string suffix : {"", ".partial", ".previous"})
      fs::remove_all(p.string() + suffix);
    return p.string();
  }

  /// A handler with a top-level entry, a subsection and a nested one.
  void declare(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("Top", "1", dealii::Patterns::Integer(0));
    prm.enter_subsection("Material 1");
    prm.declare_entry("Static friction", "0.38", dealii::Patterns::Double());
    prm.declare_entry("Calibrated material", "", dealii::Patterns::Anything());
    prm.enter_subsection("Inner");
    prm.declare_entry("Path", "a", dealii::Patterns::Anything());
    prm.leave_subsection();
    prm.leave_subsection();
  }

  /// The InputError message of @p f, or "" if it throws none.
  template <typename F>
  std::string input_error(F f)
  {
    try
      {
        f();
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace

TEST(Csv, HeaderRowsAndOnePrecision)
{
  CsvWriter csv({"name", "x", "n"});
  csv.add_row({std::string("plain"), 0.1 + 0.2, 3LL});
  csv.add_row({std::string("a,b \"q\""), std::nan(""), -7LL});
  csv.add_row({std::string(""), -HUGE_VAL, 0LL});
  csv.add_row({std::string("big"), 6.02214076e23, 1LL});
  EXPECT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv.text(), "name,x,n\n"
                        "plain,0.3,3\n"
                        "\"a,b \"\"q\"\"\",nan,-7\n"
                        ",-inf,0\n"
                        "big,6.02214076e+23,1\n");
  // 10 significant digits
  EXPECT_EQ(CsvWriter::format(1. / 3.), "0.3333333333");
  EXPECT_EQ(CsvWriter::format(123456789012.), "1.23456789e+11");
  EXPECT_THROW(csv.add_row({1.}), std::invalid_argument);
}

TEST(Csv, WrittenAtomically)
{
  const std::string dir = scratch("csv");
  fs::create_directories(dir);
  CsvWriter csv({"a"});
  csv.add_row({1.5});
  csv.write(dir + "/t.csv");
  EXPECT_EQ(slurp(dir + "/t.csv"), "a\n1.5\n");
  EXPECT_FALSE(fs::exists(dir + "/t.csv.tmp"));
  EXPECT_THROW(csv.write(dir + "/no-such-dir/t.csv"), OutputError);
}

TEST(Overrides, ParsedAtTheFirstEqualsSign)
{
  const ParameterOverride o =
    ParameterOverride::parse("Material 1/Calibrated material=mu = 0");
  EXPECT_EQ(o.sections, std::vector<std::string>{"Material 1"});
  EXPECT_EQ(o.entry, "Calibrated material");
  EXPECT_EQ(o.value, "mu = 0");
  const ParameterOverride nested =
    ParameterOverride::parse(" Material 1 / Inner / Path = x/y ");
  EXPECT_EQ(nested.sections,
            (std::vector<std::string>{"Material 1", "Inner"}));
  EXPECT_EQ(nested.entry, "Path");
  EXPECT_EQ(nested.value, "x/y");
  EXPECT_TRUE(ParameterOverride::parse("Top=2").sections.empty());
  EXPECT_NE(input_error([] { ParameterOverride::parse("Geometry/Radius"); })
              .find("has no '='"),
            std::string::npos);
  EXPECT_NE(input_error([] { ParameterOverride::parse("Geometry//Radius=1"); })
              .find("empty subsection"),
            std::string::npos);
  EXPECT_NE(input_error([] { ParameterOverride::parse("=1"); })
              .find("names no entry"),
            std::string::npos);
}

TEST(Overrides, AppliedAfterTheFileAndValidatedLikeIt)
{
  const std::string file =
    "set Top = 4\nsubsection Material 1\n  set Static friction = 0.2\nend\n";
  dealii::ParameterHandler prm;
  declare(prm);
  parse_parameter_input(file, prm, true, "run",
                        {"Material 1/Static friction=0.5", "Top=7",
                         "Material 1/Inner/Path=b/c",
                         "Material 1/Calibrated material=mu = 0"});
  EXPECT_EQ(prm.get_integer("Top"), 7);
  prm.enter_subsection("Material 1");
  EXPECT_EQ(prm.get_double("Static friction"), 0.5);
  EXPECT_EQ(prm.get("Calibrated material"), "mu = 0");
  prm.enter_subsection("Inner");
  EXPECT_EQ(prm.get("Path"), "b/c");
  prm.leave_subsection();
  prm.leave_subsection();
  // the complete parameters record the override
  std::ostringstream out;
  prm.print_parameters(out, dealii::ParameterHandler::PRM);
  EXPECT_NE(out.str().find("set Static friction     = 0.5"), std::string::npos)
    << out.str();

  const auto refused = [&](const std::string &o) {
    dealii::ParameterHandler fresh;
    declare(fresh);
    return input_error(
      [&] { parse_parameter_input(file, fresh, true, "run", {o}); });
  };
  const std::string unknown = refused("Material 1/Static frictio=1");
  EXPECT_NE(unknown.find("--set 'Material 1/Static frictio=1'"),
            std::string::npos) << unknown;
  EXPECT_NE(unknown.find("no such entry"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("shearzone run --help"), std::string::npos);
  EXPECT_NE(refused("Material 2/Static friction=1").find("no such entry"),
            std::string::npos);
  const std::string pattern = refused("Top=-1");
  EXPECT_NE(pattern.find("the value '-1' is not allowed for entry 'Top'"),
            std::string::npos) << pattern;
  EXPECT_NE(refused("Material 1/Static friction=abc").find("'abc'"),
            std::string::npos);
}

TEST(Overrides, FileErrorsQuoteTheLine)
{
  dealii::ParameterHandler prm;
  declare(prm);
  const std::string e = input_error([&] {
    parse_parameter_input("set Top = 1\nset Bottom = 2\n", prm, true, "dem");
  });
  EXPECT_NE(e.find("The line reads: 'set Bottom = 2'"), std::string::npos) << e;
  EXPECT_NE(e.find("shearzone dem --help"), std::string::npos) << e;
  dealii::ParameterHandler other;
  declare(other);
  EXPECT_NE(input_error([&] {
              parse_parameter_input("/no/such/file.prm", other, false, "run");
            }).find("Cannot open the parameter file"),
            std::string::npos);
}

TEST(Parameters, RangeErrorsNameEntryValueAndFix)
{
  const std::string e = input_error([] {
    require_parameter(1e300 <= 10., "Material 1", "Static friction", 1e300,
                      "lie in (0, 10]");
  });
  EXPECT_NE(e.find("Parameter 'Static friction' in subsection 'Material 1' "
                   "has the value 1e+300, which is not allowed: it must lie "
                   "in (0, 10]"),
            std::string::npos) << e;
  EXPECT_EQ(input_error([] { require_parameter(true, "A", "B", -3., ""); }),
            "");
  EXPECT_NE(input_error([] {
              require_parameter(true, "A", "B", std::nan(""), "be finite");
            }),
            "");
}

TEST(Parameters, ListingHasEveryEntryWithItsDefault)
{
  const std::string text = parameter_listing(&declare);
  EXPECT_NE(text.find("set Top = 1"), std::string::npos) << text;
  EXPECT_NE(text.find("subsection Inner"), std::string::npos) << text;
  EXPECT_NE(text.find("set Static friction"), std::string::npos) << text;
}

TEST(Log, OutputDirectoriesGetWhatTheTerminalShowed)
{
  const std::string dir = scratch("log");
  std::ostringstream terminal;
  std::streambuf *const saved = std::cout.rdbuf(terminal.rdbuf());
  {
    const TerminalLog log;
    ASSERT_TRUE(TerminalLog::active());
    std::cout << "before the directory" << std::endl;
    std::cout << "progress 10 %\rprogress 100 %\n";
    StagedDirectory staged(dir, MPI_COMM_SELF);
    std::cout << "inside" << std::endl;
    std::cerr << "a warning" << std::endl;
    staged.commit();
    std::cout << "after the commit" << std::endl;
  }
  std::cout.rdbuf(saved);
  EXPECT_FALSE(TerminalLog::active());
  // the terminal saw everything, the log each line as last shown
  EXPECT_NE(terminal.str().find("progress 10 %\rprogress 100 %"),
            std::string::npos);
  EXPECT_EQ(slurp(dir + "/log.txt"), "before the directory\nprogress 100 %\n"
                                     "inside\na warning\nafter the commit\n");
  EXPECT_FALSE(fs::exists(dir + ".partial"));
}

TEST(StagedDirectory, CommitKeepsThePreviousAndPartialCanBeKept)
{
  const std::string dir = scratch("staged");
  {
    StagedDirectory first(dir, MPI_COMM_SELF);
    write_file_atomically(first.path() + "/a.txt", "1");
    EXPECT_EQ(first.path(), dir + ".partial");
    EXPECT_FALSE(fs::exists(dir));
    first.commit();
  }
  {
    StagedDirectory second(dir, MPI_COMM_SELF);
    write_file_atomically(second.path() + "/a.txt", "2");
    second.commit();
  }
  EXPECT_EQ(slurp(dir + "/a.txt"), "2");
  EXPECT_EQ(slurp(dir + ".previous/a.txt"), "1");
  // an interrupted run's staging directory: kept when continued
  fs::create_directories(dir + ".partial");
  write_file_atomically(dir + ".partial/snapshot.h5", "x");
  {
    StagedDirectory continued(dir, MPI_COMM_SELF, true);
    EXPECT_TRUE(fs::exists(continued.path() + "/snapshot.h5"));
  }
  {
    StagedDirectory fresh(dir, MPI_COMM_SELF);
    EXPECT_FALSE(fs::exists(fresh.path() + "/snapshot.h5"));
  }
  EXPECT_THROW(StagedDirectory("..", MPI_COMM_SELF), InputError);
  EXPECT_THROW(StagedDirectory("/", MPI_COMM_SELF), InputError);
}

TEST(Process, ArgumentsReachTheChildAsTheyAreWithoutAShell)
{
  const std::string dir = scratch("process");
  fs::create_directories(dir);
  const std::string log = dir + "/log.txt";
  // a shell would split, expand and substitute these
  const ProcessResult r =
    run_process({"printf", "%s|", "a b", "$HOME", "`true`", "*"}, log);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(slurp(log), "a b|$HOME|`true`|*|");
  EXPECT_EQ(run_process({"sh", "-c", "exit 7"}, log).exit_code, 7);
  EXPECT_EQ(run_process({"sh", "-c", "kill -9 $$"}, log).exit_code, 128 + 9);
  // -1 when spawned directly, 127 through GNU time (which measures memory)
  const int missing = run_process({"no-such-program-of-shearzone"}, log).exit_code;
  EXPECT_TRUE(missing == -1 || missing == 127) << missing;
  EXPECT_GE(r.wall_seconds, 0.);
}

TEST(Process, EnvironmentAndDirectoryOfTheChild)
{
  const std::string dir = scratch("process-env");
  fs::create_directories(dir + "/inner");
  setenv("OMPI_SHEARZONE_TEST", "1", 1);
  setenv("SHEARZONE_KEPT", "yes", 1);
  ProcessOptions o;
  o.unset_prefixes = {"OMPI_"};
  o.set = {"SHEARZONE_SET=2", "SHEARZONE_KEPT=replaced"};
  o.working_directory = dir + "/inner";
  const std::string log = dir + "/env.txt";
  ASSERT_TRUE(run_process({"sh", "-c",
                           "echo \"[$OMPI_SHEARZONE_TEST][$SHEARZONE_SET]"
                           "[$SHEARZONE_KEPT]\"; pwd"},
                          log, o)
                .ok());
  EXPECT_EQ(slurp(log), "[][2][replaced]\n" +
                          fs::canonical(dir + "/inner").string() + "\n");
  unsetenv("OMPI_SHEARZONE_TEST");
  unsetenv("SHEARZONE_KEPT");
}

// The values of an independent implementation (Python's integers) with the
// project's basis: the checkpoints and point directories written so far
// keep their hashes.
TEST(Hash, KeepsTheProjectsValues)
{
  EXPECT_EQ(fnv1a(""), 1469598103934665603ull);
  EXPECT_EQ(fnv1a("shearzone"), 18410481784242078294ull);
  EXPECT_EQ(fnv1a("split cylinder 0.5"), 5203471509912851072ull);
  // piece by piece as at once
  EXPECT_EQ(fnv1a(" 0.5", fnv1a("split cylinder")), fnv1a("split cylinder 0.5"));
  const char bytes[] = {'s', 'h', 'e', 'a', 'r', 'z', 'o', 'n', 'e'};
  EXPECT_EQ(fnv1a_bytes(bytes, sizeof bytes), fnv1a("shearzone"));
}
