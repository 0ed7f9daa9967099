#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"
#include "core/evaluation/trajectory.hpp"

namespace navcal::core {

/// One robot's telemetry: its samples in arrival order (host receive time + sample).
struct TelemetryStream {
  int robot_id = 0;                      ///< the robot id of its lines
  std::vector<TelemetryRecord> records;  ///< every sample of that id, in arrival order
};

/// How camera tracklets are matched to telemetry streams by their motion (docs/evaluation.md,
/// "Robots in a group"). The defaults suit a 25 Hz camera and 20..100 Hz telemetry.
struct AssociationConfig {
  double grid_period_s = 0.02;      ///< time resolution: both sides are compared on this grid, seconds
  double rate_half_window_s = 0.1;  ///< speeds and turn rates by central differences over +-this, seconds
  double max_lag_s = 0.2;           ///< telemetry lag searched in +-this after the clock fit (radio latency), seconds
  double max_gap_s = 0.25;          ///< no camera interpolation across a longer gap (missed detections), seconds
  double min_tracklet_s = 2.0;      ///< a shorter tracklet is too short to tell, seconds
  double min_overlap_s = 2.0;       ///< a stream must share this much time with a tracklet to be a candidate, seconds
  double min_moving_s = 1.0;        ///< a tracklet moving less long than this is too still to tell, seconds
  double moving_speed_m_s = 0.03;   ///< "moving": camera speed above this...
  double moving_turn_rad_s = 0.2;   ///< ...or (two-LED tracks) turn rate above this, rad/s
  double course_min_speed_m_s = 0.05;  ///< one LED: the turn rate is the course's, where the speed exceeds this
  double speed_sigma_m_s = 0.03;       ///< camera-vs-telemetry speed residual of the right robot, 1 sigma, m/s
  double turn_sigma_rad_s = 0.2;       ///< the same for the turn rate, rad/s (one LED's course is the noisy part)
  double max_chi2 = 9.0;               ///< a sample's squared normalised residual counts at most this (3 sigma)
  double unknown_chi2 = 3.0;           ///< what a sample costs the hypothesis "no stream" (a marker without telemetry)
  double correlation_time_s = 0.5;     ///< residuals this far apart count as independent evidence, seconds
  /// Throws InputError naming the first bad field and its value.
  void Validate() const;
};

/// The fields of AssociationConfig with their ranges, for ConfigCheck and the scenario reader.
template <class Visitor>
void AssociationConfigFields(Visitor& v, const AssociationConfig& c) {
  v.Number("grid_period_s", c.grid_period_s, 1e-3, 1.0);
  v.Number("rate_half_window_s", c.rate_half_window_s, 1e-3, 5.0);
  v.Number("max_lag_s", c.max_lag_s, 0.0, 5.0);
  v.Number("max_gap_s", c.max_gap_s, 1e-3, 10.0);
  v.Number("min_tracklet_s", c.min_tracklet_s, 0.0, 1e6);
  v.Number("min_overlap_s", c.min_overlap_s, 0.0, 1e6);
  v.Number("min_moving_s", c.min_moving_s, 0.0, 1e6);
  v.Number("moving_speed_m_s", c.moving_speed_m_s, 0.0, 10.0);
  v.Number("moving_turn_rad_s", c.moving_turn_rad_s, 0.0, 100.0);
  v.Number("course_min_speed_m_s", c.course_min_speed_m_s, 1e-4, 10.0);
  v.Number("speed_sigma_m_s", c.speed_sigma_m_s, 1e-4, 10.0);
  v.Number("turn_sigma_rad_s", c.turn_sigma_rad_s, 1e-4, 100.0);
  v.Number("max_chi2", c.max_chi2, 1e-3, 1e6);
  v.Number("unknown_chi2", c.unknown_chi2, 0.0, 1e6);
  v.Number("correlation_time_s", c.correlation_time_s, 1e-3, 100.0);
}

/// What was decided for one tracklet.
struct TrackletMatch {
  int track_id = 0;
  std::optional<int> robot_id;  ///< nullopt: too short, too still, or no stream moves like it (see note)
  double confidence = 0.0;      ///< posterior probability of the decision (robot or none) against every other, 0..1
  double cost = 0.0;            ///< negative log-likelihood of the decision, nats (0 = perfect agreement)
  double lag_s = 0.0;           ///< telemetry lag behind the camera at the best match, seconds
  double rms_speed_m_s = 0.0;   ///< speed residual RMS at the match (0 without one), m/s
  double rms_turn_rad_s = 0.0;  ///< turn-rate residual RMS at the match (0 without one), rad/s
  std::string note;             ///< why no robot, or the runner-up and its cost
};

/// One robot and the camera track made of the tracklets given to it.
struct RobotAssociation {
  int robot_id = 0;
  std::vector<int> track_ids;  ///< its tracklets, in time order
  double confidence = 0.0;     ///< the tracklets' confidences weighted by their duration (0 without tracklets)
  Trajectory track;            ///< its tracklets joined in time (a heading only if every one has one)
};

/// Every tracklet's decision and every stream's robot.
struct AssociationResult {
  std::string method = "motion";
  std::vector<TrackletMatch> tracklets;  ///< in the order of the input tracklets
  std::vector<RobotAssociation> robots;  ///< one per stream, in the order of the input streams
};

/// Matches camera tracklets to telemetry streams by their motion: speed and turn-rate profiles
/// compared over each tracklet's span (each stream's clock fitted first, a small lag searched),
/// a Gaussian likelihood per pair, then the most probable assignment under the constraint that
/// tracklets overlapping in time are different robots, with a posterior confidence per tracklet.
/// Throws InputError for a bad config.
AssociationResult AssociateTracks(const std::vector<Tracklet>& tracklets, const std::vector<TelemetryStream>& streams,
                                  const AssociationConfig& config = {});

/// Splits a telemetry log's samples by robot id (order kept), streams in order of first appearance.
std::vector<TelemetryStream> SplitByRobot(const std::vector<TelemetryRecord>& records);

}  // namespace navcal::core
