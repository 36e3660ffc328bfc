#pragma once
// The roofline: what a kernel of a given arithmetic intensity (flop per byte moved) can reach
// on the device, min(peak FLOPS, intensity x bandwidth), from the measured peaks; how far each
// node of a profiled run is from it; and the picture (SVG): every node (or unique kernel) as a
// point on log-log axes under the two roofs, coloured by op, beside the ops' GPU time as bars.
#include <string>
#include <vector>

#include "bench/groups.hpp"
#include "bench/peaks.hpp"
#include "cogstereo/executor.hpp"

namespace cogstereo::bench {

struct Roofline {
  double peakGflops = 0, bandwidthGBps = 0;
  static Roofline of(const Peaks& p);  // median fp32 multiply-add, median copy bandwidth
  double boundGflops(double flopPerByte) const;
  // Achieved GFLOPS over the bound at the node's intensity; 0 for a node without work or time.
  double fraction(double gflop, double gbytes, double ms) const;
};

// points: their op, ms, gflop and gbytes place them, node names their tooltip; families: the
// bars (familyTimes), each in its op's colour.
std::string rooflineSvg(const Roofline& roof, const std::vector<NodeTiming>& points,
                        const std::vector<GroupTime>& families, const std::string& title);

}  // namespace cogstereo::bench
