// read_log / write_log: what log_reader.hpp and log_writer.hpp promise for good input.
#include <fmt/format.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <thread>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/io/log_writer.hpp"

using namespace ident;

namespace {

std::string write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

LogOptions joints(int n) {
  LogOptions o;
  o.n_joints = n;
  return o;
}

// A log with every optional column, random values of all magnitudes, irregular time steps.
Log random_log(int n, std::size_t samples, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-30, 30);
  auto value = [&] { return u(rng) * std::pow(10.0, expo(rng)); };
  Log log;
  log.n_joints = n;
  const auto N = static_cast<Eigen::Index>(samples);
  log.t.resize(samples);
  double t = 1234.5678;
  for (auto& tk : log.t) {
    tk = t;
    t += 1e-3 * (1.0 + 0.5 * u(rng));
  }
  auto fill = [&](Eigen::MatrixXd& m) {
    m.resize(n, N);
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = value();
  };
  fill(log.q);
  fill(log.dq);
  fill(log.tau);
  fill(log.dq_des);
  fill(log.q_des);
  fill(log.tau_j);
  log.q(0, 0) = 0.1;                      // not exactly representable
  log.q(0, 1) = 5e-324;                   // smallest subnormal
  log.q(0, 2) = -1.7976931348623157e308;  // lowest double
  log.q(0, 3) = 1.0 / 3.0;
  log.has_dq_des = log.has_q_des = log.has_tau_j = true;
  log.contact.resize(samples);
  for (std::size_t k = 0; k < samples; ++k) log.contact[k] = (k / 7) % 2 == 0 ? 0.0 : 1.0;
  log.comments = {"robot: planar2", "written by test_log_reader", "seed: " + std::to_string(seed)};
  log.metadata = {
      {"robot", "planar2"}, {"seed", std::to_string(seed)}, {"extra", "only in metadata"}};
  return log;
}

}  // namespace

TEST_CASE("write_log -> read_log reproduces every value exactly", "[io]") {
  const auto dir = test::scratch_dir("io_roundtrip");
  const Log in = random_log(3, 500, 42);
  const std::string path = (dir / "log.csv").string();
  write_log(path, in);

  LogOptions opts = joints(3);
  opts.limits = PlausibilityLimits{INFINITY, INFINITY, INFINITY, INFINITY};  // random magnitudes
  const Log out = read_log(path, opts);
  CHECK(out.path == path);
  CHECK(out.n_joints == 3);
  CHECK(out.t == in.t);
  CHECK(out.q == in.q);
  CHECK(out.dq == in.dq);
  CHECK(out.tau == in.tau);
  REQUIRE(out.has_dq_des);
  REQUIRE(out.has_q_des);
  REQUIRE(out.has_tau_j);
  CHECK(out.dq_des == in.dq_des);
  CHECK(out.q_des == in.q_des);
  CHECK(out.tau_j == in.tau_j);
  CHECK(out.contact == in.contact);
  CHECK_FALSE(out.dq_differentiated);
  CHECK_FALSE(out.tau_from_current);
  // The metadata entry no comment carried is written as one more comment.
  CHECK(out.comments == std::vector<std::string>{"robot: planar2", "written by test_log_reader",
                                                 "seed: 42", "extra: only in metadata"});
  CHECK(out.metadata == in.metadata);

  // Writing what was read gives the same bytes again.
  const std::string again = (dir / "again.csv").string();
  write_log(again, out);
  std::ifstream a(path, std::ios::binary);
  std::ifstream b(again, std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(a)), {});
  const std::string sb((std::istreambuf_iterator<char>(b)), {});
  CHECK(sa == sb);
  CHECK(sa.rfind("# robot: planar2\n# written by test_log_reader\n# seed: 42\n"
                 "# extra: only in metadata\nt,q1,q2,q3,dq1,dq2,dq3,tau1,tau2,tau3,dq_des1,dq_des2,"
                 "dq_des3,q_des1,q_des2,q_des3,tau_j1,tau_j2,tau_j3,contact\n1234.5678,0.1,",
                 0) == 0);
}

