# ident_io: trajectory logs (INTERFACES §2) and column maps. Depends on core only.
add_library(ident_io
  src/io/log_reader.cpp
  src/io/column_map.cpp
  src/io/column_names.cpp
  src/io/log.cpp
  src/io/log_writer.cpp
)
target_include_directories(ident_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ident_io PUBLIC ident_core Eigen3::Eigen PRIVATE ident_yaml ident_warnings)
add_library(ident::io ALIAS ident_io)
