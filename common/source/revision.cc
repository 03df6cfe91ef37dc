// The revision header is generated at every build (cmake/revision.cmake);
// only this file includes it, so a new revision recompiles one file.
#include <shearzone/common/revision.h>
#include <shearzone/revision.h>

namespace shearzone
{
  std::string revision()
  {
    return SHEARZONE_REVISION;
  }
} // namespace shearzone
