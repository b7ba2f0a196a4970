#pragma once
// Where tests find shipped models (IDENT_SOURCE_DIR) and the optional real recordings
// (IDENT_SHARED_DATA, ../shared/data beside the project; absent on a user's fresh clone).

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ident::test {

inline std::string source_path(const std::string& rel) {
  return std::string(IDENT_SOURCE_DIR) + "/" + rel;
}

inline bool shared_data_available() { return std::filesystem::is_directory(IDENT_SHARED_DATA); }
inline std::string shared_path(const std::string& rel) {
  return std::string(IDENT_SHARED_DATA) + "/" + rel;
}

/// robot.yaml of every shipped model, plus the real robots' when ../shared/data is present.
inline std::vector<std::string> all_robot_yamls() {
  std::vector<std::string> out = {source_path("models/planar2/robot.yaml"),
                                  source_path("models/ur10e/robot.yaml"),
                                  source_path("models/panda/robot.yaml")};
  if (shared_data_available()) {
    out.push_back(shared_path("ur10e/ur10e.robot.yaml"));
    out.push_back(shared_path("panda/panda.robot.yaml"));
  }
  return out;
}

/// A fresh, empty folder for one test's files, private to this process (ctest runs test cases
/// of one binary in parallel processes).
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(IDENT_BINARY_DIR) / "test-scratch" /
                   (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace ident::test
