#pragma once

#include <string>

#include "tools/sweep/sweep_results.hpp"
#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {

/// Writes DIR/summary.html, a self-contained page (inline CSS, plots inline as SVG; their gnuplot
/// scripts and SVGs also in DIR/plots/): control error against the order axis for each value of
/// a distortion axis, detection failure rate against the threshold axis for each glare level
/// (each with its spread over seeds), a table per combination, and the recommendation: the
/// values of the tuning axes (detector.*, calibration.*) with the least control error over the
/// whole sweep, with their seed-to-seed spread, and the best per value of the other axes. Axes
/// that are not there fall back to the sweep's first ones. If gnuplot fails the page is written
/// with the failure noted where the plots would be.
void WriteSweepSummary(const SweepSpec& spec, const SweepResults& results, const std::string& out_dir);

}  // namespace navcal::tools
