# navcal_sweep_spec: the sweep file alone (its keys, axes, jobs and their scenarios): what reads a
# sweep file (the fuzz target, the commands) needs only the scenario reader for it.
add_library(navcal_sweep_spec STATIC sweep_spec.cpp)
navcal_include_root(navcal_sweep_spec tools/sweep)
target_link_libraries(navcal_sweep_spec PUBLIC navcal_sim yaml-cpp PRIVATE fmt::fmt)
navcal_set_warnings(navcal_sweep_spec)

# navcal_sweep: tuning sweeps over scenario keys: the sweep file, jobs, the local pool, Slurm,
# results and the summary page.
add_library(navcal_sweep STATIC)
target_sources(navcal_sweep PRIVATE
  sweep_job.cpp
  sweep_results.cpp
  sweep_runner.cpp
  sweep_slurm.cpp
  sweep_summary.cpp
)
navcal_include_root(navcal_sweep tools/sweep)
target_link_libraries(navcal_sweep PUBLIC navcal_sweep_spec navcal_sim navcal_pipeline navcal_report yaml-cpp
                                   PRIVATE fmt::fmt Threads::Threads)
navcal_set_warnings(navcal_sweep)
navcal_precompile_headers(navcal_sweep <nlohmann/json.hpp> <fmt/format.h> <yaml-cpp/yaml.h>)
