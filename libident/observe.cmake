# ident_observe: the per-cycle observers (momentum observer and energy residual, motor-side
# observer), the shared first-order filter, friction models and regressors, friction.yaml.
# Depends on model (and ident_yaml privately), not on the log types: the runtime detector builds on
# it. The observers over a whole log and the friction regions are in ident_offline.
add_library(ident_observe
  src/observe/momentum_observer.cpp
  src/observe/motor_observer.cpp
  src/observe/friction_model.cpp
  src/observe/friction_yaml.cpp
  src/observe/velocity.cpp
  src/observe/despike.cpp
)
# The option enums friction.yaml records (header-only) are observe's: friction.yaml names them.
target_sources(ident_observe PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/observe/discretization.hpp
  include/ident/observe/friction_model_type.hpp
  include/ident/observe/torque_timing.hpp
  include/ident/observe/fit_method.hpp
  include/ident/observe/friction_source.hpp
  include/ident/observe/regressor_kind.hpp
  include/ident/observe/velocity_source.hpp
  include/ident/observe/filter.hpp
  include/ident/observe/friction_model.hpp
  include/ident/observe/friction_yaml.hpp
  include/ident/observe/momentum_observer.hpp
  include/ident/observe/motor_observer.hpp
  include/ident/observe/observer_step.hpp)
target_link_libraries(ident_observe PUBLIC ident_model Eigen3::Eigen
  PRIVATE ident_yaml fmt::fmt ident_warnings)
add_library(ident::observe ALIAS ident_observe)
