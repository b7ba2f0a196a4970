#include "notes.hpp"

#include <fmt/ranges.h>

#include <cctype>
#include <cstdlib>

namespace ident::app {
namespace {

constexpr char kLogMark = '\x02';  // where a note names one of the logs
constexpr std::size_t kMaxRanges = 8;

bool is_word(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// "2-4, 6, 9-12" for sorted line numbers; at most kMaxRanges ranges, then "... (K more)".
std::string line_ranges(const std::vector<std::size_t>& lines) {
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  for (std::size_t l : lines) {
    if (!ranges.empty() && l == ranges.back().second + 1) {
      ranges.back().second = l;
    } else {
      ranges.emplace_back(l, l);
    }
  }
  std::string s;
  for (std::size_t i = 0; i < ranges.size() && i < kMaxRanges; ++i) {
    if (i > 0) s += ", ";
    const auto [a, b] = ranges[i];
    s += a == b ? std::to_string(a) : fmt::format("{}-{}", a, b);
  }
  if (ranges.size() > kMaxRanges) s += fmt::format(", ... ({} more)", ranges.size() - kMaxRanges);
  return s;
}

// "joint 3", "joints 1-6", "joints 1, 3, 5".
std::string joint_list(const std::set<int>& joints) {
  if (joints.size() == 1) return fmt::format("joint {}", *joints.begin());
  const bool contiguous = *joints.rbegin() - *joints.begin() + 1 == static_cast<int>(joints.size());
  if (contiguous) return fmt::format("joints {}-{}", *joints.begin(), *joints.rbegin());
  return fmt::format("joints {}", fmt::join(joints, ", "));
}

}  // namespace

void Notes::add_dropped_rows(const Log& log) {
  std::vector<DropReason> reasons;
  std::map<DropReason, std::vector<const DroppedRow*>> by_reason;
  std::size_t dropped = 0;
  for (const DroppedRow& r : log.dropped_rows) {
    if (r.reason == DropReason::kIncomplete) {
      incomplete_.emplace_back(log.path, r.line);
      continue;
    }
    if (by_reason.find(r.reason) == by_reason.end()) reasons.push_back(r.reason);
    by_reason[r.reason].push_back(&r);
    ++dropped;
  }
  if (dropped == 0) return;
  std::string text = fmt::format("{}: dropped {} of {} rows", log.path, dropped,
                                 log.n_samples() + log.dropped_rows.size());
  const char* sep = ": ";
  for (DropReason reason : reasons) {
    const auto& rows = by_reason[reason];
    std::vector<std::size_t> lines;
    for (const DroppedRow* r : rows) lines.push_back(r->line);
    text += fmt::format("{}{} at line{} {} (first: {} = {} at line {})", sep, to_string(reason),
                        lines.size() == 1 ? "" : "s", line_ranges(lines), rows.front()->field,
                        rows.front()->value, rows.front()->line);
    sep = "; ";
  }
  log_notes_.push_back(std::move(text));
}

void Notes::add(const std::string& note, const std::string& tag) {
  std::string text = note;
  int joint = 0;
  if (text.rfind("joint ", 0) == 0) {
    std::size_t p = 6;
    while (p < text.size() && is_digit(text[p])) ++p;
    if (p > 6 && text.compare(p, 2, ": ") == 0) {
      joint = std::atoi(text.c_str() + 6);
      text.erase(0, p + 2);
    }
  }
  std::set<std::string> logs;
  for (const std::string& path : paths_) {
    if (path.empty()) continue;
    for (std::size_t at = text.find(path); at != std::string::npos; at = text.find(path, at + 1)) {
      text.replace(at, path.size(), 1, kLogMark);
      logs.insert(path);
    }
  }
  bool log_prefix = false;
  if (text.size() >= 3 && text[0] == kLogMark && text.compare(1, 2, ": ") == 0) {
    log_prefix = true;
    text.erase(0, 3);
  }

  // Split into text pieces and numbers: a number starts after a non-word character (or a
  // leading '-' after a blank or '(') and ends before one.
  std::vector<std::string> pieces(1);
  std::vector<std::string> numbers;
  for (std::size_t i = 0; i < text.size();) {
    const bool after_word = i > 0 && (is_word(text[i - 1]) || text[i - 1] == '.');
    const bool sign = text[i] == '-' && i + 1 < text.size() && is_digit(text[i + 1]) &&
                      (i == 0 || text[i - 1] == ' ' || text[i - 1] == '(');
    if (after_word || !(is_digit(text[i]) || sign)) {
      pieces.back() += text[i++];
      continue;
    }
    std::size_t e = i + (sign ? 1 : 0);
    while (e < text.size() && is_digit(text[e])) ++e;
    if (e + 1 < text.size() && text[e] == '.' && is_digit(text[e + 1])) {
      ++e;
      while (e < text.size() && is_digit(text[e])) ++e;
    }
    if (e < text.size() && (text[e] == 'e' || text[e] == 'E')) {
      std::size_t x = e + 1;
      if (x < text.size() && (text[x] == '+' || text[x] == '-')) ++x;
      if (x < text.size() && is_digit(text[x])) {
        e = x;
        while (e < text.size() && is_digit(text[e])) ++e;
      }
    }
    if (e < text.size() && is_word(text[e])) {  // part of a word ("10e", "3rd"): text
      while (i < e) pieces.back() += text[i++];
      continue;
    }
    numbers.push_back(text.substr(i, e - i));
    pieces.emplace_back();
    i = e;
  }

  std::string key = tag + (log_prefix ? "\x01L" : "\x01-");
  for (const std::string& piece : pieces) key += piece + '\x01';
  auto [it, fresh] = kinds_.try_emplace(key);
  Kind& k = it->second;
  if (fresh) {
    order_.push_back(key);
    k.first = note;
    k.pieces = pieces;
    k.number_text = numbers;
    k.numbers.resize(numbers.size());
    k.log_prefix = log_prefix;
    k.tag = tag;
  }
  for (std::size_t s = 0; s < numbers.size(); ++s) {
    k.numbers[s].push_back(std::strtod(numbers[s].c_str(), nullptr));
  }
  if (joint > 0) k.joints.insert(joint);
  k.logs.insert(logs.begin(), logs.end());
  ++k.count;
}

std::string Notes::summarize(const Kind& k) {
  if (k.count == 1) return k.first;
  std::string s;
  for (std::size_t i = 0; i < k.pieces.size(); ++i) {
    for (char c : k.pieces[i]) {
      if (c != kLogMark) {
        s += c;
      } else {
        s += k.logs.size() == 1 ? *k.logs.begin() : std::string("each log");
      }
    }
    if (i + 1 == k.pieces.size()) break;
    const auto [lo, hi] = std::minmax_element(k.numbers[i].begin(), k.numbers[i].end());
    s += *lo == *hi ? k.number_text[i] : fmt::format("{:.3g}..{:.3g}", *lo, *hi);
  }
  std::string where = fmt::format("{} notes", k.count);
  if (!k.joints.empty()) where += ": " + joint_list(k.joints);
  if (!k.logs.empty()) {
    where += fmt::format("{}{} log{}", k.joints.empty() ? ": " : ", ", k.logs.size(),
                         k.logs.size() == 1 ? "" : "s");
  }
  return fmt::format("{} ({})", s, where);
}

void Notes::print() const {
  std::fflush(stdout);
  for (const std::string& n : log_notes_) fmt::print(stderr, "note: {}\n", n);
  if (incomplete_.size() == 1) {
    fmt::print(stderr, "note: {}: dropped its incomplete last line {} (cut short, no line end)\n",
               incomplete_[0].first, incomplete_[0].second);
  } else if (!incomplete_.empty()) {
    std::vector<std::string> where;
    for (const auto& [path, line] : incomplete_) where.push_back(fmt::format("{}:{}", path, line));
    fmt::print(stderr,
               "note: dropped the incomplete last line (cut short, no line end) of {} logs: {}\n",
               incomplete_.size(), fmt::join(where, ", "));
  }
  for (const std::string& key : order_) {
    const Kind& k = kinds_.at(key);
    fmt::print(stderr, "note{}: {}\n", k.tag, summarize(k));
  }
}

}  // namespace ident::app
