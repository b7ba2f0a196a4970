# ident_model: robot.yaml + URDF -> KDL chain; dynamics (M, g, C dq, C^T dq, p, energies).
# KDL and urdfdom stay behind this target's .cpp files.
add_library(ident_model
  src/model/robot_model.cpp
  src/model/dynamics.cpp
)
target_sources(ident_model PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/model/dynamics.hpp
  include/ident/model/payload_regressor.hpp
  include/ident/model/robot_model.hpp)
target_link_libraries(ident_model PUBLIC ident_core Eigen3::Eigen
  PRIVATE ident::kdl urdfdom::urdfdom_model ident_yaml fmt::fmt ident_warnings)
add_library(ident::model ALIAS ident_model)
