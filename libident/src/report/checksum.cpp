#include "ident/report/checksum.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <system_error>

#include "ident/core/error.hpp"

namespace ident::report {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

FileChecksum checksum_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read");
  FileChecksum c;
  c.path = path;
  std::uint64_t h = 14695981039346656037ULL;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    h = fnv1a64(std::string_view(buf, static_cast<std::size_t>(got)), h);
    c.bytes += static_cast<std::uint64_t>(got);
  }
  if (in.bad()) throw InputError(path + ": read error");
  c.fnv1a64 = fmt::format("{:016x}", h);
  return c;
}

RecordedFile compare_recorded_file(const std::string& recorded, const std::string& given,
                                   const std::vector<std::string>& bases) {
  namespace fs = std::filesystem;
  RecordedFile r;
  const fs::path rec(recorded);
  for (const std::string& base : bases) {
    const fs::path candidate = rec.is_absolute() || base.empty() ? rec : fs::path(base) / rec;
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) continue;
    r.resolved = candidate.string();
    if (fs::equivalent(candidate, given, ec)) {
      r.match = RecordedFile::Match::kSame;
      return r;
    }
    const auto size_rec = fs::file_size(candidate, ec);
    const bool sized = !ec;
    const auto size_given = fs::file_size(given, ec);
    const bool same_size = sized && !ec && size_rec == size_given;
    r.match = same_size && checksum_file(r.resolved).fnv1a64 == checksum_file(given).fnv1a64
                  ? RecordedFile::Match::kSame
                  : RecordedFile::Match::kDifferent;
    return r;
  }
  return r;
}

}  // namespace ident::report
