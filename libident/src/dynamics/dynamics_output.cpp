// Text of the corrected robot.yaml, URDF, base-parameter YAML and metrics (see the header).

#include "ident/dynamics/dynamics_output.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "ident/core/error.hpp"
#include "ident/dynamics/pseudo_inertia.hpp"
#include "ident/dynamics/regressor.hpp"
#include "ident/report/svg.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident {
namespace {

// Full precision: a body written is the body identified (a thin one stays realizable).
std::string g17(double v) { return fmt::format("{:.17g}", v); }

using yaml::quoted;
// Shortest round-trip decimals: the robot.yaml written holds exactly the values identified.
std::string yaml_number(double v) { return yaml::number(v); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// [begin, end) ranges of <!-- --> comments.
std::vector<std::pair<std::size_t, std::size_t>> comments(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t p = s.find("<!--"); p != std::string::npos; p = s.find("<!--", p)) {
    const std::size_t e = s.find("-->", p + 4);
    const std::size_t end = e == std::string::npos ? s.size() : e + 3;
    out.emplace_back(p, end);
    p = end;
  }
  return out;
}

bool in_comment(const std::vector<std::pair<std::size_t, std::size_t>>& c, std::size_t pos) {
  for (const auto& [b, e] : c) {
    if (pos >= b && pos < e) return true;
  }
  return false;
}

/// Next "<tag" (followed by space, '>' or '/') at or after `from`, outside comments.
std::size_t find_tag(const std::string& s, const std::string& tag, std::size_t from,
                     const std::vector<std::pair<std::size_t, std::size_t>>& c) {
  const std::string open = "<" + tag;
  for (std::size_t p = s.find(open, from); p != std::string::npos; p = s.find(open, p + 1)) {
    const std::size_t q = p + open.size();
    if (q < s.size() &&
        (s[q] == ' ' || s[q] == '>' || s[q] == '/' || s[q] == '\t' || s[q] == '\n' ||
         s[q] == '\r') &&
        !in_comment(c, p))
      return p;
  }
  return std::string::npos;
}

std::string attribute(const std::string& tag_text, const std::string& name) {
  for (const char quote : {'"', '\''}) {
    for (const std::string pre : {" ", "\t", "\n", "\r"}) {
      const std::string key = pre + name + "=" + quote;
      const std::size_t p = tag_text.find(key);
      if (p == std::string::npos) continue;
      const std::size_t b = p + key.size();
      const std::size_t e = tag_text.find(quote, b);
      if (e != std::string::npos) return tag_text.substr(b, e - b);
    }
  }
  return {};
}

std::string inertial_element(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& ic,
                             const std::string& indent) {
  return fmt::format(
      "<inertial>\n{0}  <origin xyz=\"{1} {2} {3}\" rpy=\"0 0 0\"/>\n{0}  <mass value=\"{4}\"/>\n"
      "{0}  <inertia ixx=\"{5}\" ixy=\"{6}\" ixz=\"{7}\" iyy=\"{8}\" iyz=\"{9}\" "
      "izz=\"{10}\"/>\n{0}</inertial>",
      indent, g17(c.x()), g17(c.y()), g17(c.z()), g17(m), g17(ic(0, 0)), g17(ic(0, 1)),
      g17(ic(0, 2)), g17(ic(1, 1)), g17(ic(1, 2)), g17(ic(2, 2)));
}

}  // namespace

