# ident_runtime: the collision detector a controller links, alone or in a shared library: core,
# model (KDL), the per-cycle observer and friction model, the friction.yaml and payload.yaml
# readers. No log reader, no Ceres, no CLI, no report code (tests/install checks this).
add_library(ident_runtime src/runtime/detector.cpp src/runtime/reaction.cpp)
target_sources(ident_runtime PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/runtime/detector.hpp
  include/ident/runtime/reaction.hpp)
target_link_libraries(ident_runtime PUBLIC ident_observe ident_payload_io ident_model ident_core
  PRIVATE fmt::fmt ident_warnings)
add_library(ident::runtime ALIAS ident_runtime)
