# tools/: the navcal command and what it is built from, one static library a room. A room's users
# include "tools/<room>/<file>.hpp"; a room sees only the rooms it links (its include root holds
# its own folder and nothing else):
#   io        -> core                       telemetry sources, calibration files
#   report    -> core                       report.json, report.html, plots, calibration text
#   synthetic -> core                       synthetic LED frames (bench detect and the tests)
#   pipeline  -> core, sim, io, report      simulation run, recording evaluation, live tracking
#   sweep     -> core, sim, report, pipeline  tuning sweeps
#   commands  -> everything above           main() and one thin cmd_*.cpp a subcommand
add_subdirectory(io)
add_subdirectory(report)
add_subdirectory(synthetic)
add_subdirectory(pipeline)
add_subdirectory(sweep)
add_subdirectory(commands)