std::string replace_link_inertial(const std::string& urdf, const std::string& link,
                                  const std::string& inertial, const std::string& where) {
  const auto c = comments(urdf);
  for (std::size_t p = find_tag(urdf, "link", 0, c); p != std::string::npos;
       p = find_tag(urdf, "link", p + 1, c)) {
    const std::size_t close = urdf.find('>', p);
    if (close == std::string::npos) break;
    const std::string tag = urdf.substr(p, close + 1 - p);
    if (attribute(tag, "name") != link) continue;
    // Indentation of the <link> line, for inserted text.
    const std::size_t line = urdf.rfind('\n', p);
    const std::string indent = urdf.substr(line == std::string::npos ? 0 : line + 1,
                                           p - (line == std::string::npos ? 0 : line + 1));
    const std::string child_indent = indent + "  ";
    if (urdf[close - 1] == '/') {  // <link name="x"/>
      if (inertial.empty()) return urdf;
      const std::string open = tag.substr(0, tag.size() - 2);
      std::string trimmed = open;
      while (!trimmed.empty() && (trimmed.back() == ' ' || trimmed.back() == '\t'))
        trimmed.pop_back();
      return urdf.substr(0, p) + trimmed + ">\n" + child_indent + inertial + "\n" + indent +
             "</link>" + urdf.substr(close + 1);
    }
    const std::size_t end = urdf.find("</link>", close);
    if (end == std::string::npos)
      throw InputError(fmt::format("{}: link '{}': no </link>", where, link));
    const std::size_t ib = find_tag(urdf, "inertial", close, c);
    if (ib != std::string::npos && ib < end) {
      const std::size_t iclose = urdf.find('>', ib);
      std::size_t ie;
      if (urdf[iclose - 1] == '/') {
        ie = iclose + 1;
      } else {
        const std::size_t e = urdf.find("</inertial>", iclose);
        if (e == std::string::npos || e > end)
          throw InputError(fmt::format("{}: link '{}': no </inertial>", where, link));
        ie = e + std::string("</inertial>").size();
      }
      if (!inertial.empty()) {
        const std::size_t l2 = urdf.rfind('\n', ib);
        const std::string ind2 = urdf.substr(l2 == std::string::npos ? 0 : l2 + 1,
                                             ib - (l2 == std::string::npos ? 0 : l2 + 1));
        std::string text = inertial;
        // Re-indent the replacement to the old element's indentation.
        std::string re;
        for (char ch : text) {
          re += ch;
          if (ch == '\n')
            re += ind2.find_first_not_of(" \t") == std::string::npos ? ind2 : std::string();
        }
        return urdf.substr(0, ib) + re + urdf.substr(ie);
      }
      // Remove the element and its line when it stands alone on it.
      std::size_t b = ib, e = ie;
      const std::size_t l2 = urdf.rfind('\n', ib);
      if (l2 != std::string::npos &&
          urdf.substr(l2 + 1, ib - l2 - 1).find_first_not_of(" \t") == std::string::npos &&
          e < urdf.size() && urdf[e] == '\n') {
        b = l2 + 1;
        e += 1;
      }
      return urdf.substr(0, b) + urdf.substr(e);
    }
    if (inertial.empty()) return urdf;
    return urdf.substr(0, close + 1) + "\n" + child_indent + inertial + urdf.substr(close + 1);
  }
  throw InputError(fmt::format("{}: no <link name=\"{}\"> element found in the text", where, link));
}

std::string format_corrected_robot_yaml(const DynamicsOutputInputs& in) {
  const RobotModel& model = *in.model;
  const auto& drives = model.drives();
  const Eigen::VectorXd& pi = in.fit->corrected.pi;
  const int n = model.dof();
  std::string s = "format: ident-robot/1\n";
  s += fmt::format(
      "# written by ident dynamics{} from {} (docs/dynamics.md): inertials of the chain\n",
      in.version.empty() ? "" : " " + in.version, model.robot_yaml_path());
  s += "# in the URDF below and every armature identified; everything else as in the input.\n";
  if (!in.command.empty()) s += fmt::format("# command: {}\n", in.command);
  s += fmt::format("urdf: {}\n", in.urdf_file_name);
  s += fmt::format("base_link: {}\ntip_link: {}\n", model.base_link(), model.tip_link());
  const Eigen::Vector3d& g = model.gravity();
  s += fmt::format("gravity: [{}, {}, {}]\n", yaml_number(g.x()), yaml_number(g.y()),
                   yaml_number(g.z()));
  s += "joints:\n";
  for (int j = 0; j < n; ++j) {
    const JointDrive& d = drives[static_cast<std::size_t>(j)];
    s += fmt::format("  - name: {}\n", d.name);
    if (in.drive_gain) {
      s += fmt::format("    drive_gain: {}\n", yaml_number((*in.drive_gain)[j]));
    } else {
      if (d.gear_ratio) s += fmt::format("    gear_ratio: {}\n", yaml_number(*d.gear_ratio));
      if (d.torque_constant)
        s += fmt::format("    torque_constant: {}\n", yaml_number(*d.torque_constant));
      if (d.drive_gain) s += fmt::format("    drive_gain: {}\n", yaml_number(*d.drive_gain));
    }
    s += fmt::format("    armature: {}\n", yaml_number(pi[10 * n + j]));
    if (d.torque_limit) s += fmt::format("    torque_limit: {}\n", yaml_number(*d.torque_limit));
  }
  return s;
}

