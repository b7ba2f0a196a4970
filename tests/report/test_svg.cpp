#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "../support/paths.hpp"

#include "ident/report/checksum.hpp"
#include "ident/report/decimate.hpp"
#include "ident/report/svg.hpp"

using namespace ident::report;

TEST_CASE("nice_ticks use 1-2-5 steps inside the range", "[report][svg]") {
  const auto t = nice_ticks(-0.37, 4.2, 5);
  REQUIRE(t.size() >= 4);
  CHECK(t.front() >= -0.37);
  CHECK(t.back() <= 4.2);
  CHECK(t[1] - t[0] == Approx(1.0));
  CHECK(nice_ticks(0.0, 1.0, 5) == std::vector<double>{0.0, 0.2, 0.4, 0.6, 0.8, 1.0});
  CHECK(nice_ticks(2.0, 2.0).size() == 1);
}

TEST_CASE("format_number and xml_escape", "[report][svg]") {
  CHECK(format_number(NAN) == "-");
  CHECK(format_number(0.0) == "0");
  CHECK(format_number(0.123456) == "0.1235");
  CHECK(format_number(2.5) == "2.5");
  CHECK(xml_escape("a<b & \"c\"") == "a&lt;b &amp; &quot;c&quot;");
}

TEST_CASE("SvgPlot renders every series, legend once per label, deterministically",
          "[report][svg]") {
  SvgPlot p("p1", 400, 200, "title <x>");
  p.set_labels("t (s)", "y");
  p.line({0, 1, NAN, 2, 3}, {0, 1, 0, 2, 1}, "#f00", "line");
  p.scatter({0.5, 1.5}, {0.2, 0.3}, "#0f0", "dots");
  p.band({0, 1, 2}, {-1, -1, -1}, {1, 1, 1}, "#00f", "band", 0.2, 1.0);
  p.vline(1.0, "#000", "line");
  const std::string s = p.render();
  CHECK(s.rfind("<svg", 0) == 0);
  CHECK(s.find("</svg>") != std::string::npos);
  CHECK(s.find("title &lt;x&gt;") != std::string::npos);
  CHECK(s.find("clip-path=\"url(#p1-c)\"") != std::string::npos);
  // The NaN breaks the polyline: two M commands in its path.
  const auto path = s.find("stroke=\"#f00\"");
  REQUIRE(path != std::string::npos);
  const auto start = s.rfind("<path d=\"", path);
  const std::string d = s.substr(start, path - start);
  CHECK(std::count(d.begin(), d.end(), 'M') == 2);
  CHECK(s.find(">line</text>") != std::string::npos);
  CHECK(s.find(">line</text>", s.find(">line</text>") + 1) == std::string::npos);
  CHECK(s == p.render());
  CHECK_THROWS_AS(p.line({0, 1}, {0}, "#f00", ""), std::invalid_argument);
}

TEST_CASE("minmax_decimate keeps every extreme at one point per column", "[report][decimate]") {
  const int N = 600000;
  std::vector<double> t(N);
  Eigen::RowVectorXd y(N);
  for (int k = 0; k < N; ++k) {
    t[static_cast<std::size_t>(k)] = k * 1e-3;
    y[k] = std::sin(k * 1e-3);
  }
  y[123457] = 50.0;  // one-sample spike
  y[400001] = -40.0;
  const auto m = minmax_decimate(t, y, t.front(), t.back(), 1000);
  CHECK(m.t.size() == 1000);
  CHECK(*std::max_element(m.hi.begin(), m.hi.end()) == 50.0);
  CHECK(*std::min_element(m.lo.begin(), m.lo.end()) == -40.0);
  for (std::size_t i = 0; i < m.t.size(); ++i) CHECK(m.lo[i] <= m.hi[i]);
  CHECK_THROWS_AS(minmax_decimate(t, y.head(10), 0.0, 1.0, 10), std::invalid_argument);
}

TEST_CASE("grid_thin keeps one point per occupied cell", "[report][decimate]") {
  Eigen::RowVectorXd x(6), y(6);
  x << 0.1, 0.11, 0.9, 0.5, 5.0, 0.12;
  y << 0.1, 0.12, 0.9, 0.5, 0.5, 0.1;
  std::vector<bool> keep = {true, true, true, true, true, false};
  const auto idx = grid_thin(x, y, keep, 0.0, 1.0, 0.0, 1.0, 4, 4);
  CHECK(idx == std::vector<std::size_t>{0, 2, 3});  // 1 shares 0's cell, 4 is outside, 5 not kept
}

