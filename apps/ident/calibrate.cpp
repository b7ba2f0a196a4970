// ident calibrate: dynamics, friction, payload and detector thresholds in one folder.

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "calibrate_options.hpp"
#include "commands.hpp"
#include "dynamics_options.hpp"
#include "friction_options.hpp"
#include "payload_options.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/report/calibration_yaml.hpp"
#include "ident/report/checksum.hpp"
#include "ident/report/svg.hpp"

namespace ident::app {
namespace {

namespace fs = std::filesystem;

std::string absolute(const std::string& p) { return p.empty() ? p : fs::absolute(p).string(); }

std::vector<std::string> absolute(const std::vector<std::string>& ps) {
  std::vector<std::string> out;
  for (const auto& p : ps) out.push_back(absolute(p));
  return out;
}

/// The working directory set to `dir` while it lives (the stages then write short relative paths,
/// and the files they write name each other relative to the folder).
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const fs::path& dir) : old_(fs::current_path()) {
    fs::current_path(dir);
  }
  ~WorkingDirectory() {
    std::error_code ec;
    fs::current_path(old_, ec);
  }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  fs::path old_;
};

/// A hidden sibling of `out` to build the folder in; removed unless release()d.
class StagingFolder {
 public:
  explicit StagingFolder(const fs::path& out) {
    const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    std::string tmpl = (parent / ("." + out.filename().string() + ".partial-XXXXXX")).string();
    if (!mkdtemp(tmpl.data()))
      throw InputError(fmt::format("{}: cannot create a folder beside it", out.string()));
    path_ = tmpl;
  }
  ~StagingFolder() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  fs::path path_;
};

/// Runs `stage`, its stdout shown and also kept: the summary page shows what each stage printed.
template <class F>
std::string run_captured(const std::string& title, F&& stage) {
  fmt::print("== {} ==\n", title);
  std::fflush(stdout);
  std::FILE* tmp = std::tmpfile();
  const int saved = tmp ? dup(fileno(stdout)) : -1;
  if (saved < 0) throw InputError("calibrate: cannot keep a stage's output (temporary file)");
  dup2(fileno(tmp), fileno(stdout));
  std::string text;
  bool restored = false;
  auto restore = [&] {
    if (restored) return;
    restored = true;
    std::fflush(stdout);
    dup2(saved, fileno(stdout));
    close(saved);
    std::rewind(tmp);
    char buf[4096];
    std::size_t got;
    while ((got = std::fread(buf, 1, sizeof buf, tmp)) > 0) text.append(buf, got);
    std::fclose(tmp);
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
  };
  try {
    const int rc = stage();
    restore();
    if (rc != 0) throw InputError(fmt::format("calibrate: the {} stage failed", title));
  } catch (...) {
    restore();
    throw;
  }
  return text;
}

struct StageOutput {
  std::string name;    // dynamics, friction, ...
  std::string report;  // its HTML page in the folder
  std::string text;    // what it printed
};

/// The read options every stage shares.
template <class O>
void set_read_options(const CalibrateOptions& c, O& o, const std::string& columns) {
  o.columns = columns;
  o.skip_rows = c.skip_rows;
  o.allow_nan = c.allow_nan;
  o.drop_invalid_rows = c.drop_invalid_rows;
}

