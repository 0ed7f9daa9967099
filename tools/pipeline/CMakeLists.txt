# navcal_pipeline: the jobs that compose core and sim: a simulated run, the evaluation of a
# recording, live tracking.
add_library(navcal_pipeline STATIC)
target_sources(navcal_pipeline PRIVATE
  live_comparison.cpp
  live_telemetry_feed.cpp
  live_tracking.cpp
  live_view.cpp
  group_evaluation.cpp
  recording_evaluation.cpp
  simulation_run.cpp
)
navcal_include_root(navcal_pipeline tools/pipeline)
target_link_libraries(navcal_pipeline PUBLIC navcal_core navcal_sim navcal_io navcal_report
                                      PRIVATE yaml-cpp fmt::fmt Threads::Threads)
navcal_set_warnings(navcal_pipeline)
navcal_precompile_headers(navcal_pipeline <nlohmann/json.hpp> <fmt/format.h> <yaml-cpp/yaml.h> <Eigen/Core> <opencv2/core/mat.hpp>)
