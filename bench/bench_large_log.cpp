// Large input: time and peak memory of read_log and of `ident friction` end to end on generated
// 6-DoF logs of 1M and 10M rows (docs/performance.md, docs/reliability.md). Not a Google
// Benchmark: each measurement is one run in its own process (fork + wait4), so that its peak RSS
// (ru_maxrss) is that step's alone.
//
//   build/bench/ident_bench_large_log                    # 1M and 10M rows, in a temporary folder
//   build/bench/ident_bench_large_log --rows 1000000 --rows 3000000 --keep --dir /tmp/big
//
// The log: UR10e-class model (models/ur10e/robot.yaml), 1 kHz, columns t,q1..6,dq1..6,tau1..6
// with 6 decimals (~165 bytes per row: 10M rows = 1.7 GB). The motion is a sum of sines whose
// frequencies are whole multiples of 1/60 Hz, so q, dq and the inverse-dynamics torque repeat
// every 60 s: one period is computed (M ddq + c + g + an odd friction law), then repeated with the
// time running on and fresh noise on tau. The folder and the logs are removed at the end (unless
// --keep); nothing is committed.
//
// Printed per size: wall time and peak RSS of generating (for reference), of read_log alone, and
// of `ident friction --robot ur10e --log L --out F` (wall and CPU time, peak RSS), plus the size
// of the log's matrices (t, q, dq, tau: 19 doubles per row) to compare the peaks with. The reader
// copies the file chunk by chunk into a buffer per thread (docs/performance.md), so its peak RSS
// is about the matrices plus a chunk (32 MB) per thread.

#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"
#include "../tests/support/synthetic_log.hpp"

namespace fs = std::filesystem;
using namespace ident;

namespace {

constexpr double kRate = 1000.0;
constexpr int kPeriodSamples = 60000;  // 60 s

void append_fixed(std::string& out, double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  out.append(buf, res.ptr);
}

// One 60 s period of q, dq, tau (n x kPeriodSamples each) from the shared generator.
Log one_period(const RobotModel& model) {
  const double w0 = 2.0 * M_PI / 60.0;
  test::SineMotion motion;
  for (int j = 0; j < model.dof(); ++j) {
    motion.q0.push_back(0.0);
    motion.a.push_back({0.5, 0.08});
    motion.w.push_back({w0 * (3 + j), w0 * (11 + 2 * j)});
    motion.phi.push_back({static_cast<double>(j), 0.0});
  }
  JointFrictionParameters fr;
  fr.positive = {4.0, 0.0, {-1.0, 0.5, 6.0}};
  return test::inverse_dynamics_log(
      model, test::regular_times(kPeriodSamples, 1.0 / kRate), motion,
      [&fr](double, const Eigen::VectorXd&, const Eigen::VectorXd& dq, Eigen::VectorXd& tau) {
        for (Eigen::Index j = 0; j < tau.size(); ++j) {
          tau[j] += friction_torque(FrictionModelType::kOdd, fr, false, Region::kSlip, dq[j], 0.0);
        }
      });
}

void generate(const std::string& robot, const std::string& path, long rows) {
  const RobotModel model = RobotModel::load(robot);
  const int n = model.dof();
  const Log p = one_period(model);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::string head = "# generator: ident_bench_large_log\nt";
  for (const char* c : {"q", "dq", "tau"}) {
    for (int j = 1; j <= n; ++j) head += "," + std::string(c) + std::to_string(j);
  }
  head += "\n";
  std::fputs(head.c_str(), f);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::string buf;
  buf.reserve(1 << 22);
  for (long k = 0; k < rows; ++k) {
    const int c = static_cast<int>(k % kPeriodSamples);
    append_fixed(buf, static_cast<double>(k) / kRate);
    for (int j = 0; j < n; ++j) {
      buf += ',';
      append_fixed(buf, p.q(j, c));
    }
    for (int j = 0; j < n; ++j) {
      buf += ',';
      append_fixed(buf, p.dq(j, c));
    }
    for (int j = 0; j < n; ++j) {
      buf += ',';
      append_fixed(buf, p.tau(j, c) + noise(rng));
    }
    buf += '\n';
    if (buf.size() > (1u << 22) - 512) {
      std::fwrite(buf.data(), 1, buf.size(), f);
      buf.clear();
    }
  }
  std::fwrite(buf.data(), 1, buf.size(), f);
  if (std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::exit(1);
  }
}

int read_only(const std::string& path) {
  LogOptions o;
  o.n_joints = 6;
  const Log log = read_log(path, o);
  std::printf("%zu samples\n", log.n_samples());
  return log.n_samples() > 0 ? 0 : 1;
}

struct Measured {
  double seconds = 0.0;
  double cpu = 0.0;  // user + system, s: what a loaded machine does not inflate
  double peak_mb = 0.0;
  int status = 0;
};

// Runs argv in a child; wall time and the child's peak RSS.
Measured measure(std::vector<std::string> argv, bool quiet = true) {
  std::fflush(stdout);  // else the child's freopen would print our buffered lines again
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (quiet && std::freopen("/dev/null", "w", stdout) == nullptr) ::_exit(126);
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(s.data());
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  Measured m;
  struct rusage ru {};
  ::wait4(pid, &m.status, 0, &ru);
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  auto sec = [](const timeval& tv) {
    return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
  };
  m.cpu = sec(ru.ru_utime) + sec(ru.ru_stime);
  return m;
}

std::string self_exe() { return fs::read_symlink("/proc/self/exe").string(); }

}  // namespace

