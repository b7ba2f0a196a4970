# ident_observe: momentum observer and energy residual, the shared first-order filter, friction
# models and regressors, friction regions, deadband and breakaway events, friction.yaml.
# Depends on io and model (and yaml-cpp privately).
add_library(ident_observe
  src/observe/momentum_observer.cpp
  src/observe/motor_observer.cpp
  src/observe/friction_model.cpp
  src/observe/regions.cpp
  src/observe/friction_yaml.cpp
  src/observe/velocity.cpp
  src/observe/despike.cpp
)
target_include_directories(ident_observe PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ident_observe PUBLIC ident_model ident_io Eigen3::Eigen PRIVATE yaml-cpp fmt::fmt ident_warnings)
add_library(ident::observe ALIAS ident_observe)
