#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

namespace navcal::testing {

/// The frames `navcal bench detect` and tests/bench/detect_bench time: a floor at grey 22 with a
/// 12-level gradient and noise sigma 2.5, `leds` Gaussian LEDs (radius 4 px) on a grid of five
/// columns, each moving on a circle (4 px per frame for one LED, 2 px for more) so that the
/// sequence of `count` frames loops without a jump, three dim glare patches and bright dust
/// specks below the size rule, both scaled with the frame width (640 px: 40 specks).
std::vector<cv::Mat> BenchFrames(int width, int height, int leds, int count);

}  // namespace navcal::testing
