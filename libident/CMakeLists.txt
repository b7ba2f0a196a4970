# libident: one target per part, one-way graph  core -> io -> model.
# Each part's sources are listed in its own file so that parts can grow independently.

add_library(ident_core src/core/error.cpp src/core/atomic_file.cpp)
target_include_directories(ident_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ident_core PUBLIC fmt::fmt PRIVATE ident_warnings)
add_library(ident::core ALIAS ident_core)

include(io.cmake)
include(model.cmake)
include(sim.cmake)
include(observe.cmake)
include(runtime.cmake)
include(fit.cmake)
include(payload.cmake)
include(report.cmake)
include(excite.cmake)
