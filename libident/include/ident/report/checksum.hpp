#pragma once
// Checksums of input files for report provenance: FNV-1a, 64 bit (Fowler-Noll-Vo; offset basis
// 14695981039346656037, prime 1099511628211), over the file's bytes. Identifies a file, not a
// cryptographic hash.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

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

/// How a path recorded by an earlier run (e.g. friction.yaml's `logs:` and `robot:`, written as
/// the user typed them, relative to that run's working directory) relates to a file given now.
struct RecordedFile {
  enum class Match {
    kSame,       ///< the same file, or a file with the same bytes (a copy counts as the same)
    kDifferent,  ///< the recorded file exists and differs from the given one
    kMissing,    ///< the recorded file was not found: nothing could be compared
  };
  Match match = Match::kMissing;
  std::string resolved;  ///< the path the recorded file was found at ("" when kMissing)
};

/// Compares `given` with the file `recorded`, looked for at each of `bases` in turn (a relative
/// `recorded` is joined to the base; "" is the working directory; an absolute one is used as it
/// is). kSame when the two are one filesystem object (std::filesystem::equivalent) or have the
/// same size and FNV-1a 64 of their bytes; kDifferent when the first recorded file found is
/// neither. Reads both files only when their sizes agree; a missing recorded file is kMissing.
/// @throws InputError when a file of the same size cannot be read.
[[nodiscard]] RecordedFile compare_recorded_file(const std::string& recorded,
                                                 const std::string& given,
                                                 const std::vector<std::string>& bases = {""});

}  // namespace ident::report
