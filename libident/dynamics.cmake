# ident_dynamics: rigid-body model identification (docs/dynamics.md): the inertial-parameter
# regressor, base parameters, the joint body + friction fit (Ceres private), the corrected URDF
# and robot.yaml. Depends on ident_fit (friction regressor, least squares) and ident_model.
#
# Paths are relative to this file (CMAKE_CURRENT_LIST_DIR), so it can be included from anywhere.
add_library(ident_dynamics
  ${CMAKE_CURRENT_LIST_DIR}/src/dynamics/regressor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dynamics/base_parameters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dynamics/pseudo_inertia.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dynamics/dynamics_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dynamics/dynamics_output.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dynamics/window_selection.cpp
)
target_include_directories(ident_dynamics PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ident_dynamics PUBLIC ident_fit ident_model PRIVATE ident_report Ceres::ceres ident_yaml fmt::fmt ident_warnings)
add_library(ident::dynamics ALIAS ident_dynamics)