TEST_CASE("read_log parses every number to the double std::from_chars gives", "[io]") {
  // The reader has an exact fast path for short decimals (log_reader.cpp); whichever path a cell
  // takes, the result must be bit for bit what std::from_chars returns for it.
  std::vector<std::string> cells = {"0",
                                    "-0",
                                    "0.0",
                                    "5.",
                                    ".5",
                                    "-.5",
                                    "0.1",
                                    "0.3",
                                    "1e+05",
                                    "1E-3",
                                    "2e0",
                                    "9007199254740992",
                                    "9007199254740993",
                                    "9007199254740993e-5",
                                    "1e22",
                                    "1e23",
                                    "1e-22",
                                    "1e-23",
                                    "123456789012345678e-22",
                                    "1234567890123456789",
                                    "12345678901234567890",
                                    "00000000000000000001",
                                    "4.9e-324",
                                    "1.7976931348623157e308",
                                    "2.2250738585072014e-308",
                                    "1301.948000",
                                    "-0.000000",
                                    "7.45663e-06",
                                    "0.30000000000000004",
                                    "1e00022",
                                    "1e-00022"};
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> n_digits(1, 24);
  std::uniform_int_distribution<int> digit(0, 9);
  std::uniform_int_distribution<int> coin(0, 3);
  std::uniform_int_distribution<int> expo(-40, 40);
  for (int i = 0; i < 20000; ++i) {
    const int nd = n_digits(rng);
    std::string s = coin(rng) == 0 ? "-" : "";
    std::uniform_int_distribution<int> dot(0, nd);
    const int dot_at = coin(rng) == 0 ? -1 : dot(rng);
    for (int d = 0; d < nd; ++d) {
      if (d == dot_at) s += '.';
      s += static_cast<char>('0' + digit(rng));
    }
    if (dot_at == nd) s += '.';
    if (coin(rng) == 0) s += (coin(rng) == 0 ? "E" : "e") + std::to_string(expo(rng));
    cells.push_back(s);
  }
  std::string csv = "t,q1,tau1\n";
  for (std::size_t k = 0; k < cells.size(); ++k) csv += fmt::format("{},{},0\n", k, cells[k]);
  const auto dir = test::scratch_dir("io_numbers");
  LogOptions opts = joints(1);
  opts.limits = PlausibilityLimits{INFINITY, INFINITY, INFINITY, INFINITY};
  const Log log = read_log(write_text(dir / "numbers.csv", csv), opts);
  REQUIRE(log.n_samples() == cells.size());
  std::size_t mismatches = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    double expected = 0.0;
    const std::string& c = cells[k];
    const auto res = std::from_chars(c.data(), c.data() + c.size(), expected);
    REQUIRE(res.ptr == c.data() + c.size());
    const double got = log.q(0, static_cast<Eigen::Index>(k));
    std::uint64_t a = 0;
    std::uint64_t b = 0;
    std::memcpy(&a, &expected, sizeof a);
    std::memcpy(&b, &got, sizeof b);
    if (a != b) {
      ++mismatches;
      UNSCOPED_INFO(c << ": from_chars " << expected << ", read_log " << got);
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("write_log minimal log has the contract header and refuses inconsistent sizes", "[io]") {
  const auto dir = test::scratch_dir("io_write_minimal");
  Log log;
  log.n_joints = 1;
  log.t = {0.0, 0.5};
  log.q = Eigen::MatrixXd::Constant(1, 2, 0.25);
  log.dq = Eigen::MatrixXd::Zero(1, 2);
  log.tau = Eigen::MatrixXd::Constant(1, 2, -1.5);
  const std::string path = (dir / "min.csv").string();
  write_log(path, log);
  std::ifstream f(path);
  const std::string text((std::istreambuf_iterator<char>(f)), {});
  CHECK(text == "t,q1,dq1,tau1\n0,0.25,0,-1.5\n0.5,0.25,0,-1.5\n");

  log.tau.resize(1, 3);
  CHECK_THROWS_WITH(write_log(path, log), "write_log: columns (samples) of tau: expected 2, got 3");
}

TEST_CASE("read_log: line endings, blanks, spaces, '+', BOM, extra columns, comments anywhere",
          "[io]") {
  const auto dir = test::scratch_dir("io_tolerant");
  const std::string path = write_text(dir / "log.csv",
                                      "\xEF\xBB\xBF# robot: planar2\r\n"
                                      "#   operator :  not a key (space before the colon)  \r\n"
                                      "\r\n"
                                      " t , q1 ,\"q2\", tau1,tau2 , extra, q9x\r\n"
                                      "0.0, 0.5 ,-0.5,\t1,2,whatever,\r\n"
                                      "   \r\n"
                                      "# date: 2024-05-01\r\n"
                                      "0.01,+0.25,1e-1,3, 4 ,,nan\r\n"
                                      "0.03,.5,-2E+0,5,6,x,y\r\n"
                                      "\r\n");
  const Log log = read_log(path, joints(2));
  REQUIRE(log.n_samples() == 3);
  CHECK(log.t == std::vector<double>{0.0, 0.01, 0.03});
  CHECK(log.q(0, 0) == 0.5);
  CHECK(log.q(1, 0) == -0.5);
  CHECK(log.q(0, 1) == 0.25);
  CHECK(log.q(1, 1) == 0.1);
  CHECK(log.q(0, 2) == 0.5);
  CHECK(log.q(1, 2) == -2.0);
  CHECK(log.tau(0, 1) == 3.0);
  CHECK(log.tau(1, 1) == 4.0);
  CHECK(log.tau(1, 2) == 6.0);
  CHECK_FALSE(log.has_dq_des);
  CHECK(log.dq_des.size() == 0);
  CHECK(log.contact.empty());
  CHECK(log.comments == std::vector<std::string>{"robot: planar2",
                                                 "operator :  not a key (space before the colon)",
                                                 "date: 2024-05-01"});
  CHECK(log.metadata ==
        std::map<std::string, std::string>{{"robot", "planar2"}, {"date", "2024-05-01"}});
  CHECK(log.dq_differentiated);
  CHECK(log.dropped_rows.empty());
}

TEST_CASE("read_log: dq from q matches d/dt sin(t) within the O(h^2) truncation bound", "[io]") {
  // Irregular steps h in [2, 8] ms (fixed seed). For x = sin(t), |x'''| <= 1, so the error of the
  // interior formula is at most h1*h2/6 and that of the one-sided end formulas h1*(h1+h2)/6
  // (log.hpp), plus rounding: |coefficients| * |x| * a few ulp.
  const auto dir = test::scratch_dir("io_differentiate");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> step(2e-3, 8e-3);
  std::vector<double> t{0.3};
  while (t.back() < 2.0) t.push_back(t.back() + step(rng));
  Log src;
  src.n_joints = 1;
  src.t = t;
  const auto N = static_cast<Eigen::Index>(t.size());
  src.q.resize(1, N);
  src.tau = Eigen::MatrixXd::Zero(1, N);
  for (Eigen::Index k = 0; k < N; ++k) src.q(0, k) = std::sin(t[k]);
  // Write without dq: a log with only t, q1, tau1.
  std::string csv = "t,q1,tau1\n";
  for (Eigen::Index k = 0; k < N; ++k) csv += fmt::format("{},{},0\n", t[k], src.q(0, k));
  const Log log = read_log(write_text(dir / "sin.csv", csv), joints(1));
  REQUIRE(log.dq_differentiated);
  REQUIRE(log.q == src.q);  // exact: shortest round-trip formatting
  const double eps = std::numeric_limits<double>::epsilon();
  double worst = 0.0;  // largest error / bound
  for (Eigen::Index k = 0; k < N; ++k) {
    double bound = 0.0;
    double coef = 0.0;  // sum of |weights| of the three samples
    if (k == 0 || k == N - 1) {
      const Eigen::Index a = k == 0 ? 0 : N - 1;
      const Eigen::Index b = k == 0 ? 1 : N - 2;
      const Eigen::Index c = k == 0 ? 2 : N - 3;
      const double h1 = std::abs(t[b] - t[a]);
      const double h2 = std::abs(t[c] - t[b]);
      bound = h1 * (h1 + h2) / 6.0;
      coef = (2.0 * h1 + h2) / (h1 * (h1 + h2)) + (h1 + h2) / (h1 * h2) + h1 / (h2 * (h1 + h2));
    } else {
      const double h1 = t[k] - t[k - 1];
      const double h2 = t[k + 1] - t[k];
      bound = h1 * h2 / 6.0;
      coef = h2 / (h1 * (h1 + h2)) + std::abs(h2 - h1) / (h1 * h2) + h1 / (h2 * (h1 + h2));
    }
    const double tol = bound + 8.0 * eps * coef;
    const double err = std::abs(log.dq(0, k) - std::cos(t[k]));
    INFO("k = " << k << ", t = " << t[k]);
    CHECK(err <= tol);
    worst = std::max(worst, err / tol);
  }
  // The bound is not vacuous: the worst sample uses a good part of it.
  CHECK(worst > 0.05);

  CHECK_THROWS_AS(differentiate({0.0}, Eigen::MatrixXd::Zero(1, 1)), std::invalid_argument);
  CHECK_THROWS_AS(differentiate({0.0, 1.0}, Eigen::MatrixXd::Zero(1, 3)), std::invalid_argument);

  // Two samples: the two-point slope on both.
  const Log two = read_log(write_text(dir / "two.csv", "t,q1,tau1\n1,2,0\n1.5,3,0\n"), joints(1));
  CHECK(two.dq(0, 0) == 2.0);
  CHECK(two.dq(0, 1) == 2.0);
}

TEST_CASE("read_log: time-step statistics and gaps", "[io]") {
  const auto dir = test::scratch_dir("io_gaps");
  // 10 ms steps, one 30 ms gap (into sample 4) and one 16 ms gap (into sample 8); a comment line
  // shifts the line numbers by one after the header.
  std::string csv = "t,q1,dq1,tau1\n# comment\n";
  const std::vector<double> t{0.0, 0.01, 0.02, 0.03, 0.06, 0.07, 0.08, 0.09, 0.106, 0.116, 0.126};
  for (double tk : t) csv += fmt::format("{},0,0,0\n", tk);
  const Log log = read_log(write_text(dir / "gaps.csv", csv), joints(1));
  CHECK(log.t == t);
  CHECK(log.dt_median == Approx(0.01).epsilon(1e-12));
  CHECK(log.dt_min == Approx(0.01).epsilon(1e-9));
  CHECK(log.dt_max == Approx(0.03).epsilon(1e-12));
  REQUIRE(log.gaps.size() == 2);
  CHECK(log.gaps[0].index == 4);
  CHECK(log.gaps[0].t == 0.06);
  CHECK(log.gaps[0].dt == Approx(0.03).epsilon(1e-12));
  CHECK(log.gaps[0].line == 7);
  CHECK(log.gaps[1].index == 8);
  CHECK(log.gaps[1].t == 0.106);
  CHECK(log.gaps[1].dt == Approx(0.016).epsilon(1e-12));
  CHECK(log.gaps[1].line == 11);

  // update_time_steps on an in-memory log gives the same (with line 0).
  Log mem = log;
  mem.gaps.clear();
  update_time_steps(mem);
  REQUIRE(mem.gaps.size() == 2);
  CHECK(mem.gaps[1].index == 8);
  CHECK(mem.gaps[1].line == 0);
}

TEST_CASE("read_log: gap line numbers skip comments and dropped rows", "[io]") {
  const auto dir = test::scratch_dir("io_gap_lines");
  const std::string path = write_text(dir / "g.csv",
                                      "t,q1,dq1,tau1\n"  // line 1
                                      "0,0,0,0\n"
                                      "0.01,0,0,0\n"
                                      "0.02,0,0,0\n"
                                      "0.03,nan,0,0\n"  // line 5: dropped
                                      "0.04,0,0,0\n"    // line 6: after a 20 ms step
                                      "# pause\n"
                                      "0.08,0,0,0\n"  // line 8: after a 40 ms step
                                      "0.09,0,0,0\n"
                                      "0.10,0,0,0\n");
  LogOptions opts = joints(1);
  opts.allow_nan = true;
  const Log log = read_log(path, opts);
  REQUIRE(log.n_samples() == 7);
  CHECK(log.dt_median == Approx(0.01));
  REQUIRE(log.gaps.size() == 2);
  CHECK(log.gaps[0].index == 3);
  CHECK(log.gaps[0].line == 6);
  CHECK(log.gaps[1].index == 4);
  CHECK(log.gaps[1].line == 8);
}

TEST_CASE("read_log reads from a pipe", "[io]") {
  // Not a regular file, so not mapped: read() into a growing buffer (e.g. --log <(zcat x.gz)).
  const auto dir = test::scratch_dir("io_pipe");
  const std::string fifo = (dir / "log.pipe").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string csv = "t,q1,tau1\n";
  for (int k = 0; k < 20000; ++k) csv += fmt::format("{},{},1\n", 0.001 * k, 0.5 * k / 20000);
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << csv; });
  Log log;
  std::exception_ptr error;
  try {
    log = read_log(fifo, joints(1));
  } catch (...) {
    error = std::current_exception();
  }
  writer.join();
  if (error) std::rethrow_exception(error);
  REQUIRE(log.n_samples() == 20000);
  CHECK(log.q(0, 19999) == 0.5 * 19999 / 20000);
}

