#pragma once
/**
 * @file revision.h
 * The git revision the executable was built from ("-dirty" when the code
 * differed from it), written into every output directory.
 */

#include <string>

namespace shearzone
{
  /// The git revision of this build, e.g. "9ca65af1c2d3" or "...-dirty".
  std::string revision();
} // namespace shearzone
