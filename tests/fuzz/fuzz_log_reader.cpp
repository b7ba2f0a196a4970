// libFuzzer target: ident::read_log on a CSV file whose bytes are the input after the first.
// The first byte picks the options, so one corpus explores them all:
//   bits 0-1  n_joints = 1 + (b & 3)
//   bit  2    allow_nan
//   bits 3-4  skip_rows = (b >> 3) & 3
//   bit  5    current_gain given (10 N·m/A per joint), else empty
//   bit  6    ... with joint 1's gain unknown (NaN)
//   bit  7    plausibility limits switched off (+inf)

#include <cmath>
#include <limits>

#include "fuzz_common.hpp"
#include "ident/io/log_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t b = data[0];
  ident::LogOptions opts = ident::fuzz::log_options_from_byte(b);
  const std::string path = ident::fuzz::write_temp(
      "log.csv", std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  ident::fuzz::expect_input_error_only([&] {
    const ident::Log log = ident::read_log(path, opts);
    // What read_log promises about a log it returns.
    const auto N = static_cast<Eigen::Index>(log.n_samples());
    if (N < 1 || log.q.cols() != N || log.dq.cols() != N || log.tau.cols() != N ||
        log.q.rows() != opts.n_joints)
      std::abort();
    for (std::size_t k = 1; k < log.t.size(); ++k) {
      if (!(log.t[k] > log.t[k - 1])) std::abort();
    }
    for (const auto& g : log.gaps) {
      if (g.index < 1 || g.index >= log.t.size() || g.line == 0) std::abort();
    }
  });
  return 0;
}
