#pragma once
// What every report of ident_report takes besides its data: the provenance it shows (command,
// version, inputs with checksums) and the plot sizes.

#include <string>
#include <vector>

#include "ident/report/checksum.hpp"

namespace ident::report {

/// What produced a report: shown in its "Provenance" section.
struct Provenance {
  std::string command;  ///< the command line as run
  std::string version;  ///< toolkit version, e.g. "0.1.0"
  struct Input {
    std::string role;  ///< "robot", "friction", "log (fit)", "log (held out)", "columns", ...
    FileChecksum file;
  };
  std::vector<Input> inputs;
  /// Adds `path` with its checksum. @throws InputError when it cannot be read.
  void add_input(const std::string& role, const std::string& path);
};

struct PlotOptions {
  int width = 1000;          ///< px of a time plot (= min/max columns)
  int time_height = 220;     ///< px
  int scatter_width = 520;   ///< px of a friction-velocity plot
  int scatter_height = 340;  ///< px
  int scatter_cells = 260;   ///< thinning grid per axis (one point per cell and region)
  double band_sigma = 2.0;   ///< confidence band = model +- band_sigma x 1-sigma
};

}  // namespace ident::report