TEST_CASE("read_log: motor currents become joint torque through the drive gain", "[io]") {
  const auto dir = test::scratch_dir("io_current");
  const std::string path =
      write_text(dir / "cur.csv", "t,q1,q2,i1,i2\n0,0,0,1.5,-2\n0.01,0,0,0.1,3.25\n");
  LogOptions opts = joints(2);
  opts.current_gain = Eigen::Vector2d(10.0, 0.099010 * 101);
  const Log log = read_log(path, opts);
  CHECK(log.tau_from_current);
  CHECK(log.tau(0, 0) == 10.0 * 1.5);
  CHECK(log.tau(1, 0) == (0.099010 * 101) * -2.0);
  CHECK(log.tau(0, 1) == 10.0 * 0.1);
  CHECK(log.tau(1, 1) == (0.099010 * 101) * 3.25);
}

TEST_CASE("read_log: allow_nan drops NaN/inf rows and reports them", "[io]") {
  const auto dir = test::scratch_dir("io_allow_nan");
  const std::string path = write_text(dir / "nan.csv",
                                      "t,q1,dq1,tau1\n"
                                      "0,1,0,0\n"
                                      "0.01,NaN,0,0\n"
                                      "0.02,1,0,-inf\n"
                                      "0.03,1,-nan,nan\n"
                                      "0.04,2,0,0\n");
  LogOptions opts = joints(1);
  opts.allow_nan = true;
  const Log log = read_log(path, opts);
  CHECK(log.t == std::vector<double>{0.0, 0.04});
  REQUIRE(log.dropped_rows.size() == 3);
  CHECK(log.dropped_rows[0].line == 3);
  CHECK(log.dropped_rows[0].field == "q1");
  CHECK(log.dropped_rows[1].line == 4);
  CHECK(log.dropped_rows[1].field == "tau1");
  CHECK(log.dropped_rows[2].line == 5);
  CHECK(log.dropped_rows[2].field == "dq1");
  CHECK(log.q(0, 1) == 2.0);
}

