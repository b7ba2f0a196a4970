ident_add_test(test_determinism SOURCES test_determinism.cpp
  LIBS ident_parallel ident_offline ident_fit ident_io ident_test_synthetic)
