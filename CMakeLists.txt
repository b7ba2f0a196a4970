cmake_minimum_required(VERSION 3.23)  # 3.23: FILE_SET HEADERS
project(ident VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IDENT_BUILD_TESTS "Build the test suite" ON)
option(IDENT_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(IDENT_WERROR "Treat warnings in the project's own code as errors" ON)
option(IDENT_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; scripts/fuzz)" OFF)

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)          # no imported target: cmake/ident_kdl.cmake makes one
find_package(urdfdom REQUIRED)             # urdfdom::urdfdom_model
find_package(yaml-cpp REQUIRED)            # target 'yaml-cpp' (0.7)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

# KDL as the imported target ident::kdl (the installed package finds it the same way).
include(cmake/ident_kdl.cmake)
if(NOT IDENT_KDL_FOUND)
  message(FATAL_ERROR "orocos-kdl library or kdl/chain.hpp not found")
endif()

# MuJoCo (simulation, independent dynamics check). Found directly rather than through Debian's
# mujocoConfig.cmake, which demands OpenGL development files and exports a non-existent qhull
# include directory; the simulation and checks are headless and need neither.
if(NOT TARGET ident_mujoco)
  find_library(IDENT_MUJOCO_LIBRARY NAMES mujoco REQUIRED)
  find_path(IDENT_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  add_library(ident_mujoco INTERFACE IMPORTED)
  target_link_libraries(ident_mujoco INTERFACE ${IDENT_MUJOCO_LIBRARY})
  target_include_directories(ident_mujoco INTERFACE ${IDENT_MUJOCO_INCLUDE_DIR})
endif()

# Warnings for the project's own targets only.
add_library(ident_warnings INTERFACE)
target_compile_options(ident_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${IDENT_WERROR}>:-Werror>)

add_subdirectory(libident)
add_subdirectory(apps)
add_subdirectory(examples)

# Installed package (find_package(ident)): exactly the targets listed here, each with the headers
# of its FILE_SET HEADERS, nothing else (no Ceres, MuJoCo, fitting, reports or CLI). ident::runtime
# and everything it links is position-independent, so a controller can link it into a shared
# library. A new exported target is one line here; a private helper library that these link
# PRIVATE (static libraries record their private links) is listed too: it gets no FILE_SET, so
# none of its headers is installed, and its include directories stay PRIVATE (or
# $<BUILD_INTERFACE:...>).
set(IDENT_EXPORTED
  ident_core
  ident_parallel
  ident_io
  ident_model
  ident_observe
  ident_payload_io
  ident_runtime
  ident_offline
  ident_yaml
)
foreach(t IN LISTS IDENT_EXPORTED)
  string(REPLACE "ident_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short} POSITION_INDEPENDENT_CODE ON)
endforeach()
# The warning flags go with the export only because the libraries link them privately (a static
# library's private links are recorded); they never reach a consumer's compile.
set_target_properties(ident_warnings PROPERTIES EXPORT_NAME warnings)
set(IDENT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/ident)
install(TARGETS ${IDENT_EXPORTED} ident_warnings EXPORT identTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT identTargets NAMESPACE ident:: DESTINATION ${IDENT_INSTALL_CMAKEDIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/identConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/identConfig.cmake INSTALL_DESTINATION ${IDENT_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/identConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/identConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/identConfigVersion.cmake cmake/ident_kdl.cmake
  DESTINATION ${IDENT_INSTALL_CMAKEDIR})

if(IDENT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IDENT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(IDENT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
