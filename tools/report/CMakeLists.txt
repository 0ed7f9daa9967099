# navcal_report: report.json of results, report.html, SVG plots, the calibration table.
add_library(navcal_report STATIC)
target_sources(navcal_report PRIVATE
  calibration_report.cpp
  evaluation_outputs.cpp
  evaluation_report.cpp
  plots.cpp
  report_html.cpp
  run_report.cpp
)
navcal_include_root(navcal_report tools/report)
target_link_libraries(navcal_report PUBLIC navcal_core nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
navcal_set_warnings(navcal_report)
navcal_precompile_headers(navcal_report <nlohmann/json.hpp> <fmt/format.h> <Eigen/Core>)