TEST_CASE("read_log: skip_rows ignores junk at the start without parsing it", "[io]") {
  const auto dir = test::scratch_dir("io_skip");
  const std::string path =
      write_text(dir / "junk.csv", "t,q1,tau1\n0.1,253.0,0\n0.2,garbage\n0.3,0.5,1\n0.4,0.6,1\n");
  LogOptions opts = joints(1);
  opts.skip_rows = 2;
  const Log log = read_log(path, opts);
  CHECK(log.skipped_rows == 2);
  CHECK(log.t == std::vector<double>{0.3, 0.4});
}

TEST_CASE("read_log: an incomplete last line (a killed recorder) is dropped and reported", "[io]") {
  const auto dir = test::scratch_dir("io_cut_tail");
  const std::string rows = "t,q1,dq1,tau1\n0,0.5,0,1\n0.01,0.5,0,2\n";
  LogOptions opts = joints(1);
  // Fewer cells than the header; a cell cut mid-number; a lone sign; each without a line end.
  for (const char* tail : {"0.02,0.5", "0.02,0.5,0,1.5e", "0.02,0.5,0,-", "0.0"}) {
    const std::string path = write_text(dir / "cut.csv", rows + tail);
    const Log log = read_log(path, opts);
    CHECK(log.t == std::vector<double>{0.0, 0.01});
    REQUIRE(log.dropped_rows.size() == 1);
    CHECK(log.dropped_rows[0].line == 4);
    CHECK(log.dropped_rows[0].reason == DropReason::kIncomplete);
    CHECK(log.dropped_rows[0].field.empty());
  }
  // The same with CRLF line ends, and with a column map that reads only some fields.
  {
    const std::string path =
        write_text(dir / "cut_crlf.csv", "t,q1,dq1,tau1\r\n0,0.5,0,1\r\n0.01,0.5,0,2\r\n0.02,0.");
    const Log log = read_log(path, opts);
    CHECK(log.n_samples() == 2);
    REQUIRE(log.dropped_rows.size() == 1);
    CHECK(log.dropped_rows[0].line == 4);
  }
  // A last line without a line end that is whole is kept; so is one cut to a well-formed row
  // (0.5 of 0.51: nothing tells them apart).
  {
    const std::string path = write_text(dir / "whole.csv", rows + "0.02,0.5,0,0.5");
    const Log log = read_log(path, opts);
    CHECK(log.t == std::vector<double>{0.0, 0.01, 0.02});
    CHECK(log.tau(0, 2) == 0.5);
    CHECK(log.dropped_rows.empty());
  }
  // Gaps after a dropped last line keep their line numbers.
  {
    const std::string path = write_text(
        dir / "gap.csv", "t,q1,dq1,tau1\n0,0,0,0\n0.01,0,0,0\n0.02,0,0,0\n0.1,0,0,0\n0.11,0");
    const Log log = read_log(path, opts);
    CHECK(log.n_samples() == 4);
    REQUIRE(log.gaps.size() == 1);
    CHECK(log.gaps[0].line == 5);
  }
}

