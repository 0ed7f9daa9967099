#include "sim/scenario/experiment_config.hpp"

#include "core/base/config_check.hpp"

namespace navcal::sim {

void CalibrationProcedureConfig::Validate() const {
  const core::ConfigCheck check("calibration");
  CalibrationProcedureFields(check, *this);
  check.Require(EnoughReferencePoints(), "reference_x_mm", "the grid needs at least 4 points");
  check.Integer("order", order, 0, 8);
}

void DriveConfig::Validate() const {
  const core::ConfigCheck check("drive");
  DriveFields(check, *this);
}

}  // namespace navcal::sim
