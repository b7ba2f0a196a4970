#pragma once
// The notes of one command, collected while it runs and printed on stderr after its result
// table, one line per kind:
// - rows the log reader dropped (Log::dropped_rows): one line per log and reason kind, with the
//   lines as ranges; incomplete last lines of all logs in one line;
// - the library's notes (fit results' `notes`): notes that differ only in their numbers, their
//   "joint N: " prefix and the log they name are one kind; a kind seen once is printed as it is,
//   else once with its numbers as "a" (all equal) or "a..b" (min..max) and the count, e.g.
//   "note: velocity deadband raised from 0.00682 to 0.00682 rad/s: ... (51 notes: joints 1-6,
//   17 logs)".

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ident/io/log.hpp"

namespace ident::app {

class Notes {
 public:
  /// Log paths that library notes may name (matched as text; longest first).
  void set_logs(const std::vector<std::string>& paths) {
    paths_ = paths;
    std::sort(paths_.begin(), paths_.end(),
              [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  }

  /// The rows `log` lost in reading, as notes.
  void add_dropped_rows(const Log& log);

  /// A library note (text without "note: "), printed as "note<tag>: ..." (tag e.g. " (static)").
  void add(const std::string& text, const std::string& tag = "");

  /// Prints every note on stderr ("note: ..." lines), after flushing stdout so that the result
  /// printed there comes first.
  void print() const;

 private:
  // Notes that differ only in numbers, "joint N: " and the log they name.
  struct Kind {
    std::string first;                         // the first note, printed alone for a single note
    std::vector<std::string> pieces;           // text between the numbers (numbers + 1 pieces)
    std::vector<std::vector<double>> numbers;  // per number slot: the values of every note
    std::vector<std::string> number_text;      // per slot: its text in the first note
    std::set<int> joints;
    std::set<std::string> logs;
    bool log_prefix = false;  // the note starts with "<log>: "
    std::string tag;
    std::size_t count = 0;
  };
  [[nodiscard]] static std::string summarize(const Kind& k);

  std::vector<std::string> paths_;
  std::vector<std::string> order_;  // kinds' keys, in order of first appearance
  std::map<std::string, Kind> kinds_;
  std::vector<std::string> log_notes_;                           // reader notes, one per log
  std::vector<std::pair<std::string, std::size_t>> incomplete_;  // path, line
};

}  // namespace ident::app
