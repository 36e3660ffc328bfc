#pragma once
// Stereo evaluation: the usual disparity error metrics, and readers for the ground truth and
// directory layouts of Middlebury (MiddEval3), KITTI 2012 / 2015 and ETH3D two-view. Part of
// cogstereo_tools (with OpenCV's StereoSGBM baseline), not of the core library.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cogstereo/io.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo {

// Region codes of an evaluation mask, Middlebury's mask0nocc.png encoding (KITTI's disp_noc is
// turned into the same codes): a mask is {1, 1, H, W} holding these values. 0 marks pixels
// without ground truth; ETH3D's masks hold 255 and 0 (everything not non-occluded).
inline constexpr float kMaskNonOccluded = 255.0f, kMaskOccluded = 128.0f, kMaskInvalid = 0.0f;

enum class EvalRegion { All, NonOccluded, Occluded };

// Errors over the pixels of one region: EPE (mean |pred - gt|, px), BP-t (% of pixels with
// |err| > t) and D1 (KITTI's: % with |err| > 3 px and > 5% of gt). NaN when the region is empty.
struct DisparityMetrics {
  int64_t pixels = 0;
  double epe, bad05, bad1, bad2, bad3, d1;
  DisparityMetrics();
};

// A pixel counts when its ground truth is finite (All) and, for the other regions, the mask says
// non-occluded (255) or not (any other code: occluded), as the ETH3D and KITTI evaluations
// split them. A non-finite prediction counts as disparity 0. prediction, groundTruth and mask
// are {1, 1, H, W} of one size.
DisparityMetrics evaluateDisparity(const HostTensor& prediction, const HostTensor& groundTruth, const HostTensor* mask,
                                   EvalRegion region);

struct SceneMetrics {
  DisparityMetrics all;
  std::optional<DisparityMetrics> nonOccluded, occluded;  // only with a mask
};
SceneMetrics evaluateScene(const HostTensor& prediction, const HostTensor& groundTruth,
                           const std::optional<HostTensor>& mask);

// The mean over scenes of each metric (empty regions left out), pixels summed.
DisparityMetrics meanMetrics(const std::vector<DisparityMetrics>& scenes);

enum class Benchmark { Middlebury, Kitti2012, Kitti2015, Eth3d };
// "middlebury", "kitti2012", "kitti2015", "eth3d"; an Error listing them otherwise.
Benchmark parseBenchmark(const std::string& name);
std::string benchmarkName(Benchmark benchmark);

// One stereo pair with its ground truth. mask: a Middlebury-style mask0nocc.png; nonOccludedGt:
// KITTI's disp_noc PNG, from which the mask is derived. Either may be empty.
struct EvalScene {
  std::string name, left, right, groundTruth, mask, nonOccludedGt;
};

// The scenes under root in the benchmark's own layout, sorted by name:
//  - middlebury: root/<scene>/{im0.png, im1.png, disp0GT.pfm, mask0nocc.png}, root being a
//    training{F,H,Q} directory, or a MiddEval3 directory holding exactly one of them;
//  - eth3d: root/<scene>/{im0.png, im1.png} with disp0GT.pfm and mask0nocc.png beside them or
//    in root_gt/<scene>/ (ETH3D ships two_view_training and two_view_training_gt);
//  - kitti2012: root/colored_0/NNNNNN_10.png, colored_1/, disp_occ/ (all), disp_noc/;
//  - kitti2015: root/image_2/NNNNNN_10.png, image_3/, disp_occ_0/ (all), disp_noc_0/.
// The masks are optional; images and all-pixel ground truth are required. Throws an Error naming
// the directory or file that is missing.
std::vector<EvalScene> findScenes(Benchmark benchmark, const std::string& root);

// Ground truth disparity by extension: .pfm (non-finite = invalid) or a KITTI 16-bit .png (0 =
// invalid); invalid pixels are +inf.
HostTensor readGroundTruth(const std::string& path);
// A scene's ground truth and, where the layout has one, its mask.
struct GroundTruth {
  HostTensor disparity;
  std::optional<HostTensor> mask;
};
GroundTruth loadGroundTruth(const EvalScene& scene);
// An 8-bit grey mask0nocc.png as region codes; an Error unless each value is 0, 128 or 255.
HostTensor readMask(const std::string& path);

// Per-scene results and how they are printed and written.
struct EvalRow {
  std::string scene;
  int64_t width = 0, height = 0;
  SceneMetrics metrics;
  double inferenceMs = 0.0;
};
struct EvalRun {
  std::string benchmark, model, device;
  int iterations = 0;
  std::vector<EvalRow> rows;
};
// Aligned text table: one line per scene and region, then the mean.
std::string formatEvalTable(const EvalRun& run);
void writeEvalCsv(const std::string& path, const EvalRun& run);
void writeEvalJson(const std::string& path, const EvalRun& run);

// OpenCV's StereoSGBM (3-way), the classical baseline: disparities 0..numDisparities-1, P1 and P2
// of 8 and 32 x 3 x blockSize^2, unmatched pixels filled from the row's background. These
// defaults give EPE 1.48 px and BP-2 9.0% on Motorcycle at quarter size (docs/design.md §6).
struct SgbmOptions {
  int numDisparities = 64;
  int blockSize = 3;
  int uniquenessRatio = 15;
};
HostTensor sgbmDisparity(const Image8& left, const Image8& right, const SgbmOptions& options = {});

}  // namespace cogstereo