TEST_CASE("read_log: drop_invalid_rows drops junk rows and says why", "[io]") {
  const auto dir = test::scratch_dir("io_drop_invalid");
  // Joint 1 moves at 1 rad/s, 100 Hz; joint 2 rests at -1.5708. Line numbers: header = 1.
  std::string text = "t,q1,q2,dq1,dq2,tau1,tau2\n";
  auto row = [&](double t, double q1, double q2, const char* tau2 = "2") {
    text += fmt::format("{},{},{},1,0,1,{}\n", t, q1, q2, tau2);
  };
  row(0.00, 0.00, -1.5708);
  row(0.01, 0.01, -1.5708);
  row(0.02, 253.0, 253.0);            // line 4: implausible
  row(0.03, 0.03, -1.5708, "1e999");  // line 5: beyond a double's range
  row(0.04, 0.04, 0.0);               // line 6: q2 jumps 1.57 rad in 10 ms
  row(0.05, 0.00, 0.0);               // line 7: plausible zeros, a jump from line 3's q2 too
  row(0.04, 0.06, -1.5708);           // line 8: time goes back
  row(0.05, 0.05, -1.5708);           // line 9: duplicate time
  row(0.06, 0.06, -1.5708);
  row(0.07, 0.07, -1.5708);
  row(0.08, 0.08, -1.5708);
  const std::string path = write_text(dir / "junk.csv", text);
  LogOptions opts = joints(2);
  opts.velocity_limit = Eigen::Vector2d(2.0, 2.0);
  // Without the option: the first bad cell is an error.
  CHECK_THROWS_WITH(read_log(path, opts),
                    path +
                        ":4:6: q1 (field 2) = 253 is not plausible (|q| > 100 rad): the row "
                        "looks like junk; drop_invalid_rows (--drop-invalid-rows) drops such "
                        "rows");
  opts.drop_invalid_rows = true;
  const Log log = read_log(path, opts);
  CHECK(log.t == std::vector<double>{0.0, 0.01, 0.06, 0.07, 0.08});
  CHECK(log.q(1, 2) == -1.5708);
  CHECK(log.q(0, 4) == 0.08);
  REQUIRE(log.dropped_rows.size() == 6);
  const std::vector<std::size_t> lines{4, 5, 6, 7, 8, 9};
  const std::vector<DropReason> why{DropReason::kImplausible,  DropReason::kImplausible,
                                    DropReason::kPositionJump, DropReason::kPositionJump,
                                    DropReason::kTimeOrder,    DropReason::kTimeOrder};
  const std::vector<std::string> fields{"q1", "tau2", "q2", "q2", "t", "t"};
  for (std::size_t i = 0; i < 6; ++i) {
    CHECK(log.dropped_rows[i].line == lines[i]);
    CHECK(log.dropped_rows[i].reason == why[i]);
    CHECK(log.dropped_rows[i].field == fields[i]);
  }
  CHECK(log.dropped_rows[0].value == 253.0);
  CHECK(log.dropped_rows[1].value == INFINITY);
  CHECK(log.dropped_rows[4].value == 0.04);
  // The gap the dropped rows leave is found with its line.
  REQUIRE(log.gaps.size() == 1);
  CHECK(log.gaps[0].index == 2);
  CHECK(log.gaps[0].line == 10);

  // With velocity limits, |dq| > 2 v_max is implausible too (here 4.5 > 2 x 2 rad/s).
  const std::string fast =
      write_text(dir / "fast.csv",
                 "t,q1,q2,dq1,dq2,tau1,tau2\n0,0,0,1,0,0,0\n0.01,0,0,4.5,0,0,0\n"
                 "0.02,0,0,3.9,0,0,0\n");
  const Log f = read_log(fast, opts);
  CHECK(f.t == std::vector<double>{0.0, 0.02});
  REQUIRE(f.dropped_rows.size() == 1);
  CHECK(f.dropped_rows[0].field == "dq1");
  CHECK(f.dropped_rows[0].reason == DropReason::kImplausible);

  // Junk rows at the very start: the longest consistent run is trusted, not the first row.
  const std::string head = write_text(
      dir / "head.csv",
      "t,q1,dq1,tau1\n0,0,0,0\n0.01,1.5,0,0\n0.02,1,0,0\n0.03,1.001,0,0\n0.04,1.002,0,0\n");
  LogOptions one = joints(1);
  one.drop_invalid_rows = true;
  one.velocity_limit = Eigen::VectorXd::Constant(1, 1.0);
  const Log h = read_log(head, one);
  CHECK(h.t == std::vector<double>{0.02, 0.03, 0.04});
  REQUIRE(h.dropped_rows.size() == 2);
  CHECK(h.dropped_rows[0].line == 2);
  CHECK(h.dropped_rows[1].line == 3);
  // Without velocity limits the allowance is 2 x limits.dq x dt + 0.05 rad = 2.05 rad in 10 ms.
  one.velocity_limit.resize(0);
  CHECK(read_log(head, one).n_samples() == 5);
}

