# Built inside the project, and also as a stand-alone consumer of the installed package
# (tests/install checks that: find_package(ident)).
#   detector_loop      a controller's loop over a log: ident::runtime, and ident::io to read the log
#   controller_plugin  the detector in a shared library a controller dlopens: ident::runtime alone
#   plugin_host        loads the plugin and runs it over a log (ident::io for the log)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.23)
  project(ident_examples CXX)
  set(CMAKE_CXX_STANDARD 17)
  find_package(ident REQUIRED)
  set(runtime ident::runtime)
  set(io ident::io)
  set(warnings "")
else()
  set(runtime ident_runtime)
  set(io ident_io)
  set(warnings ident_warnings)
endif()

add_executable(detector_loop detector_loop.cpp)
target_link_libraries(detector_loop PRIVATE ${runtime} ${io} ${warnings})

# -z defs: every symbol the plugin needs is resolved at link time from what it links (no
# undefined symbol left for the host to provide).
add_library(controller_plugin SHARED controller_plugin.cpp)
set_target_properties(controller_plugin PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_link_libraries(controller_plugin PRIVATE ${runtime} ${warnings})
target_link_options(controller_plugin PRIVATE LINKER:-z,defs)

add_executable(plugin_host plugin_host.cpp)
target_link_libraries(plugin_host PRIVATE ${io} ident::model ${CMAKE_DL_LIBS} ${warnings})
