# Report writer: SVG plots, decimation, checksums, HTML / metrics content, size, determinism.
ident_add_test(test_report_svg SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_svg.cpp LIBS ident_report)
ident_add_test(test_report SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_report.cpp LIBS ident_report ident_io yaml-cpp)
ident_add_test(test_payload_report SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_payload_report.cpp LIBS ident_report ident_io yaml-cpp fmt::fmt)
# Browser check (headless Chromium renders the report without console errors): only where
# /usr/bin/chromium is installed (scripts/setup: apt-get install chromium).
if(EXISTS /usr/bin/chromium)
  ident_add_test(test_report_browser SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_browser.cpp LIBS ident_report ident_io)
endif()