TEST_CASE("FNV-1a 64 matches the published test vectors", "[report][checksum]") {
  CHECK(fnv1a64("") == 0xcbf29ce484222325ULL);
  CHECK(fnv1a64("a") == 0xaf63dc4c8601ec8cULL);
  CHECK(fnv1a64("foobar") == 0x85944171f73967e8ULL);
}

TEST_CASE("compare_recorded_file: by filesystem identity, then by content", "[report][checksum]") {
  namespace fs = std::filesystem;
  using Match = RecordedFile::Match;
  const fs::path dir = ident::test::scratch_dir("recorded-file");
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "a.csv") << "t,q1\n0,1\n";
  std::ofstream(dir / "copy.csv") << "t,q1\n0,1\n";
  std::ofstream(dir / "other.csv") << "t,q1\n0,2\n";  // same size, other bytes
  const std::string a = (dir / "a.csv").string();
  // One file under another spelling; a copy; same size other content; not found.
  CHECK(compare_recorded_file(a, (dir / "sub" / ".." / "." / "a.csv").string()).match ==
        Match::kSame);
  CHECK(compare_recorded_file(a, (dir / "copy.csv").string()).match == Match::kSame);
  CHECK(compare_recorded_file(a, (dir / "other.csv").string()).match == Match::kDifferent);
  CHECK(compare_recorded_file((dir / "gone.csv").string(), a).match == Match::kMissing);
  // A relative recorded path is looked for at each base in turn; the first one found decides.
  const auto r = compare_recorded_file("a.csv", a, {"", (dir / "sub").string(), dir.string()});
  CHECK(r.match == Match::kSame);
  CHECK(r.resolved == (dir / "a.csv").string());
  std::ofstream(dir / "sub" / "a.csv") << "t,q1\n0,3\n";
  CHECK(compare_recorded_file("a.csv", a, {(dir / "sub").string(), dir.string()}).match ==
        Match::kDifferent);
}

// The bytes of two plots that together use every branch of render(): data-driven and set ranges,
// the legend beside the title and on its own line, the zero line, NaN-broken lines and bands,
// dashed lines and markers, a band without and with an outline, a non-finite marker. The
// checksums were taken before render() was split into named steps; a change here changes every
// report's bytes, and must be meant.
TEST_CASE("SvgPlot::render bytes are pinned", "[report][svg]") {
  SvgPlot a("pin-a", 480, 220, "a title long enough to push the legend onto a line of its own");
  a.set_labels("speed (rad/s)", "torque <N m>");
  a.line({-1, -0.5, 0, NAN, 0.5, 1}, {-3, -2, 0.1, 9, 2, 3}, "#1f77b4", "fit", 1.5, false);
  a.line({-1, 1}, {-2.5, 2.5}, "#d62728", "truth", 1.0, true);
  a.scatter({-0.9, -0.2, NAN, 0.4, 0.8}, {-2.7, -0.4, 1, 1.1, 2.6}, "#555", "samples", 2.0);
  a.band({-1, 0, NAN, 0.5, 1}, {-3.5, -0.3, 0, 1.5, 2.5}, {-2.5, 0.5, 0, 2.5, 3.5}, "#1f77b4", "",
         0.2, 0.0);
  a.band({-1, 1}, {-1, 1}, {-0.5, 1.5}, "#2ca02c", "band", 0.3, 0.8);
  a.vline(0.25, "#000", "event", true);
  a.vline(NAN, "#000", "event", false);
  a.vline(-0.25, "#f0f", "", false);
  SvgPlot b("pin-b", 300, 160, "short");
  b.set_x_range(2.0, 12.0);
  b.set_y_range(5.0, 1.0);  // an empty range becomes [5, 6]
  b.line({0, 5, 10, 15}, {5.2, 5.8, 5.1, 5.9}, "#000", "x");
  const std::string sa = a.render(), sb = b.render();
  CHECK(sa.size() == 2520u);
  CHECK(fnv1a64(sa) == 0xc60526b6cedf45b1ULL);
  CHECK(sb.size() == 978u);
  CHECK(fnv1a64(sb) == 0xd27505a3d0050a5cULL);
}
