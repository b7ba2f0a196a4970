#pragma once
// Strict YAML for ident's own file formats (robot.yaml, friction.yaml, payload.yaml,
// detector.yaml, column maps). Private to libident: yaml-cpp stays behind this header.
//
// Reading. load_file() / parse() give the document's root Node. A Node knows its file, its full
// key ("joints[2].gear_ratio", "" for the root) and its place, so every error it raises is one
// InputError (core/error.hpp):
//   "path:line:column: key 'joints[2].gear_ratio': expected a number, got 'fast'"
// (line and column 1-based; a place yaml-cpp does not know is left out). check_keys() rejects
// unknown keys, listing the allowed ones, and duplicate keys (yaml-cpp 0.7 keeps both entries of
// a duplicated key without a word; check_keys walks the mapping's keys). The typed getters
// (as_number, as_count, as_bool, as_string, as_vector, ...) fail at the node with what was
// expected and what was found.
//
// Writing. number() and str() give the text of one scalar for the writers' fixed layouts:
// number() is the shortest decimal that reads back to the same double (fmt's "{}"), ".nan",
// ".inf", "-.inf", and "0" for both zeros; str() is a plain scalar when YAML reads it back as the
// same string (a name, a relative or absolute path of letters, digits, '_', '.', '/', '-') and
// double-quoted with escapes otherwise (spaces, ':', '#', a leading digit, "true", "null", ...).

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace YAML {
class Node;
}

namespace ident::yaml {

class Node {
 public:
  // --- place and messages -----------------------------------------------------------------------
  [[nodiscard]] const std::string& file() const { return *file_; }
  /// Full key of this node ("joints[2].gear_ratio"); "" for the root.
  [[nodiscard]] const std::string& key() const { return key_; }
  /// 1-based place in the file; 0 when unknown.
  [[nodiscard]] std::size_t line() const;
  [[nodiscard]] std::size_t column() const;
  /// Throws InputError "file:line:column: key '<key>': <what>" (no "key" part for the root).
  [[noreturn]] void fail(std::string_view what) const;
  /// As fail(), naming `key` (a full key) instead of this node's own.
  [[noreturn]] void fail_as(std::string_view key, std::string_view what) const;

  // --- kind -------------------------------------------------------------------------------------
  [[nodiscard]] bool is_map() const;
  [[nodiscard]] bool is_sequence() const;
  [[nodiscard]] bool is_scalar() const;
  /// `~`, `null`, or no value at all.
  [[nodiscard]] bool is_null() const;
  /// A scalar written without quotes (`t: 1` is plain, `t: "1"` is not).
  [[nodiscard]] bool is_plain() const;
  /// Entries of a mapping or sequence; 0 for a scalar.
  [[nodiscard]] std::size_t size() const;
  /// The scalar's text as written ("" for a mapping or a sequence).
  [[nodiscard]] const std::string& scalar() const;

  // --- mappings ---------------------------------------------------------------------------------
  /// Rejects a duplicate key ("duplicate key") and a key not in `allowed` ("unknown key
  /// (allowed: a, b, c)"), in file order, at the key. @pre is_map().
  void check_keys(std::initializer_list<std::string_view> allowed) const;
  void check_keys(const std::vector<std::string>& allowed) const;
  /// As check_keys, with a test of one's own for a key and the message for one that fails it.
  void check_keys(const std::function<bool(const std::string&)>& allowed,
                  std::string_view unknown_message) const;
  /// The value of `key`, if present. @pre is_map() (else nullopt).
  [[nodiscard]] std::optional<Node> find(std::string_view key) const;
  /// The value of `key`; fails "key '<key>': missing" (at this mapping) when absent.
  [[nodiscard]] Node get(std::string_view key) const;
  /// Key and value nodes in file order; both carry the entry's full key. @pre is_map().
  [[nodiscard]] std::vector<std::pair<Node, Node>> entries() const;

  // --- sequences --------------------------------------------------------------------------------
  /// Entry i ("key[i]"). @pre is_sequence(), i < size().
  [[nodiscard]] Node at(std::size_t i) const;

