// libFuzzer target: ident::RobotModel::load on a robot.yaml made of the input, beside a fixed,
// valid URDF (models/planar2/planar2.urdf, written once as planar2.urdf in the temporary folder).

#include "fuzz_common.hpp"
#include "ident/model/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string urdf = ident::fuzz::write_temp(
      "planar2.urdf", ident::fuzz::source_text("models/planar2/planar2.urdf"));
  (void)urdf;
  const std::string path = ident::fuzz::write_temp(
      "robot.yaml", std::string_view(reinterpret_cast<const char*>(data), size));
  ident::fuzz::expect_input_error_only([&] {
    const ident::RobotModel model = ident::RobotModel::load(path);
    if (model.dof() < 1 || static_cast<int>(model.drives().size()) != model.dof()) std::abort();
  });
  return 0;
}