std::string format_corrected_urdf(const DynamicsOutputInputs& in) {
  const RobotModel& model = *in.model;
  std::string text = read_text(model.urdf_path());
  const int n = model.dof();
  for (int k = 0; k < n; ++k) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(k)];
    const Vector10d p = in.fit->corrected.pi.segment<10>(10 * k);
    const double m = p[0];
    const Eigen::Vector3d c = p.segment<3>(1) / m;
    Eigen::Matrix3d io;
    io << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
    const Eigen::Matrix3d ic =
        io - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    text = replace_link_inertial(text, b.link, inertial_element(m, c, ic, ""), model.urdf_path());
    for (const std::string& folded : b.folded_links)
      text = replace_link_inertial(text, folded, "", model.urdf_path());
  }
  return text;
}

std::string format_base_parameter_yaml(const DynamicsOutputInputs& in) {
  const RobotModel& model = *in.model;
  const DynamicsFitResult& f = *in.fit;
  const int r = f.base.rank;
  std::string s = "format: ident-base-parameters/1\n";
  s += "# Base parameters beta = K pi of the rigid-body model (docs/dynamics.md §2): each is the\n";
  s += "# combination of link parameters it names (m k, m k cx k = first moment, I.. k about the "
       "link\n";
  s += "# frame origin, Ia k = armature; kg, kg*m, kg*m^2). value: of the physically consistent "
       "fit;\n";
  s += "# ls: least squares, with 1-sigma; urdf: the input's. held: directions the logs do not "
       "excite.\n";
  if (!in.command.empty()) s += fmt::format("# command: {}\n", in.command);
  s += fmt::format("robot: {}\n", quoted(model.robot_yaml_path()));
  s += fmt::format("rank: {}\nparameters: {}\n", r, f.base.parameters);
  s += fmt::format("condition_number: {}\n", yaml_number(f.condition));
  s += fmt::format("random_state_condition_number: {}\n", yaml_number(f.base.condition));
  s += fmt::format(
      "samples: {}\nprior_weight_note: the prior is the entropic divergence to the URDF body\n",
      f.samples);
  s += "base_parameters:\n";
  for (int i = 0; i < r; ++i) {
    s += fmt::format("  - combination: {}\n", quoted(f.base.names[static_cast<std::size_t>(i)]));
    s += fmt::format("    value: {}\n    ls: {}\n    stderr: {}\n    urdf: {}\n",
                     yaml_number(f.beta[i]), yaml_number(f.beta_ls[i]),
                     yaml_number(f.beta_ls_stderr[i]), yaml_number(f.beta_urdf[i]));
  }
  s += "held_at_prior:\n";
  if (f.held.empty()) s += "  []\n";
  for (int h : f.held) {
    const Eigen::VectorXd v = f.excitation.directions.col(h);
    const double top = v.cwiseAbs().maxCoeff();
    s += fmt::format("  - relative_excitation: {}\n    direction:\n",
                     yaml_number(f.excitation.lambda[h]));
    for (int i = 0; i < r; ++i) {
      if (std::abs(v[i]) >= 0.1 * top)
        s +=
            fmt::format("      - {{base: {}, weight: {}}}\n",
                        quoted(f.base.names[static_cast<std::size_t>(i)]), yaml_number(v[i] / top));
    }
  }
  s += "relative_excitation: [";
  for (int i = 0; i < r; ++i) s += (i ? ", " : "") + fmt::format("{:.3g}", f.excitation.lambda[i]);
  s += "]\n";
  // Friction fitted jointly with the body (slip law only: static friction is not in these rows).
  s += "# friction: the slip-law parameters fitted jointly with the body "
       "(observe/friction_model.hpp\n";
  s += "# column order; static friction is a rest quantity and not fitted here: 0)\nfriction:\n";
  for (int j = 0; j < model.dof(); ++j) {
    const Eigen::VectorXd& th = f.corrected.friction[static_cast<std::size_t>(j)];
    s += fmt::format("  - joint: {}\n    theta: [",
                     model.bodies()[static_cast<std::size_t>(j)].joint);
    for (Eigen::Index c = 0; c < th.size(); ++c) s += (c ? ", " : "") + yaml_number(th[c]);
    s += "]\n";
  }
  s += "links:\n";
  for (int k = 0; k < model.dof(); ++k) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(k)];
    const Vector10d p = f.corrected.pi.segment<10>(10 * k);
    s += fmt::format("  - link: {}\n    divergence_to_urdf: {}\n    mass_urdf: {}\n    mass: {}\n",
                     b.link, yaml_number(f.divergence[k]), yaml_number(b.mass), yaml_number(p[0]));
    const Eigen::Vector3d c = p.segment<3>(1) / p[0];
    s += fmt::format("    com_urdf: [{}, {}, {}]\n    com: [{}, {}, {}]\n", yaml_number(b.com.x()),
                     yaml_number(b.com.y()), yaml_number(b.com.z()), yaml_number(c.x()),
                     yaml_number(c.y()), yaml_number(c.z()));
    s += fmt::format("    armature_urdf: {}\n    armature: {}\n",
                     yaml_number(model.drives()[static_cast<std::size_t>(k)].armature),
                     yaml_number(f.corrected.pi[10 * model.dof() + k]));
  }
  return s;
}

