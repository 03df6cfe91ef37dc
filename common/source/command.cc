// Errors to exit codes, alike for every command.
#include <shearzone/common/command.h>

#include <iostream>

namespace shearzone
{
  int report_errors(const std::string &command, MPI_Comm comm,
                    const std::function<int()> &body)
  {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    const auto say = [&](const std::string &what, const std::string &message) {
      if (rank == 0)
        std::cerr << "shearzone " << command << ": " << what << ": " << message
                  << std::endl;
    };
    try
      {
        return body();
      }
    catch (const InputError &e)
      {
        say("bad input", e.what());
        return bad_input;
      }
    catch (const NumericalFailure &e)
      {
        say("numerical failure, no result written", e.what());
        return numerical_failure;
      }
    catch (const OutputError &e)
      {
        say("the output could not be written", e.what());
        return output_failure;
      }
    catch (const std::exception &e)
      {
        std::cerr << "shearzone " << command << ": error: " << e.what()
                  << std::endl;
        if (size > 1)
          MPI_Abort(comm, internal_error);
        return internal_error;
      }
  }
} // namespace shearzone
