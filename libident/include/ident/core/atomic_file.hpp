#pragma once
// Atomic output: write to a temporary file in the destination's folder, then rename over the
// destination. A failed or interrupted run leaves either the old file or nothing, never half a
// file.
//
// One output: write_file_atomically(). Several outputs of one run (friction.yaml + report.html +
// metrics.yaml): an OutputSet, which checks every output against the inputs and against each other
// before the first byte is written, and renames them all together, so that a refused or failed
// output means no output at all:
//
//   OutputSet outs(inputs);
//   outs.add(o.out, format_friction_yaml(file));
//   if (!o.report.empty()) outs.add(o.report, html);
//   outs.commit();   // checks all, writes all temporaries, then renames them all
//
// Interruption: a program that calls remove_temporaries_on_signal() once at start-up gets a
// SIGINT/SIGTERM/SIGHUP handler that deletes the temporary files being written and then dies of
// the signal as it would have; the renames of an OutputSet are not interrupted half-way (the
// signal is acted on after the last one). Without it, or on SIGKILL, a hidden `.<name>.tmp-XXXXXX`
// file may stay behind; the destination is never half-written either way.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ident {

/// Writes `contents` to `path` atomically (temporary file in the same folder, fsync, rename).
/// @throws InputError naming `path` when the folder is not writable or the write fails.
/// @throws InputError when `path` is the same file as one of `inputs` (an input is never
///         overwritten).
void write_file_atomically(const std::string& path, std::string_view contents,
                           const std::vector<std::string>& inputs = {});

/// True when both paths name the same existing file (same device and inode).
[[nodiscard]] bool same_file(const std::string& a, const std::string& b);

/// Checks a run's outputs before anything is written. Each output must not be one of `inputs`
/// (the same file, or the same path once `.`/`..` are resolved, for an input that does not exist
/// yet), must differ from every other output, must not be an existing folder, and its folder must
/// exist and be writable.
/// @throws InputError naming the first output that fails, e.g.
///         "out/report.html: the same file as the output 'out/friction.yaml'".
void check_outputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

/// The outputs of one run, written together (see the top of this header).
class OutputSet {
 public:
  explicit OutputSet(std::vector<std::string> inputs = {});
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Stages one output (nothing touches the disk yet).
  void add(std::string path, std::string contents);

  /// check_outputs() on all staged outputs, then writes each to a temporary file in its folder
  /// (fsync), then renames them all. Any error before the renames removes every temporary file and
  /// leaves the destinations as they were.
  /// @throws InputError naming the output that failed.
  void commit();

  [[nodiscard]] const std::vector<std::string>& paths() const { return paths_; }

 private:
  std::vector<std::string> inputs_;
  std::vector<std::string> paths_;
  std::vector<std::string> contents_;
};

/// Installs, once per process, a handler for SIGINT, SIGTERM and SIGHUP (each only when its
/// disposition is still the default) that unlinks the temporary files the writers above have open
/// and then re-raises the signal with the default disposition. Meant for programs (the `ident`
/// binary); a library user with its own signal handling does not call it.
void remove_temporaries_on_signal();

/// While an object of this class lives, SIGINT/SIGTERM/SIGHUP caught by the handler of
/// remove_temporaries_on_signal() are held back and acted on when the last one is destroyed: a
/// group of writes that must all land (or none) is not cut in two.
class DeferSignals {
 public:
  DeferSignals();
  ~DeferSignals();
  DeferSignals(const DeferSignals&) = delete;
  DeferSignals& operator=(const DeferSignals&) = delete;
};

}  // namespace ident
