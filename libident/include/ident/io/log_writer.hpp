#pragma once
// write_log(): Log -> the CSV of docs/formats.mdreadable by read_log() without a column map.
//
// Layout: the comments first, one "# <comment>" line each (then any metadata entry that no
// comment carries, as "# key: value"), then the header
//   t,q1..qn,dq1..dqn,tau1..taun[,dq_des1..n][,q_des1..n][,tau_j1..n][,temp1..n][,contact]
// and one row per sample. Numbers are written in the shortest form that reads back to the same
// double (std::to_chars), so write -> read reproduces every value bit for bit. dq is always
// written (also when it was differentiated), tau always as torque (also when it came from
// currents). A NaN temperature is written "nan" (read back as NaN). Line ends "\n".

#include <string>

#include "ident/io/log.hpp"

namespace ident {

/// Writes `log` to `path` atomically (ident::write_file_atomically).
/// @throws std::invalid_argument when the log's sizes are inconsistent ("expected N, got M").
/// @throws InputError naming `path` when it cannot be written.
void write_log(const std::string& path, const Log& log);

}  // namespace ident
