ident_add_test(test_sim SOURCES test_sim.cpp LIBS ident_sim ident_model)
ident_add_test(test_datasets SOURCES test_datasets.cpp LIBS ident_io ident_model yaml-cpp)
target_compile_definitions(test_datasets PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_datasets ident)
ident_add_test(test_reaction_loop SOURCES test_reaction_loop.cpp LIBS ident_sim ident_runtime ident_model)
ident_add_test(test_truth_model SOURCES test_truth_model.cpp LIBS ident_sim ident_model yaml-cpp)
target_compile_definitions(test_truth_model PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_truth_model ident)
# --trajectory (traj.csv / traj.yaml followed), --duration, bad trajectory files.
ident_add_test(test_trajectory_file SOURCES test_trajectory_file.cpp
  LIBS ident_sim ident_excite ident_model ident_io)
target_compile_definitions(test_trajectory_file PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_trajectory_file ident)
# Friction that changes in the simulator: the temperature, load and Stribeck law at logged
# samples, the temp<j> columns, truth.yaml's term keys read back.
ident_add_test(test_sim_terms SOURCES test_sim_terms.cpp
  LIBS ident_sim ident_observe ident_io ident_model)
target_compile_definitions(test_sim_terms PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_sim_terms ident)
