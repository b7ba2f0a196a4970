// libFuzzer target: ident::read_log through a column map. The input is
//   <options byte> <column map YAML> "\n%%\n" <CSV log>
// (options byte as in fuzz_log_reader.cpp). Without the separator the whole rest is the map and
// the log is a fixed header-less 2-joint log. A map that parse_column_map rejects ends the run.

#include <cmath>
#include <limits>

#include "fuzz_common.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"

namespace {
constexpr std::string_view kSeparator = "\n%%\n";
constexpr std::string_view kDefaultLog =
    "0.000,0.0,0.0,0.0,0.0,0.1,0.2\n0.001,0.001,0.0,1.0,0.0,0.1,0.2\n0.002,0.002,0.0,1.0,0.0,0.1,0."
    "2\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t b = data[0];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const auto sep = rest.find(kSeparator);
  const std::string_view map_text = sep == std::string_view::npos ? rest : rest.substr(0, sep);
  const std::string_view log_text =
      sep == std::string_view::npos ? kDefaultLog : rest.substr(sep + kSeparator.size());

  ident::LogOptions opts = ident::fuzz::log_options_from_byte(b);
  const std::string log_path = ident::fuzz::write_temp("log.csv", log_text);
  ident::fuzz::expect_input_error_only([&] {
    const ident::ColumnMap map = ident::parse_column_map(map_text, "map.yaml");
    opts.columns = &map;
    const ident::Log log = ident::read_log(log_path, opts);
    const auto N = static_cast<Eigen::Index>(log.n_samples());
    if (N < 1 || log.q.cols() != N || log.dq.cols() != N || log.tau.cols() != N) std::abort();
  });
  return 0;
}
