// libFuzzer target: ident::RobotModel::load on a fixed robot.yaml (models/planar2/robot.yaml:
// base_link -> tip, joints joint1, joint2) whose URDF is the input.

#include "fuzz_common.hpp"
#include "ident/model/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string robot =
      ident::fuzz::write_temp("robot.yaml", ident::fuzz::source_text("models/planar2/robot.yaml"));
  ident::fuzz::write_temp("planar2.urdf",
                          std::string_view(reinterpret_cast<const char*>(data), size));
  ident::fuzz::expect_input_error_only([&] {
    const ident::RobotModel model = ident::RobotModel::load(robot);
    if (model.dof() != 2) std::abort();
    for (const auto& b : model.bodies()) {
      if (!(b.mass >= 0.0)) std::abort();
    }
  });
  return 0;
}