std::string format_dynamics_metrics(const DynamicsOutputInputs& in,
                                    const std::vector<JointPrediction>& vn,
                                    const std::vector<JointPrediction>& vc) {
  const RobotModel& model = *in.model;
  const DynamicsFitResult& f = *in.fit;
  std::string s = "format: ident-dynamics-metrics/1\n";
  auto block = [&](const char* key, const std::vector<JointPrediction>& nom,
                   const std::vector<JointPrediction>& cor) {
    s += fmt::format("{}:\n", key);
    for (std::size_t j = 0; j < nom.size(); ++j) {
      s += fmt::format(
          "  - joint: {}\n    rows: {}\n    nominal: {{rms: {}, r2: {}}}\n    corrected: {{rms: "
          "{}, r2: {}}}\n",
          model.bodies()[j].joint, nom[j].rows, yaml_number(nom[j].rms), yaml_number(nom[j].r2),
          yaml_number(cor[j].rms), yaml_number(cor[j].r2));
    }
  };
  block("fit", f.fit_nominal, f.fit_corrected);
  if (!vn.empty()) block("validate", vn, vc);
  s += fmt::format("rank: {}\ncondition_number: {}\nheld: {}\n", f.base.rank,
                   yaml_number(f.condition), f.held.size());
  return s;
}

namespace {

std::string html_escape(const std::string& in) { return report::xml_escape(in); }

std::string cell(double v, int precision = 4) {
  if (!std::isfinite(v)) return "<td>-</td>";
  return fmt::format("<td>{:.{}g}</td>", v, precision);
}

/// Every `stride`-th row of log 0 of `s` as plot data (x = t, y = measured or predicted).
struct PlotData {
  std::vector<double> t, measured, predicted;
};
PlotData first_log(const PredictionSeries& s, std::size_t max_points) {
  PlotData d;
  std::size_t count = 0;
  while (count < s.log.size() && s.log[count] == 0) ++count;
  const std::size_t stride = std::max<std::size_t>(1, (count + max_points - 1) / max_points);
  for (std::size_t i = 0; i < count; i += stride) {
    d.t.push_back(s.t[i]);
    d.measured.push_back(s.measured[i]);
    d.predicted.push_back(s.predicted[i]);
  }
  return d;
}

/// Per joint: measured torque and the nominal and corrected predictions over the first held-out
/// log (slip rows only, so the lines break where the joint rests or reverses).
std::string prediction_plots(const RobotModel& model, const PredictionPlots& plots) {
  if (!plots.nominal || !plots.corrected) return "";
  std::string h = fmt::format(
      "<h2>Held-out torque over time: {}</h2>\n<p>Block means of the slip rows (the rows the "
      "tables use): measured drive torque, prediction with the URDF's inertials and with the "
      "corrected ones (friction fitted with each).</p>\n",
      html_escape(plots.log));
  for (std::size_t j = 0; j < plots.nominal->size() && j < plots.corrected->size(); ++j) {
    const PlotData nom = first_log((*plots.nominal)[j], 1500);
    const PlotData cor = first_log((*plots.corrected)[j], 1500);
    if (nom.t.empty()) continue;
    report::SvgPlot p(fmt::format("dyn{}", j + 1), 900, 220,
                      fmt::format("joint {} {}", j + 1, model.bodies()[j].joint));
    p.set_labels("t [s]", "torque [N·m]");
    p.scatter(nom.t, nom.measured, "#555555", "measured", 2.0);
    p.scatter(nom.t, nom.predicted, "#d62728", "URDF", 1.6);
    p.scatter(cor.t, cor.predicted, "#1f77b4", "corrected", 1.6);
    h += p.render() + "\n";
  }
  return h;
}

}  // namespace

