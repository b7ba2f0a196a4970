# ident_report: self-contained HTML reports (inline SVG + CSS), metrics.yaml, input checksums.
# Depends on ident_fit (evaluation, fit results), ident_payload (payload results) and ident_offline (replay results); nothing
# depends on it but the apps. Paths relative to this file, so it can be included from anywhere.
add_library(ident_report
  ${CMAKE_CURRENT_LIST_DIR}/src/report/svg.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/decimate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/checksum.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/html_common.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/friction_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/metrics_yaml.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/metrics_summary.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/detection_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/payload_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report/calibration_yaml.cpp
)
target_include_directories(ident_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include>)
target_link_libraries(ident_report PUBLIC ident_fit ident_payload ident_offline ident_core PRIVATE ident_yaml fmt::fmt ident_warnings)
add_library(ident::report ALIAS ident_report)
