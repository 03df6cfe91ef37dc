#pragma once
/**
 * @file hash.h
 * FNV-1a (64 bits): the checksum of checkpoints and the fingerprint of the
 * parameters a checkpoint or a calibration point belongs to.
 *
 * The offset basis is 1469598103934665603, one digit short of the
 * published 14695981039346656037: every checkpoint and point directory the
 * project has written carries hashes with this basis, and they must keep
 * reading. It is as good a basis for a checksum (any odd 64-bit start is).
 */

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace shearzone
{
  /// The project's FNV-1a 64 offset basis (see above).
  constexpr std::uint64_t fnv1a_basis = 1469598103934665603ull;

  /**
   * FNV-1a 64 of @p n bytes at @p data, continuing from @p h (the offset
   * basis for a new hash), so that a hash can be built piece by piece.
   */
  inline std::uint64_t fnv1a_bytes(const void *data, const std::size_t n,
                                   std::uint64_t h = fnv1a_basis)
  {
    const auto *bytes = static_cast<const unsigned char *>(data);
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ bytes[i]) * 1099511628211ull;
    return h;
  }

  /// FNV-1a 64 of a string's bytes.
  inline std::uint64_t fnv1a(const std::string_view s,
                             const std::uint64_t h = fnv1a_basis)
  {
    return fnv1a_bytes(s.data(), s.size(), h);
  }
} // namespace shearzone
