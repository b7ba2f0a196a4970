# libident: one target per part, one-way graph
#   core (+ parallel) -> io, model -> observe -> runtime (+ payload_io) -> offline -> fit -> payload -> report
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

# ident_parallel: parallel_for over independent items (docs/performance.md "Parallel evaluation"),
# OpenMP in its one source file. For the offline side (io, offline, fit, payload); the runtime
# detector does not link it. Without an OpenMP runtime (a clang without libomp) loops run serially.
find_package(OpenMP COMPONENTS CXX)
add_library(ident_parallel src/core/parallel.cpp src/core/memory.cpp)
target_sources(ident_parallel PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/core/memory.hpp
  include/ident/core/parallel.hpp)
target_link_libraries(ident_parallel PRIVATE ident_warnings)
if(OpenMP_CXX_FOUND)
  target_link_libraries(ident_parallel PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(ident_parallel PRIVATE IDENT_HAVE_OPENMP)
  set(IDENT_OPENMP ON PARENT_SCOPE)
else()
  message(STATUS "ident: no OpenMP runtime found: parallel_for runs serially")
  set(IDENT_OPENMP OFF PARENT_SCOPE)
endif()
add_library(ident::parallel ALIAS ident_parallel)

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
