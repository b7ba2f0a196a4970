// The strict-YAML part's own promises (libident/src/yaml/strict_yaml.hpp): number() reads back
// to the same double, str() reads back to the same string, and the reader's places, duplicate
// and unknown keys, typed getters and size messages.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "ident/core/error.hpp"
#include "yaml/strict_yaml.hpp"

namespace yaml = ident::yaml;

namespace {

std::string error_of(const std::string& text, void (*read)(const yaml::Node&)) {
  try {
    read(yaml::parse(text, "t.yaml"));
  } catch (const ident::InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("yaml::number is the shortest text that reads back to the same double", "[yaml]") {
  CHECK(yaml::number(0.1) == "0.1");
  CHECK(yaml::number(6.6000000000000005) == "6.6000000000000005");
  CHECK(yaml::number(-0.0) == "0");
  CHECK(yaml::number(1e22) == "1e+22");
  CHECK(yaml::number(std::nan("")) == ".nan");
  CHECK(yaml::number_or_null(std::nan("")) == "null");
  CHECK(yaml::number(-std::numeric_limits<double>::infinity()) == "-.inf");
  std::mt19937_64 rng(17);
  for (int k = 0; k < 20000; ++k) {
    // Random bit patterns: every exponent, subnormals included (NaN and inf skipped).
    const std::uint64_t bits = rng();
    double x = 0.0;
    std::memcpy(&x, &bits, sizeof x);
    if (!std::isfinite(x)) continue;
    const std::string text = yaml::number(x);
    const double back = yaml::parse("v: " + text, "t.yaml").get("v").as_number();
    INFO(text);
    REQUIRE((back == x || (x == 0.0 && back == 0.0)));
  }
  const yaml::Node list =
      yaml::parse("v: " + yaml::list(Eigen::Vector3d(1.5, -2, 1e-300)), "t.yaml");
  CHECK(list.get("v").as_vector(3) == Eigen::Vector3d(1.5, -2, 1e-300));
}

TEST_CASE("yaml::str is plain only when YAML reads it back as the same string", "[yaml]") {
  CHECK(yaml::str("datasets/ur10e_friction.csv") == "datasets/ur10e_friction.csv");
  CHECK(yaml::str("../logs/run-2.csv") == "../logs/run-2.csv");
  CHECK(yaml::str("my logs/run 1.csv") == "\"my logs/run 1.csv\"");
  for (const std::string s : {"true",
                              "No",
                              "null",
                              "~",
                              "1",
                              "1e3",
                              ".nan",
                              ".inf",
                              "-1",
                              "a: b",
                              "#c",
                              "x #y",
                              "[a]",
                              "{a}",
                              "a,b",
                              "'q'",
                              "\"dq\"",
                              "back\\slash",
                              "tab\there",
                              "line\nbreak",
                              "C:\\logs\\a.csv",
                              " lead",
                              "trail ",
                              "-",
                              "- a",
                              "?",
                              "&anchor",
                              "*alias",
                              "!tag",
                              "|",
                              ">",
                              "%x",
                              "@x",
                              "`x",
                              "ünïcode/päth.csv",
                              "",
                              "0x10",
                              "2026-12-17"}) {
    const std::string text = "v: " + yaml::str(s);
    INFO(text);
    const yaml::Node v = yaml::parse(text, "t.yaml").get("v");
    if (s.empty()) {
      CHECK(v.is_scalar());
      CHECK(v.scalar().empty());
    } else {
      CHECK(v.as_string() == s);
    }
  }
}

TEST_CASE("yaml reader: places, duplicate and unknown keys, types, sizes", "[yaml]") {
  auto keys = [](const yaml::Node& r) { r.check_keys({"a", "b"}); };
  CHECK(error_of("a: 1\nb: 2\n", keys) == "no error");
  CHECK(error_of("a: 1\nc: 2\n", keys) == "t.yaml:2:1: key 'c': unknown key (allowed: a, b)");
  CHECK(error_of("a: 1\nb: 2\na: 3\n", keys) == "t.yaml:3:1: key 'a': duplicate key");
  CHECK(error_of("a: {x: 1, x: 2}\n", [](const yaml::Node& r) { r.get("a").check_keys({"x"}); }) ==
        "t.yaml:1:11: key 'a.x': duplicate key");
  CHECK(error_of("a: [1, 2]\n", [](const yaml::Node& r) {
          (void)r.get("a").as_vector(3, " (m)");
        }) == "t.yaml:1:4: key 'a': expected a list of 3 numbers (m), got 2");
  CHECK(error_of("a: [1, x]\n", [](const yaml::Node& r) { (void)r.get("a").as_vector(2); }) ==
        "t.yaml:1:8: key 'a[1]': expected a number, got 'x'");
  CHECK(error_of("a: .inf\n", [](const yaml::Node& r) { (void)r.get("a").as_finite(); }) ==
        "t.yaml:1:4: key 'a': must be finite");
  CHECK(error_of("a: -2\n", [](const yaml::Node& r) { (void)r.get("a").as_count(); }) ==
        "t.yaml:1:4: key 'a': expected a non-negative integer, got -2");
  CHECK(error_of("a: 2.5\n", [](const yaml::Node& r) { (void)r.get("a").as_integer(); }) ==
        "t.yaml:1:4: key 'a': expected an integer, got '2.5'");
  CHECK(error_of("a: maybe\n", [](const yaml::Node& r) { (void)r.get("a").as_bool(); }) ==
        "t.yaml:1:4: key 'a': expected true or false, got 'maybe'");
  CHECK(error_of("a: c\n", [](const yaml::Node& r) {
          (void)r.get("a").as_one_of({"x", "y"});
        }) == "t.yaml:1:4: key 'a': expected one of x, y, got 'c'");
  CHECK(error_of("a:\n  - {b: 1}\n", [](const yaml::Node& r) {
          (void)r.get("a").at(0).get("c");
        }) == "t.yaml:2:5: key 'a[0].c': missing");
  CHECK(error_of("", [](const yaml::Node& r) { r.fail("empty"); }) == "t.yaml:1:1: empty");
  CHECK(error_of("a: [1\n", keys).rfind("t.yaml:2:1: YAML syntax error: ", 0) == 0);
  const yaml::Node r = yaml::parse("a: 1\nt: \"1\"\n", "t.yaml");
  CHECK(r.get("a").is_plain());
  CHECK_FALSE(r.get("t").is_plain());
  CHECK_FALSE(r.find("zz").has_value());
  CHECK_THROWS_WITH(yaml::load_file("/nonexistent/x.yaml"), "/nonexistent/x.yaml: no such file");
}