int main(int argc, char** argv) {
  const std::string robot = std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml";
  if (argc == 4 && std::strcmp(argv[1], "--generate") == 0) {
    generate(robot, argv[2], std::atol(argv[3]));
    return 0;
  }
  if (argc == 3 && std::strcmp(argv[1], "--read") == 0) return read_only(argv[2]);

  std::vector<long> sizes;
  fs::path dir;
  bool keep = false;
  std::string ident_exe = IDENT_EXE;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rows" && i + 1 < argc)
      sizes.push_back(std::atol(argv[++i]));
    else if (a == "--dir" && i + 1 < argc)
      dir = argv[++i];
    else if (a == "--ident" && i + 1 < argc)
      ident_exe = argv[++i];
    else if (a == "--keep")
      keep = true;
    else {
      std::fprintf(stderr, "usage: %s [--rows N]... [--dir D] [--keep] [--ident PATH]\n", argv[0]);
      return 2;
    }
  }
  if (sizes.empty()) sizes = {1'000'000, 10'000'000};
  const bool own_dir = dir.empty();
  if (own_dir) {
    std::string tmpl = (fs::temp_directory_path() / "ident_large_log_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      std::perror("mkdtemp");
      return 1;
    }
    dir = tmpl;
  }
  fs::create_directories(dir);
  const std::string self = self_exe();

  std::printf("%10s %8s | %7s %7s | %7s %7s %8s | %7s %7s %8s | %11s\n", "rows", "file MB", "gen s",
              "gen MB", "read s", "cpu s", "read MB", "fric s", "cpu s", "fric MB", "matrices MB");
  int status = 0;
  for (const long rows : sizes) {
    const std::string log = (dir / ("log_" + std::to_string(rows) + ".csv")).string();
    const std::string out = (dir / ("friction_" + std::to_string(rows) + ".yaml")).string();
    const Measured g = measure({self, "--generate", log, std::to_string(rows)});
    const double file_mb = static_cast<double>(fs::file_size(log)) / 1e6;
    const Measured r = measure({self, "--read", log});
    const Measured f =
        measure({ident_exe, "friction", "--robot", robot, "--log", log, "--out", out});
    const double matrices_mb = static_cast<double>(rows) * 19.0 * 8.0 / (1024.0 * 1024.0);
    std::printf("%10ld %8.0f | %7.1f %7.0f | %7.2f %7.2f %8.0f | %7.1f %7.1f %8.0f | %11.0f\n",
                rows, file_mb, g.seconds, g.peak_mb, r.seconds, r.cpu, r.peak_mb, f.seconds, f.cpu,
                f.peak_mb, matrices_mb);
    std::fflush(stdout);
    for (const Measured* m : {&g, &r, &f}) {
      if (!WIFEXITED(m->status) || WEXITSTATUS(m->status) != 0) status = 1;
    }
    if (!keep) {
      fs::remove(log);
      fs::remove(out);
    }
  }
  if (own_dir && !keep) fs::remove_all(dir);
  if (status != 0) std::fprintf(stderr, "a step failed (run it alone to see its message)\n");
  return status;
}
