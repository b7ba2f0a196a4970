# Fixtures shared by tests/ and bench/ (bench adds this folder itself when the tests are off).
# ident_test_synthetic: synthetic logs through the model's inverse dynamics (synthetic_log.hpp).
add_library(ident_test_synthetic STATIC synthetic_log.cpp)
target_link_libraries(ident_test_synthetic PUBLIC ident_model ident_io PRIVATE ident_warnings)