TEST_CASE("read_log with a column map: header by name, with scale", "[io]") {
  const auto dir = test::scratch_dir("io_map_names");
  const std::string path = write_text(dir / "their.csv",
                                      "Time,Pos1,Pos2,Vel1,Vel2,Trq1,Trq2,q7,Temp1\n"
                                      "0,90,-45,0,0,1,2,x,30\n"
                                      "1,180,0,10,20,3,4,y,31\n");
  const ColumnMap map = parse_column_map(
      "format: ident-columns/1\n"
      "columns:\n"
      "  t: {column: Time, scale: 0.001}\n"
      "  q1: {column: Pos1, scale: 0.017453292519943295}\n"
      "  q2: {column: Pos2, scale: 0.017453292519943295}\n"
      "  dq1: Vel1\n"
      "  dq2: {column: 5}\n"
      "  tau1: Trq1\n"
      "  tau2: 7\n",
      "map.yaml");
  LogOptions opts = joints(2);
  opts.columns = &map;
  const Log log = read_log(path, opts);
  REQUIRE(log.n_samples() == 2);
  CHECK(log.t[1] == 1 * 0.001);
  CHECK(log.q(0, 0) == 90 * 0.017453292519943295);
  CHECK(log.q(1, 0) == -45 * 0.017453292519943295);
  CHECK(log.q(0, 1) == 180 * 0.017453292519943295);
  CHECK(log.dq(1, 1) == 20.0);
  CHECK(log.tau(1, 1) == 4.0);  // 'q7' and 'Temp1' are not mapped: ignored
}

