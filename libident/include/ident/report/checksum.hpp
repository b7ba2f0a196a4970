#pragma once
// Checksums of input files for report provenance: FNV-1a, 64 bit (Fowler-Noll-Vo; offset basis
// 14695981039346656037, prime 1099511628211), over the file's bytes. Identifies a file, not a
// cryptographic hash.

#include <cstdint>
#include <string>
#include <string_view>

namespace ident::report {

[[nodiscard]] std::uint64_t fnv1a64(std::string_view bytes,
                                    std::uint64_t h = 14695981039346656037ULL);

struct FileChecksum {
  std::string path;
  std::uint64_t bytes = 0;
  std::string fnv1a64;  ///< 16 lowercase hex digits
};

/// @throws InputError "path: cannot read" when the file cannot be opened.
[[nodiscard]] FileChecksum checksum_file(const std::string& path);

}  // namespace ident::report
