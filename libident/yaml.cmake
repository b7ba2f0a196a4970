# ident_yaml: strict YAML reading (file:line:column errors, unknown and duplicate keys, typed
# getters) and writing (round-trip numbers, quoting) for every ident file format. Private to
# libident: its header (src/yaml/strict_yaml.hpp) is not installed, and yaml-cpp stays behind it.
# Depends on ident_core only (and Eigen's headers), so that the runtime detector can link it.
add_library(ident_yaml src/yaml/strict_yaml.cpp)
target_include_directories(ident_yaml PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(ident_yaml PUBLIC ident_core Eigen3::Eigen
  PRIVATE yaml-cpp fmt::fmt ident_warnings)
set_target_properties(ident_yaml PROPERTIES POSITION_INDEPENDENT_CODE ON)
