# ident_excite: excitation trajectory design (docs/excite.md): Fourier trajectories, the
# information criterion over the friction, payload and rigid-body regressors (the last and its
# base parameters from ident_dynamics), the limits, and the NLopt design (design.cpp only; NLopt
# stays private).
# Debian: libnlopt-cxx-dev (nlopt.hpp, target NLopt::nlopt_cxx); libnlopt-dev's config, when it
# is found first, names the same C API NLopt::nlopt. nlopt.hpp is a header over that C API.
find_package(NLopt 2 REQUIRED CONFIG)
if(TARGET NLopt::nlopt_cxx)
  set(IDENT_NLOPT NLopt::nlopt_cxx)
else()
  set(IDENT_NLOPT NLopt::nlopt)
endif()
add_library(ident_excite
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/fourier.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/excitation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/trajectory_yaml.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/payload_torque.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/information.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/limits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/design.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/excite_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/urscript.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/excite/check_summary.cpp
)
target_include_directories(ident_excite PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include> $<INSTALL_INTERFACE:include>)
# ident_dynamics (information.cpp only; its headers are not in ours) links Ceres privately.
target_link_libraries(ident_excite PUBLIC ident_offline ident_observe ident_model ident_io Eigen3::Eigen
  PRIVATE ident_dynamics ident_report ${IDENT_NLOPT} ident_yaml fmt::fmt ident_warnings)
add_library(ident::excite ALIAS ident_excite)
