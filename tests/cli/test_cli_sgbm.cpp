// `cogstereo eval --model sgbm`: the classical baseline through the command line, scored with
// the networks' metrics, and the errors of its options.
#include <doctest/doctest.h>

#include "cli_util.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/io.hpp"

using namespace clitest;
using namespace cogstereo;

TEST_CASE("cogstereo eval --model sgbm scores the baseline with the same metrics, and needs no weights") {
  // The right view shows the pattern 8 px further on: disparity 8 everywhere.
  const std::string left = writePpm(96, 48, "sgbm_l.ppm", 0), right = writePpm(96, 48, "sgbm_r.ppm", 8);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const std::string gt = tmp("sgbm_gt.pfm").string(), csv = tmp("sgbm.csv").string();
  writePfm(gt, HostTensor(Shape{1, 1, 48, 96}, 8.0f));
  Run r = cli("eval --model sgbm --left '" + left + "' --right '" + right + "' --gt '" + gt + "' --csv '" + csv + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err.find("eval: sgbm on") != std::string::npos);
  const std::string table = slurp(csv);
  CHECK(table.find("sgbm") != std::string::npos);
  const DisparityMetrics m =
      evaluateDisparity(sgbmDisparity(readImage8(left), readImage8(right)), readPfm(gt), nullptr, EvalRegion::All);
  CHECK(m.epe < 1.0);  // left of x = 8 nothing matches; the rest is found
  r = cli("eval --model sgbm --left '" + left + "' --right '" + right + "' --gt '" + left + "'");
  CHECK(r.code == 1);  // a PPM is no ground truth
  CHECK(r.err.find(left) != std::string::npos);
  r = cli("eval --model sgbm --weights '" + weights + "' --left '" + left + "' --right '" + right + "' --gt x.pfm");
  CHECK(r.code == 2);
  CHECK(r.err.find("--model sgbm takes no --weights") != std::string::npos);
  r = cli("eval --left '" + left + "' --right '" + right + "' --gt x.pfm");
  CHECK(r.code == 2);
  CHECK(r.err.find("--weights is required (or --model sgbm, which needs none)") != std::string::npos);
  r = cli("eval --model sgbm --sgbm-disparities 20 --left '" + left + "' --right '" + right + "' --gt x.pfm");
  CHECK(r.code == 2);
  CHECK(r.err.find("--sgbm-disparities must be a multiple of 16, got 20") != std::string::npos);
  r = cli("eval --model igev --weights '" + weights + "' --sgbm-disparities 32 --left '" + left + "' --right '" +
          right + "' --gt x.pfm");
  CHECK(r.code == 2);
  CHECK(r.err.find("--sgbm-disparities applies to --model sgbm only") != std::string::npos);
  for (const auto& p : {left, right, weights, gt, csv}) fs::remove(p);
}
