# Payload identification (docs/theory.md §9, docs/payload.md). Two targets:
#
# ident_payload_io: payload.yaml (docs/payload.md) and the physical-consistency check. Depends on
#   ident_core and Eigen only (ident_yaml private), so that the runtime detector can load
#   payload.yaml without linking the fitting code or Ceres.
# ident_payload: the static and dynamic fits (filtered payload regressor, streaming LS / robust),
#   identifiability diagnosis and the D-optimal pose helper. Depends on ident_fit.
#
# Paths are relative to this file (CMAKE_CURRENT_LIST_DIR), so it can be included from anywhere.
add_library(ident_payload_io
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/payload_yaml.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/consistency.cpp
)
target_sources(ident_payload_io PUBLIC FILE_SET HEADERS BASE_DIRS ${CMAKE_CURRENT_LIST_DIR}/include FILES
  ${CMAKE_CURRENT_LIST_DIR}/include/ident/payload/consistency.hpp
  ${CMAKE_CURRENT_LIST_DIR}/include/ident/payload/payload_method.hpp
  ${CMAKE_CURRENT_LIST_DIR}/include/ident/payload/payload_yaml.hpp)
target_link_libraries(ident_payload_io PUBLIC ident_core Eigen3::Eigen PRIVATE ident_yaml fmt::fmt ident_warnings)
add_library(ident::payload_io ALIAS ident_payload_io)

add_library(ident_payload
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/regressor_filter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/excitation_poses.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/payload_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/payload_rows.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/payload_identifiability.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/payload_values.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload/payload_rest.cpp
)
target_include_directories(ident_payload PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ident_payload PUBLIC ident_fit ident_payload_io PRIVATE fmt::fmt ident_warnings)
add_library(ident::payload ALIAS ident_payload)
