#pragma once
// Shared by the fuzz targets: a private temporary folder (in /dev/shm when it exists), files
// written into it, and the contract every target checks.
//
// Contract: for any input, the reader returns normally or throws ident::InputError (bad input);
// std::invalid_argument (API misuse) is tolerated, for options a target derives from the input.
// Any other exception escapes to libFuzzer (reported as a crash), like a crash, a hang (-timeout),
// a leak or a sanitizer report.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ident/core/error.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "ident/io/log_reader.hpp"

namespace ident::fuzz {

inline const std::string& temp_dir() {
  static const std::string dir = [] {
    const char* base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    std::string tmpl = std::string(base) + "/ident-fuzz-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    static std::string to_remove;
    to_remove = tmpl;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(to_remove, ec);
    });
    return tmpl;
  }();
  return dir;
}

/// Writes `data` to temp_dir()/name and returns the path.
inline std::string write_temp(const std::string& name, std::string_view data) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  if (!out) {
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

/// The text of a shipped file (IDENT_SOURCE_DIR/rel); aborts when it is missing.
inline std::string source_text(const std::string& rel) {
  const std::string path = std::string(IDENT_SOURCE_DIR) + "/" + rel;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz: cannot read %s\n", path.c_str());
    std::abort();
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `f`; InputError and std::invalid_argument are the accepted outcomes besides success.
template <typename F>
void expect_input_error_only(F&& f) {
  try {
    f();
  } catch (const ident::InputError& e) {
    // One line, naming something: a message that is empty or spans lines breaks the CLI contract.
    const std::string_view m = e.what();
    if (m.empty() || m.find('\n') != std::string_view::npos) {
      std::fprintf(stderr, "fuzz: InputError message is empty or not one line: '%s'\n", e.what());
      std::abort();
    }
  } catch (const std::invalid_argument&) {
  }
}

/// LogOptions from a fuzz input's first byte: bits 0-1 joints - 1, bit 2 allow_nan, bits 3-4
/// skip_rows, bit 5 current gains (bit 6: the first one NaN), bit 7 no plausibility limits.
inline LogOptions log_options_from_byte(std::uint8_t b) {
  LogOptions opts;
  opts.n_joints = 1 + (b & 3);
  opts.allow_nan = (b & 4) != 0;
  opts.skip_rows = (b >> 3) & 3U;
  if ((b & 32) != 0) {
    opts.current_gain = Eigen::VectorXd::Constant(opts.n_joints, 10.0);
    if ((b & 64) != 0) opts.current_gain(0) = std::numeric_limits<double>::quiet_NaN();
  }
  if ((b & 128) != 0) {
    const double inf = std::numeric_limits<double>::infinity();
    opts.limits = PlausibilityLimits{inf, inf, inf, inf};
  }
  return opts;
}

}  // namespace ident::fuzz
