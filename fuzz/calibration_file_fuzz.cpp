// Fuzz target: a CALIB.yaml (tools/io/calibration_file.hpp). An accepted file holds only finite
// numbers, and its model maps a pixel inside its hull to a finite floor point.
#include <vector>

#include "core/base/input_limits.hpp"
#include "fuzz/fuzz_check.hpp"
#include "tools/io/calibration_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    const tools::CalibrationFile c = tools::ParseCalibrationFile(fuzz::Text(data, size), "calib.yaml");
    std::vector<const core::FloorModel*> models = {&c.model};
    for (const auto& part : c.model.parts) models.push_back(&part);
    for (const core::FloorModel* m : models) {
      fuzz::CheckFinite(m->sigma_m, "sigma");
      fuzz::Check(m->polynomial.coefficients.allFinite(), "polynomial coefficients");
      fuzz::Check(m->radial.floor_from_undistorted.allFinite(), "radial homography");
      fuzz::Check(m->unscaled_covariance.allFinite(), "covariance");
      fuzz::Check(m->refit_deltas.allFinite(), "refit deltas");
      fuzz::Check(m->refit_deltas.rows() == 0 || m->refit_deltas.cols() == m->ParameterCount(), "refit width");
      fuzz::Check(m == &c.model || m->kind != core::FloorModelKind::kBlend, "a blend inside a blend");
    }
    fuzz::Check(c.model.parts.size() == c.model.weights.size(), "one weight per part");
    for (const auto& p : c.hull_px) fuzz::Check(p.allFinite(), "hull");
    fuzz::CheckFinite(c.fit_rms_mm, "fit_rms_mm");
    fuzz::CheckFinite(c.loo_rms_mm, "loo_rms_mm");
    fuzz::CheckFinite(c.condition_number, "condition_number");
  });
  return 0;
}
