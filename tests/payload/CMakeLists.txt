# Payload identification (docs/payload.md). test_payload_sim runs MuJoCo simulations (a few
# seconds per case); test_payload_real uses ../shared/data and skips without it.
add_library(ident_test_alloc_payload STATIC ../support/alloc_counter.cpp)
target_link_libraries(ident_test_alloc_payload PRIVATE ident_warnings)

ident_add_test(test_payload_regressor_filter SOURCES test_regressor_filter.cpp LIBS ident_payload ident_test_alloc_payload)
ident_add_test(test_payload_yaml SOURCES test_payload_yaml.cpp LIBS ident_payload_io)
ident_add_test(test_payload_consistency SOURCES test_consistency.cpp LIBS ident_payload_io)
ident_add_test(test_payload_poses SOURCES test_poses.cpp LIBS ident_payload)
ident_add_test(test_payload_fit SOURCES test_payload_fit.cpp LIBS ident_payload ident_test_synthetic)
ident_add_test(test_payload_sim SOURCES test_payload_sim.cpp LIBS ident_payload ident_sim)
ident_add_test(test_payload_real SOURCES test_payload_real.cpp LIBS ident_payload ident_io)
# `ident payload` end to end through run_payload (the subcommand without CLI11), on the shipped datasets.
ident_add_test(test_payload_app SOURCES test_payload_app.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../../apps/ident/payload.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../../apps/ident/notes.cpp
  LIBS ident_payload ident_report ident_io yaml-cpp fmt::fmt)
target_include_directories(test_payload_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../apps/ident)
ident_add_test(test_payload_terms SOURCES test_payload_terms.cpp LIBS ident_payload ident_test_synthetic)