TEST_CASE("read_log with a column map: headerless by index", "[io]") {
  const auto dir = test::scratch_dir("io_map_index");
  const std::string path = write_text(dir / "raw.csv",
                                      "# no header below\n"
                                      "10.5,0.1,0.2,9,9,2.0,-1.0\n"
                                      "10.6,0.3,0.4,9,9,2.5,-1.5\n");
  const ColumnMap map = parse_column_map(
      "format: ident-columns/1\nheader: false\ncolumns:\n  t: 1\n  q1: 2\n  q2: 3\n"
      "  i1: 6\n  i2: {column: 7, scale: 2}\n",
      "raw.yaml");
  LogOptions opts = joints(2);
  opts.columns = &map;
  opts.current_gain = Eigen::Vector2d(4.0, 8.0);
  const Log log = read_log(path, opts);
  REQUIRE(log.n_samples() == 2);
  CHECK(log.t == std::vector<double>{10.5, 10.6});
  CHECK(log.q(1, 1) == 0.4);
  CHECK(log.tau(0, 1) == 4.0 * 2.5);
  CHECK(log.tau(1, 1) == 8.0 * (-1.5 * 2));
  CHECK(log.tau_from_current);
  CHECK(log.dq_differentiated);
  CHECK(log.comments == std::vector<std::string>{"no header below"});
}

