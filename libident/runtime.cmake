# ident_runtime: the collision detector a controller links (Eigen, KDL via ident_model, the
# observer and friction model; no Ceres, no CLI, no report code).
add_library(ident_runtime src/runtime/detector.cpp src/runtime/detector_config.cpp src/runtime/reaction.cpp)
target_include_directories(ident_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ident_runtime PUBLIC ident_observe PRIVATE ident_yaml fmt::fmt ident_warnings)
add_library(ident::runtime ALIAS ident_runtime)
