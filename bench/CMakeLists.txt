find_package(benchmark REQUIRED)
# The synthetic-log generator shared with the tests (tests/support), also without the tests.
if(NOT TARGET ident_test_synthetic)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_BINARY_DIR}/test_support)
endif()
add_executable(ident_bench bench_dynamics.cpp bench_log.cpp bench_sim.cpp bench_fit.cpp bench_detector.cpp)
target_link_libraries(ident_bench PRIVATE ident_runtime ident_fit ident_sim ident_model ident_io ident_parallel
  ident_test_synthetic  benchmark::benchmark_main ident_warnings)
target_compile_definitions(ident_bench PRIVATE IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Large input (10M-row log): wall time and peak RSS of read_log and `ident friction`, each in its
# own process; not Google Benchmark (docs/performance.md "Large logs").
add_executable(ident_bench_large_log bench_large_log.cpp)
target_link_libraries(ident_bench_large_log PRIVATE ident_observe ident_model ident_io ident_test_synthetic
  ident_warnings)
target_compile_definitions(ident_bench_large_log PRIVATE IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(ident_bench_large_log ident)

# Accuracy evaluations (print tables; not timed): the numbers in docs/identification.md.
add_executable(ident_eval_friction eval_friction.cpp)
target_link_libraries(ident_eval_friction PRIVATE ident_fit ident_sim ident_warnings)
target_compile_definitions(ident_eval_friction PRIVATE IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(ident_eval_detector eval_detector.cpp)
target_link_libraries(ident_eval_detector PRIVATE ident_runtime ident_fit ident_sim ident_warnings)
get_filename_component(IDENT_EVAL_SHARED "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
target_compile_definitions(ident_eval_detector PRIVATE IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IDENT_SHARED_DATA="${IDENT_EVAL_SHARED}")
add_executable(ident_eval_reaction eval_reaction.cpp)
target_link_libraries(ident_eval_reaction PRIVATE ident_runtime ident_fit ident_sim fmt::fmt ident_warnings)
target_compile_definitions(ident_eval_reaction PRIVATE IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Rigid-body identification on a long synthetic log: wall time of fit_dynamics (docs/dynamics.md).
add_executable(ident_bench_dynamics_fit bench_dynamics_fit.cpp)
target_link_libraries(ident_bench_dynamics_fit PRIVATE ident_dynamics ident_warnings)
target_compile_definitions(ident_bench_dynamics_fit PRIVATE IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Where the calibration residual peaks are, per log and joint (docs/detector.md, real UR10e).
add_executable(ident_calibration_peaks calibration_peaks.cpp)
target_link_libraries(ident_calibration_peaks PRIVATE ident_offline ident_io ident_warnings)

# Friction around velocity reversals from the unfiltered rigid-body residual (docs/identification.md
# §10, real UR10e): velocity law, torque delay or pre-sliding.
add_executable(ident_low_speed_friction low_speed_friction.cpp)
target_link_libraries(ident_low_speed_friction PRIVATE ident_observe ident_model ident_io ident_warnings)