std::string summary_page(const CalibrateOptions& c, const report::CalibrationFile& cal,
                         const std::vector<StageOutput>& stages) {
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ident calibrate</title>\n"
      "<style>body{font-family:sans-serif;margin:2em;max-width:72em}pre{background:#f6f6f6;"
      "padding:0.6em;overflow-x:auto}td,th{border:1px solid #bbb;padding:2px 8px}"
      "table{border-collapse:collapse}</style></head><body>\n<h1>Calibration</h1>\n";
  h += fmt::format("<p>robot: {}<br>command: <code>{}</code><br>version: {}</p>\n",
                   report::xml_escape(c.robot), report::xml_escape(c.command),
                   report::xml_escape(c.version));
  h += "<h2>Files</h2>\n<table><tr><th>file</th><th>what</th></tr>\n";
  auto row = [&](const std::string& file, const char* what) {
    if (!file.empty())
      h += fmt::format("<tr><td><a href=\"{0}\">{0}</a></td><td>{1}</td></tr>\n",
                       report::xml_escape(file), what);
  };
  row(cal.robot == c.robot ? "" : cal.robot, "corrected robot.yaml (URDF beside it)");
  row(cal.friction, "friction.yaml: joint friction");
  row(cal.payload, "payload.yaml: payload mass and centre of mass");
  row(cal.detector, "detector.yaml: detector thresholds");
  row("calibration.yaml", "inputs (content checksums), read options, version");
  h += "</table>\n";
  for (const StageOutput& s : stages) {
    h += fmt::format("<h2>{0}</h2>\n<p>details: <a href=\"{1}\">{1}</a></p>\n<pre>{2}</pre>\n",
                     report::xml_escape(s.name), report::xml_escape(s.report),
                     report::xml_escape(s.text));
  }
  h += "<h2>Inputs</h2>\n<table><tr><th>role</th><th>file</th><th>bytes</th><th>FNV-1a</th></tr>\n";
  for (const auto& in : cal.inputs) {
    h +=
        fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                    report::xml_escape(in.role), report::xml_escape(in.path), in.bytes, in.fnv1a64);
  }
  h += "</table>\n</body></html>\n";
  return h;
}

/// Checks the options and the destination before any stage runs.
void check_calibrate_options(const CalibrateOptions& o) {
  if (o.logs.empty()) throw UsageError("--log: at least one log is needed");
  if (o.payload_mass != 0.0 && o.payload_logs.empty())
    throw UsageError("--payload-mass needs --payload-log (logs recorded with that mass)");
  if (o.payload_mass < 0.0) throw UsageError("--payload-mass must be positive (kg)");
  if (o.out.empty()) throw UsageError("--out: the folder to write is required");
  if (fs::exists(o.out)) {
    if (!fs::is_directory(o.out)) throw InputError(o.out + ": exists and is not a folder");
    if (!fs::exists(fs::path(o.out) / "calibration.yaml"))
      throw InputError(o.out + ": exists and is not a calibration folder: not replaced");
    if (!o.force)
      throw InputError(o.out + ": exists (give --force to replace this calibration folder)");
  }
}

/// Moves the finished folder to `out`, replacing an older calibration folder there.
void publish(const fs::path& staged, const fs::path& out) {
  DeferSignals defer;
  if (fs::exists(out)) {
    StagingFolder old(out);  // an empty hidden sibling: the old folder goes in its place
    fs::remove(old.path());
    fs::rename(out, old.path());
    fs::rename(staged, out);
    return;  // `old` removes the previous calibration
  }
  fs::rename(staged, out);
}

}  // namespace

