# ident_io: trajectory logs and column maps (docs/formats.md). Depends on core only.
add_library(ident_io
  src/io/log_reader.cpp
  src/io/column_map.cpp
  src/io/column_names.cpp
  src/io/log.cpp
  src/io/log_writer.cpp
)
target_sources(ident_io PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/io/column_map.hpp
  include/ident/io/column_names.hpp
  include/ident/io/log.hpp
  include/ident/io/log_reader.hpp
  include/ident/io/log_writer.hpp)
target_link_libraries(ident_io PUBLIC ident_core Eigen3::Eigen
  PRIVATE ident_parallel ident_yaml ident_warnings)
add_library(ident::io ALIAS ident_io)
