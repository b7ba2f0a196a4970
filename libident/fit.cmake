# ident_fit: streaming least squares, robust fits (Ceres, in robust.cpp only), friction fitting,
# friction.yaml, validation metrics. Depends on ident_offline (observers over logs, regions);
# Ceres stays private.
find_package(Ceres 2 REQUIRED)
add_library(ident_fit
  src/fit/least_squares.cpp
  src/fit/robust.cpp
  src/fit/friction_fit.cpp
  src/fit/friction_rows.cpp
  src/fit/friction_joint.cpp
  src/fit/auto_exclude.cpp
  src/fit/static_friction.cpp
  src/fit/evaluate.cpp
  src/fit/trust.cpp
  src/fit/residual_envelope.cpp
  src/fit/term_selection.cpp
)
target_include_directories(ident_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ident_fit PUBLIC ident_offline
  PRIVATE ident_parallel Ceres::ceres fmt::fmt ident_warnings)
add_library(ident::fit ALIAS ident_fit)
