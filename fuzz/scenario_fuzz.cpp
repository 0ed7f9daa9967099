// Fuzz target: the scenario loader (sim/scenario/scenario.hpp, YAML text to a checked Scenario),
// loading only: nothing is simulated.
#include "fuzz/fuzz_check.hpp"
#include "sim/scenario/config_reader.hpp"
#include "sim/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    const sim::Scenario s = sim::LoadScenario(sim::ParseYamlText(fuzz::Text(data, size), "fuzz.yaml"), "fuzz.yaml");
    for (const double v : s.drive.route_x_mm) fuzz::CheckFinite(v, "route_x_mm");
    for (const double v : s.drive.route_y_mm) fuzz::CheckFinite(v, "route_y_mm");
    fuzz::Check(s.drive.route_x_mm.size() == s.drive.route_y_mm.size(), "route lists of one length");
    fuzz::CheckFinite(s.drive.route_speed_m_s, "route_speed_m_s");
  });
  return 0;
}
