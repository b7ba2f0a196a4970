// The command line's vocabulary helpers (apps/ident/usage.hpp): the typo distance, the choice of
// a suggestion, the replacement of deprecated spellings.

#include <catch2/catch.hpp>

#include "usage.hpp"

using namespace ident::app;

TEST_CASE("edit_distance counts one edit per insertion, deletion, substitution or swap",
          "[cli][usage]") {
  CHECK(edit_distance("", "") == 0);
  CHECK(edit_distance("robot", "robot") == 0);
  CHECK(edit_distance("", "abc") == 3);
  CHECK(edit_distance("robto", "robot") == 1);        // adjacent swap
  CHECK(edit_distance("frictoin", "friction") == 1);  // adjacent swap
  CHECK(edit_distance("robt", "robot") == 1);         // insertion
  CHECK(edit_distance("robbot", "robot") == 1);       // deletion
  CHECK(edit_distance("rabot", "robot") == 1);        // substitution
  CHECK(edit_distance("kitten", "sitting") == 3);     // the textbook case
  for (const auto& [a, b] : {std::pair<const char*, const char*>{"--loss", "--log"},
                             {"payload", "paylaod"},
                             {"abc", "cab"}}) {
    CHECK(edit_distance(a, b) == edit_distance(b, a));
  }
}

TEST_CASE("closest_name suggests only a likely typo", "[cli][usage]") {
  const std::vector<std::string> options = {"--robot", "--log", "--loss", "--out", "--report"};
  CHECK(closest_name("--robto", options) == std::optional<std::string>("--robot"));
  CHECK(closest_name("--lgo", options) == std::optional<std::string>("--log"));  // first of equals
  CHECK(closest_name("--repo", options) == std::optional<std::string>("--report"));
  CHECK_FALSE(closest_name("--frobnicate", options));
  CHECK_FALSE(closest_name("--xyz", options));
}

TEST_CASE("replace_deprecated renames the subcommand's old spellings and maps their values",
          "[cli][usage]") {
  std::vector<std::string> notes;
  const auto out = replace_deprecated({"--robot", "r.yaml", "--mode", "joint-torque",
                                       "--config=d.yaml", "--mode=motor", "--", "--config"},
                                      "detect", notes);
  CHECK(out == std::vector<std::string>{"--robot", "r.yaml", "--source", "torque_sensor",
                                        "--detector=d.yaml", "--source=sensorless", "--",
                                        "--config"});
  REQUIRE(notes.size() == 2);  // once per spelling
  CHECK(notes[0] == "--mode is deprecated: use --source (docs/guide.md \"One vocabulary\")");
  CHECK(notes[1] == "--config is deprecated: use --detector (docs/guide.md \"One vocabulary\")");
  // Another subcommand's spelling is left alone: payload's --method is its own option.
  std::vector<std::string> none;
  CHECK(replace_deprecated({"--method", "static", "--solver", "huber"}, "payload", none) ==
        std::vector<std::string>{"--method", "static", "--loss", "huber"});
  CHECK(none.size() == 1);
}
