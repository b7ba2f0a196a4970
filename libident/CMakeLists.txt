# libident: one target per part, one-way graph
#   core -> io, model -> observe -> runtime (+ payload_io) -> offline -> fit -> payload -> report
# Each part's sources are listed in its own file so that parts can grow independently. The public
# headers of the installed parts are each target's FILE_SET HEADERS (the package installs exactly
# those); the other parts use the include directory directly.

add_library(ident_core src/core/error.cpp src/core/atomic_file.cpp)
target_sources(ident_core PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/core/atomic_file.hpp
  include/ident/core/enum_text.hpp
  include/ident/core/error.hpp)
target_link_libraries(ident_core PUBLIC fmt::fmt PRIVATE ident_warnings)
add_library(ident::core ALIAS ident_core)

include(yaml.cmake)
include(io.cmake)
include(model.cmake)
include(sim.cmake)
include(observe.cmake)
include(runtime.cmake)
include(offline.cmake)
include(fit.cmake)
include(payload.cmake)
include(report.cmake)
include(dynamics.cmake)
include(excite.cmake)
