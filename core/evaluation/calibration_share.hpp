#pragma once

#include <cstdint>
#include <optional>

#include "core/calibration/floor_calibration.hpp"
#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"

namespace navcal::core {

/// The standard error of the drift rate that comes from the floor calibration: the camera
/// track's pixels are mapped with draws of the model's error (FloorModelErrorDraws: smooth over
/// the floor, as a real calibration's error is; the model's refits when it has them, else `draws`
/// first-order draws) and the rate is measured again against each (RemeasureDriftRate); the root
/// mean square of their differences from the measured rate. On a drive of a few metres this is the
/// largest term of the interval: a millimetre of model error that changes along the path changes
/// the slope by tenths of a mm/m. nullopt when the model has no refits or covariance or fewer than
/// half the draws could be measured.
std::optional<double> CalibrationRateStd(const CameraTrack& camera, const FloorModel& model,
                                         const EvaluationResult& base, const EvaluationConfig& config, int draws = 40,
                                         std::uint64_t seed = 20170601);

}  // namespace navcal::core