std::string format_dynamics_report(const DynamicsOutputInputs& in,
                                   const std::vector<JointPrediction>& vn,
                                   const std::vector<JointPrediction>& vc,
                                   const std::vector<std::string>& vlogs,
                                   const PredictionPlots& plots) {
  const RobotModel& model = *in.model;
  const DynamicsFitResult& f = *in.fit;
  const int n = model.dof();
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ident dynamics</title>\n"
      "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
      "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}"
      "td.l{text-align:left}svg.plot{display:block;max-width:100%;height:auto;font:11px sans-serif}"
      "svg .ttl{font-weight:600;font-size:12px}</style></head><body>\n";
  h += "<h1>Rigid-body model identification</h1>\n";
  h += fmt::format("<p>robot: {}<br>command: <code>{}</code><br>version: {}</p>\n",
                   html_escape(model.robot_yaml_path()), html_escape(in.command),
                   html_escape(in.version));
  h += fmt::format(
      "<p>{} samples; {} base parameters of {}; condition number {:.4g}; {} direction(s) held at "
      "the URDF; "
      "weighted data cost LS {:.6g}, physically consistent {:.6g}.</p>\n",
      f.samples, f.base.rank, f.base.parameters, f.condition, f.held.size(), f.ls_chi2,
      f.consistent_chi2);
  auto joint_table = [&](const char* title, const std::vector<JointPrediction>& nom,
                         const std::vector<JointPrediction>& cor) {
    h += fmt::format(
        "<h2>{}</h2>\n<table><tr><th>j</th><th>joint</th><th>rows</th><th>rms nominal N·m</th>"
        "<th>rms corrected N·m</th><th>r2 nominal</th><th>r2 corrected</th></tr>\n",
        title);
    for (std::size_t j = 0; j < nom.size(); ++j) {
      h += fmt::format("<tr><td>{}</td><td class=\"l\">{}</td><td>{}</td>", j + 1,
                       html_escape(model.bodies()[j].joint), nom[j].rows);
      h += cell(nom[j].rms) + cell(cor[j].rms) + cell(nom[j].r2) + cell(cor[j].r2) + "</tr>\n";
    }
    h += "</table>\n";
  };
  joint_table("Torque prediction on the fit rows (tau = Y pi + friction)", f.fit_nominal,
              f.fit_corrected);
  if (!vn.empty()) {
    std::string names;
    for (const auto& p : vlogs) names += (names.empty() ? "" : ", ") + p;
    joint_table(("Held out: " + html_escape(names)).c_str(), vn, vc);
    h += prediction_plots(model, plots);
  }
  h += "<h2>Links: URDF and corrected</h2>\n<table><tr><th>link</th><th>mass URDF kg</th><th>mass "
       "kg</th>"
       "<th>CoM URDF m</th><th>CoM m</th><th>armature URDF kg·m²</th><th>armature "
       "kg·m²</th><th>divergence</th></tr>\n";
  for (int k = 0; k < n; ++k) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(k)];
    const Vector10d p = f.corrected.pi.segment<10>(10 * k);
    const Eigen::Vector3d c = p.segment<3>(1) / p[0];
    h +=
        fmt::format("<tr><td class=\"l\">{}</td>", html_escape(b.link)) + cell(b.mass) + cell(p[0]);
    h += fmt::format("<td>{:.4f} {:.4f} {:.4f}</td><td>{:.4f} {:.4f} {:.4f}</td>", b.com.x(),
                     b.com.y(), b.com.z(), c.x(), c.y(), c.z());
    h += cell(model.drives()[static_cast<std::size_t>(k)].armature) +
         cell(f.corrected.pi[10 * n + k]) + cell(f.divergence[k]) + "</tr>\n";
  }
  h += "</table>\n<h2>Base "
       "parameters</h2>\n<table><tr><th>combination</th><th>URDF</th><th>LS</th><th>1-sigma</th>"
       "<th>consistent</th></tr>\n";
  for (int i = 0; i < f.base.rank; ++i) {
    h += fmt::format("<tr><td class=\"l\">{}</td>",
                     html_escape(f.base.names[static_cast<std::size_t>(i)])) +
         cell(f.beta_urdf[i], 6) + cell(f.beta_ls[i], 6) + cell(f.beta_ls_stderr[i], 2) +
         cell(f.beta[i], 6) + "</tr>\n";
  }
  h += "</table>\n";
  if (!f.notes.empty()) {
    h += "<h2>Notes</h2>\n<ul>\n";
    for (const auto& note : f.notes) h += "<li>" + html_escape(note) + "</li>\n";
    h += "</ul>\n";
  }
  h += "</body></html>\n";
  return h;
}

}  // namespace ident