TEST_CASE("read_log: temp<j> columns (present, absent, NaN or empty cells, partial)", "[io]") {
  const auto dir = test::scratch_dir("io_temperature");
  LogOptions opts = joints(2);

  // Present: NaN and empty cells are kept as NaN, without allow_nan and without dropping a row.
  const std::string present = write_text(dir / "present.csv",
                                         "t,q1,q2,tau1,tau2,temp1,temp2\n"
                                         "0,0.1,0.2,1,2,25.5,nan\n"
                                         "0.001,0.1,0.2,1,2, ,31.25\n"
                                         "0.002,0.1,0.2,1,2,26,-NaN\n");
  const Log log = read_log(present, opts);
  REQUIRE(log.has_temperature);
  REQUIRE(log.temperature.rows() == 2);
  REQUIRE(log.temperature.cols() == 3);
  CHECK(log.n_samples() == 3);
  CHECK(log.dropped_rows.empty());
  CHECK(log.temperature(0, 0) == 25.5);
  CHECK(std::isnan(log.temperature(1, 0)));
  CHECK(std::isnan(log.temperature(0, 1)));
  CHECK(log.temperature(1, 1) == 31.25);
  CHECK(log.temperature(0, 2) == 26.0);
  CHECK(std::isnan(log.temperature(1, 2)));

  // Absent: no temperatures, nothing allocated.
  const std::string absent =
      write_text(dir / "absent.csv", "t,q1,q2,tau1,tau2\n0,0,0,0,0\n1,0,0,0,0\n");
  const Log none = read_log(absent, opts);
  CHECK_FALSE(none.has_temperature);
  CHECK(none.temperature.size() == 0);

  // Partial: an error naming the joint that has none.
  const std::string partial =
      write_text(dir / "partial.csv", "t,q1,q2,tau1,tau2,temp1\n0,0,0,0,0,20\n1,0,0,0,0,20\n");
  CHECK_THROWS_WITH(read_log(partial, opts),
                    Catch::Contains("temp<j> columns are given for some joints only: missing "
                                    "temp2"));

  // ±inf is not a missing reading: an error as in any column (allow_nan drops the row).
  const std::string inf = write_text(dir / "inf.csv",
                                     "t,q1,q2,tau1,tau2,temp1,temp2\n0,0,0,0,0,20,inf\n"
                                     "0.001,0,0,0,0,20,21\n0.002,0,0,0,0,20,21\n");
  CHECK_THROWS_WITH(read_log(inf, opts),
                    Catch::Contains("temp2") && Catch::Contains("not a finite number"));
  LogOptions nan_opts = opts;
  nan_opts.allow_nan = true;
  const Log dropped = read_log(inf, nan_opts);
  CHECK(dropped.n_samples() == 2);
  REQUIRE(dropped.dropped_rows.size() == 1);
  CHECK(dropped.dropped_rows[0].field == "temp2");

  // Implausible (beyond limits.temperature) is junk like any other column.
  const std::string junk = write_text(
      dir / "junk.csv", "t,q1,q2,tau1,tau2,temp1,temp2\n0,0,0,0,0,20,1e184\n1,0,0,0,0,20,21\n");
  CHECK_THROWS_WITH(read_log(junk, opts), Catch::Contains("temp2") && Catch::Contains("°C"));

  // A column map reads them from other names, with a scale (here tenths of a degree).
  const ColumnMap map = parse_column_map(
      "format: ident-columns/1\ncolumns:\n  t: t\n  q1: q1\n  q2: q2\n  tau1: tau1\n  tau2: tau2\n"
      "  temp1: {column: T_A, scale: 0.1}\n  temp2: {column: T_B, scale: 0.1}\n",
      "map.yaml");
  const std::string theirs = write_text(
      dir / "theirs.csv", "t,q1,q2,tau1,tau2,T_A,T_B\n0,0,0,0,0,251,\n1,0,0,0,0,251,0\n");
  LogOptions map_opts = opts;
  map_opts.columns = &map;
  const Log mapped = read_log(theirs, map_opts);
  REQUIRE(mapped.has_temperature);
  CHECK(mapped.temperature(0, 0) == Approx(25.1));
  CHECK(std::isnan(mapped.temperature(1, 0)));

  // An empty temperature cell in a last line without a line end is a reading, not a cut line.
  const std::string last = write_text(dir / "last.csv",
                                      "t,q1,q2,tau1,tau2,temp1,temp2\n0,0,0,0,0,20,21\n"
                                      "0.001,0,0,0,0,20,");
  const Log kept = read_log(last, opts);
  CHECK(kept.n_samples() == 2);
  CHECK(std::isnan(kept.temperature(1, 1)));

  // Dropped rows take their temperatures with them (the position-jump compaction included).
  const std::string jump = write_text(dir / "jump.csv",
                                      "t,q1,q2,tau1,tau2,temp1,temp2\n"
                                      "0,0,0,0,0,20,30\n0.001,0,0,0,0,21,31\n"
                                      "0.002,50,0,0,0,22,32\n0.003,0,0,0,0,23,33\n"
                                      "0.004,0,0,0,0,24,34\n");
  LogOptions drop_opts = opts;
  drop_opts.drop_invalid_rows = true;
  const Log jumped = read_log(jump, drop_opts);
  REQUIRE(jumped.n_samples() == 4);
  REQUIRE(jumped.dropped_rows.size() == 1);
  CHECK(jumped.dropped_rows[0].line == 4);
  CHECK(jumped.temperature.cols() == 4);
  CHECK(jumped.temperature(0, 2) == 23.0);
  CHECK(jumped.temperature(1, 3) == 34.0);

  // write_log writes them (NaN as "nan") and read_log reads back the same values.
  const std::string again = (dir / "again.csv").string();
  write_log(again, log);
  const Log back = read_log(again, opts);
  REQUIRE(back.has_temperature);
  for (Eigen::Index k = 0; k < 3; ++k) {
    for (Eigen::Index j = 0; j < 2; ++j) {
      const double a = log.temperature(j, k);
      const double b = back.temperature(j, k);
      CHECK((a == b || (std::isnan(a) && std::isnan(b))));
    }
  }
}
