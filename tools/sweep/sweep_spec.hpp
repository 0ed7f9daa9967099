#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "sim/scenario/scenario.hpp"

namespace navcal::tools {

/// What every job of a sweep measures.
enum class SweepMetrics {
  kCalibration,  ///< the calibration procedure only (reference and control points): well under a second
  kDrift,        ///< the whole experiment (`navcal run`): calibration, drives, drift evaluation
};

/// One axis of a sweep: a scenario key path and the values it takes, in file order.
struct SweepAxis {
  std::string path;                 ///< scenario key path, e.g. "camera.k1", "detector.threshold"
  std::vector<YAML::Node> values;   ///< as written in the sweep file
  std::vector<std::string> labels;  ///< each value as one line of text: "auto", "-0.2", "[1, 2]"
  int line = 0;                     ///< line of the axis in the sweep file
};

/// A checked sweep file (docs/sweeps.md): a base scenario, axes, seeds, metrics.
struct SweepSpec {
  std::string file;        ///< the sweep file as given (error messages)
  std::string name;        ///< shown in the summary; default: the file's stem
  std::string base_file;   ///< where the base scenario came from (absolute path; informational)
  YAML::Node base;         ///< the base scenario tree (already checked by the scenario reader)
  std::uint64_t seed = 1;  ///< sweep seed: every job's scenario seed derives from it
  int seeds = 1;           ///< replicates (seeds) per combination of axis values
  SweepMetrics metrics = SweepMetrics::kCalibration;
  std::vector<SweepAxis> axes;  ///< first axis varies slowest

  /// Product of the axes' value counts (1 without axes).
  std::size_t Combinations() const;
  std::size_t JobCount() const { return Combinations() * static_cast<std::size_t>(seeds); }
};

/// One job: a combination of axis values and a replicate. Jobs are numbered combination-major,
/// replicate fastest: index = combination * seeds + replicate.
struct SweepJob {
  std::size_t index = 0;
  std::string id;                        ///< zero-padded index, e.g. "0042": the name of its result file
  std::vector<std::size_t> value_index;  ///< per axis, into SweepAxis::values
  int replicate = 0;                     ///< 0..seeds-1
  std::uint64_t seed = 0;                ///< the job's scenario seed
};

/// Loads and checks a sweep file: its own keys, the base scenario, every value of every axis
/// applied alone to the base and, when `check_combinations`, every combination. Any problem is a
/// core::InputError "SWEEP:LINE: axis PATH = VALUE: what is wrong", before anything runs.
SweepSpec LoadSweepSpec(const std::string& path, bool check_combinations = true);

/// Job `index` (< JobCount()). Its seed derives from the sweep seed and its replicate only, so
/// every combination sees the same floor, control points and noise streams (paired comparison)
/// and no result depends on the number of workers or the order of the jobs.
SweepJob SweepJobAt(const SweepSpec& spec, std::size_t index);

/// The base scenario with the job's axis values applied and its seed, through the checked reader.
sim::Scenario SweepJobScenario(const SweepSpec& spec, const SweepJob& job);

/// The sweep as one self-contained file (the base scenario inline, no relative path), written
/// into the output folder so that sweep-job and sweep-merge need nothing else.
std::string FrozenSweepText(const SweepSpec& spec);

}  // namespace navcal::tools
