# ident_sim: the simulator behind `ident simulate` (MuJoCo stays inside simulator.cpp).
add_library(ident_sim
  src/sim/friction_truth.cpp
  src/sim/trajectory.cpp
  src/sim/trajectory_file.cpp
  src/sim/simulator.cpp
  src/sim/sim_output.cpp
  src/sim/reaction_loop.cpp
  src/sim/perturb.cpp
)
target_include_directories(ident_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ident_sim PUBLIC ident_model ident_io ident_runtime PRIVATE ident_mujoco ident_observe ident_yaml fmt::fmt ident_warnings)
add_library(ident::sim ALIAS ident_sim)