  // --- typed values -----------------------------------------------------------------------------
  /// A non-empty string scalar.
  [[nodiscard]] std::string as_string() const;
  /// One of `allowed`: "expected one of a, b, got 'x'".
  [[nodiscard]] std::string as_one_of(std::initializer_list<std::string_view> allowed) const;
  /// Any number, .nan and .inf included.
  [[nodiscard]] double as_number() const;
  /// Any number, or null read as NaN (a statistic that is not known).
  [[nodiscard]] double as_number_or_nan() const;
  /// A finite number ("must be finite").
  [[nodiscard]] double as_finite() const;
  /// An integer.
  [[nodiscard]] long long as_integer() const;
  /// An integer >= 0.
  [[nodiscard]] std::size_t as_count() const;
  [[nodiscard]] bool as_bool() const;
  /// A list of non-empty strings.
  [[nodiscard]] std::vector<std::string> as_strings() const;
  /// A list of finite numbers, of any length: "expected a list of numbers<what>".
  [[nodiscard]] Eigen::VectorXd as_vector(std::string_view what = "") const;
  /// A list of exactly n finite numbers: "expected a list of <n> numbers<what>", and for a list of
  /// another length ", got <m>". `what` starts with a blank (" [x, y, z] (m)").
  [[nodiscard]] Eigen::VectorXd as_vector(std::size_t n, std::string_view what = "") const;
  /// Fails unless a list of exactly n entries, with the messages of as_vector(n, what); for lists
  /// whose entries are read one by one (a parameter may be null).
  void require_list(std::size_t n, std::string_view what = "") const;

 private:
  friend Node parse(std::string_view text, const std::string& path);
  Node(std::shared_ptr<const std::string> file, std::shared_ptr<const YAML::Node> node,
       std::string key);
  [[noreturn]] void fail_at(std::string_view key, std::string_view what) const;
  [[nodiscard]] std::string child_key(std::string_view name) const;

  std::shared_ptr<const std::string> file_;
  std::shared_ptr<const YAML::Node> node_;
  std::string key_;
};

/// Parses `text`; `path` names it in messages. A syntax error is
/// "path:line:column: YAML syntax error: <yaml-cpp's reason>". An empty document gives a null
/// root placed at 1:1.
[[nodiscard]] Node parse(std::string_view text, const std::string& path);
/// Reads and parses a file: "path: no such file", "path: cannot open", or as parse().
[[nodiscard]] Node load_file(const std::string& path);

// --- files of the wrong kind ---------------------------------------------------------------------
// Every ident file says what it is on its `format:` line, and a URDF in its `<robot>` element: a
// file of another kind than the reader's is diagnosed as that kind before its keys are checked
// (which would only say "unknown key"). parse() and load_file() diagnose any XML document (a
// URDF: "path:1:1: this is a URDF (XML, <robot name="ur10e">), not YAML; ..."); the overloads
// with `format` ("ident-friction/1") also a root mapping whose scalar `format:` names another
// format: "path:1:9: key 'format': this is a payload.yaml ('ident-payload/1', written by 'ident
// payload'), not a friction.yaml ('ident-friction/1')"; a format not known here (another
// version) is "expected 'ident-friction/1', got 'ident-friction/2'". A missing or non-scalar
// `format:` is left to the reader.

/// What a file of ident format `format` is ("a payload.yaml ('ident-payload/1', written by
/// 'ident payload')"), or "a file of format '<format>'" for a format not known here.
[[nodiscard]] std::string describe_format(std::string_view format);
[[nodiscard]] Node parse(std::string_view text, const std::string& path, std::string_view format);
[[nodiscard]] Node load_file(const std::string& path, std::string_view format);

// --- writing -------------------------------------------------------------------------------------

/// Shortest round-trip decimal; ".nan", ".inf", "-.inf"; "0" for +0 and -0.
[[nodiscard]] std::string number(double x);
/// As number(), with NaN written `null` (a value that is not known).
[[nodiscard]] std::string number_or_null(double x);
/// "[a, b, c]" of number() (or number_or_null() when `nan_as_null`).
[[nodiscard]] std::string list(const Eigen::Ref<const Eigen::VectorXd>& v,
                               bool nan_as_null = false);
/// A string scalar: plain when that reads back as the same string, else quoted().
[[nodiscard]] std::string str(std::string_view s);
/// Always double-quoted, with \" \\ \n \t \r and \xNN escapes.
[[nodiscard]] std::string quoted(std::string_view s);
/// "[a, "b c"]" of str().
[[nodiscard]] std::string list(const std::vector<std::string>& strings);

}  // namespace ident::yaml
