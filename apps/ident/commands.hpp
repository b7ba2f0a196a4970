#pragma once
// Options of each subcommand (filled by main.cpp, the only file that sees CLI11) and their runners.
// A runner returns the process exit code; bad input is reported by throwing ident::InputError
// (exit 1), bad usage by throwing UsageError (exit 2).

#include <stdexcept>
#include <cstddef>
#include <string>
#include <vector>

namespace ident::app {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct InspectOptions {
  std::string robot;
  std::vector<double> q;   // empty: zeros
  std::vector<double> dq;  // empty: zeros
  std::string format = "text";
};
int run_inspect(const InspectOptions& opt);

struct SimulateOptions {
  std::string robot;
  std::string out;
  std::string truth;  // default: <out without .csv>.truth.yaml
  std::string excitation = "friction";
  double duration = 60.0;
  double rate = 1000.0;
  int log_every = 1;
  int substeps = 4;
  unsigned long long seed = 1;
  std::string friction_model = "odd";
  bool stribeck = false;
  double stribeck_exponent = 0.0;  // delta of the dip; 0: the truth's (2 when drawn)
  bool no_friction = false;
  // Friction that changes (docs/simulator.md): warm-up temperatures (one value or one per joint;
  // any given switches the temperature model and the temp<j> columns on), per-°C coefficient k
  // (p_T = k p), load friction mu.
  std::vector<double> temperature_start;        // °C (default: the reference temperature)
  std::vector<double> temperature_rise;         // °C (default 0)
  std::vector<double> warmup_time;              // s, time constant (default 600)
  std::vector<double> temperature_coefficient;  // 1/°C
  double reference_temperature = 25.0;          // °C, T_ref of those coefficients
  std::vector<double> load_friction;            // mu (dimensionless)
  double payload_mass = 0.0;
  std::vector<double> payload_com;      // x,y,z in the tip frame
  std::vector<double> payload_inertia;  // ixx,iyy,izz[,ixy,ixz,iyz] about the com
  int pulses = -1;                      // -1: 6 per minute for --excitation collision, else 0
  double pulse_force = 60.0;
  int pulse_body = 0;
  std::vector<double> obstacle_at;  // times, s (one obstacle supported)
  double obstacle_radius = 0.05;
  double current_noise = 0.002;
  double encoder_counts = 1048576.0;
  double velocity_filter = 200.0;
  double jitter = 0.0;
  double drop = 0.0;
  bool log_torque = false;
  bool torque_sensor = false;          // tau_j<j> columns (joint torque sensors)
  double torque_sensor_noise = 0.001;  // sigma as a fraction of torque_limit
  double model_error = 0.05;
  double bandwidth = 10.0;
  bool truth_columns = false;
  std::string reaction;        // detector + reaction in the loop (none|stop|...); empty: off
  std::string friction_file;   // friction.yaml for that detector (default: no friction model)
  std::string detector_file;   // detector.yaml for it (default: thresholds 10 % of torque_limit)
  std::string true_robot;      // physics on this robot.yaml; the controller keeps --robot
  std::string friction_truth;  // truth.yaml or friction.yaml whose friction is simulated
  std::vector<unsigned long long> perturb_inertials;  // seed: a perturbed --robot is the truth
  std::string write_true_robot;  // where that perturbed robot.yaml (+ .urdf beside) is written
  std::string trajectory;        // traj.csv or traj.yaml to follow instead of --excitation
  bool whole_patterns = false;   // complete every excitation pattern (--duration a minimum)
  std::string command;           // the command line, recorded in the outputs
};
int run_simulate(const SimulateOptions& opt);

struct ExciteOptions {  // ident excite (docs/excite.md)
  std::string robot;
  std::string out;    // traj.csv; traj.yaml is written beside it
  std::string check;  // a log to score instead of designing
  std::string columns;
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string for_set = "friction,payload";
  double duration = 60.0;
  int harmonics = 5;
  double base_frequency = 0.1;
  double rate = 500.0;
  std::vector<double> start;
  unsigned long long seed = 1;
  std::vector<double> velocity_limit;
  std::vector<double> acceleration_limit{3.0};
  double margin = 0.05;
  int starts = 4;
  int max_evaluations = 60;
  double noise = 0.01;
  double deadband = 0.01;
  std::string write_random;  // the best random start as another traj.csv (+ .yaml)
  std::string report;        // HTML report of the design
  std::string urscript;      // URScript servoj program of the design
};
int run_excite(const ExciteOptions& opt);

}  // namespace ident::app