int run_calibrate(const CalibrateOptions& given) {
  check_calibrate_options(given);
  CalibrateOptions c = given;
  c.robot = absolute(c.robot);
  c.columns = absolute(c.columns);
  c.logs = absolute(c.logs);
  c.payload_logs = absolute(c.payload_logs);
  c.validate = absolute(c.validate);

  report::CalibrationFile cal;
  cal.version = c.version;
  cal.command = c.command;
  cal.robot_given = c.robot;
  cal.skip_rows = c.skip_rows;
  cal.allow_nan = c.allow_nan;
  cal.drop_invalid_rows = c.drop_invalid_rows;
  cal.torque_timing = c.torque_timing;
  auto input = [&](const char* role, const std::string& path) {
    const report::FileChecksum sum = report::checksum_file(path);
    cal.inputs.push_back({role, path, sum.bytes, sum.fnv1a64});
  };
  input("robot", c.robot);
  if (!c.columns.empty()) input("columns", c.columns);
  for (const auto& p : c.logs) input("log", p);
  for (const auto& p : c.payload_logs) input("payload_log", p);
  for (const auto& p : c.validate) input("validate", p);

  const fs::path out = fs::absolute(c.out);
  StagingFolder staging(out);
  std::vector<StageOutput> stages;
  {
    WorkingDirectory cwd(staging.path());
    std::string columns;
    if (!c.columns.empty()) {
      fs::copy_file(c.columns, "columns.yaml");
      columns = cal.columns = "columns.yaml";
    }
    std::string robot = c.robot;
    if (!c.no_dynamics) {
      DynamicsOptions d;
      d.robot = c.robot;
      d.logs = c.logs;
      d.out = "robot.yaml";
      set_read_options(c, d, columns);
      d.torque_timing = c.torque_timing;
      d.validate = c.validate;
      d.report = "dynamics.html";
      d.metrics = "dynamics-metrics.yaml";
      if (c.payload_mass > 0.0) {
        d.payload_logs = c.payload_logs;
        d.payload_mass = c.payload_mass;
      }
      d.command = c.command;
      d.version = c.version;
      stages.push_back(
          {"dynamics", d.report, run_captured("dynamics", [&] { return run_dynamics(d); })});
      robot = "robot.yaml";
    }
    cal.robot = robot;

    FrictionOptions f;
    f.robot = robot;
    f.logs = c.logs;
    f.out = cal.friction = "friction.yaml";
    set_read_options(c, f, columns);
    f.torque_timing = c.torque_timing;
    f.validate = c.validate;
    f.report = "friction.html";
    f.metrics = "friction-metrics.yaml";
    f.command = c.command;
    f.version = c.version;
    stages.push_back(
        {"friction", f.report, run_captured("friction", [&] { return run_friction(f); })});

    if (!c.payload_logs.empty()) {
      PayloadOptions p;
      p.robot = robot;
      p.friction = f.out;
      p.logs = c.payload_logs;
      p.out = cal.payload = "payload.yaml";
      set_read_options(c, p, columns);
      p.report = "payload.html";
      p.metrics = "payload-metrics.yaml";
      p.command = c.command;
      p.version = c.version;
      stages.push_back(
          {"payload", p.report, run_captured("payload", [&] { return run_payload(p); })});
    }

    DetectOptions t;
    t.robot = robot;
    t.friction = f.out;
    t.log = c.validate.empty() ? c.logs.front() : c.validate.front();
    t.out = "events.csv";
    t.calibration_logs = c.logs;  // thresholds from friction.yaml's envelopes; false alarms here
    t.write_config = cal.detector = "detector.yaml";
    set_read_options(c, t, columns);
    t.report = "detect.html";
    t.command = c.command;
    t.version = c.version;
    stages.push_back(
        {"detector", t.report, run_captured("detector", [&] { return run_detect(t); })});

    for (const StageOutput& s : stages) cal.stages.push_back(s.name);
    cal.report = "report.html";
    OutputSet files;
    files.add("calibration.yaml", report::format_calibration_yaml(cal));
    files.add(cal.report, summary_page(c, cal, stages));
    files.commit();
  }
  publish(staging.path(), out);
  staging.release();
  fmt::print("calibration -> {}/ ({}; summary {}/report.html)\n", c.out,
             fmt::join(cal.stages, ", "), c.out);
  return 0;
}

namespace {

/// The calibration's read options where `o` has none of its own.
template <class O>
void fill_read_options(const report::CalibrationFile& cal, O& o) {
  if (o.columns.empty()) o.columns = cal.columns;
  if (o.skip_rows == 0) o.skip_rows = cal.skip_rows;
  o.allow_nan = o.allow_nan || cal.allow_nan;
  o.drop_invalid_rows = o.drop_invalid_rows || cal.drop_invalid_rows;
}

}  // namespace

void apply_calibration(const std::string& dir, DetectOptions& o) {
  const report::CalibrationFile cal = report::read_calibration_dir(dir);
  if (o.robot.empty()) o.robot = cal.robot;
  if (o.friction.empty()) o.friction = cal.friction;
  if (o.config.empty() && o.threshold.empty() && o.write_config.empty()) o.config = cal.detector;
  fill_read_options(cal, o);
  if (!cal.payload.empty() && o.payload.empty()) {
    fmt::print(stderr, "note: {} not applied: give --payload {} when that payload is mounted\n",
               cal.payload, cal.payload);
  }
}

void apply_calibration(const std::string& dir, ValidateOptions& o) {
  const report::CalibrationFile cal = report::read_calibration_dir(dir);
  if (o.robot.empty()) o.robot = cal.robot;
  if (o.friction.empty()) o.friction = cal.friction;
  fill_read_options(cal, o);
}

}  // namespace ident::app
