#include "bench/roofline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cogstereo::bench {

Roofline Roofline::of(const Peaks& p) { return {p.fp32Gflops.median, p.copyGBps.median}; }

double Roofline::boundGflops(double flopPerByte) const { return std::min(peakGflops, flopPerByte * bandwidthGBps); }

double Roofline::fraction(double gflop, double gbytes, double ms) const {
  if (gflop <= 0 || gbytes <= 0 || ms <= 0) return 0.0;
  return gflop / (ms * 1e-3) / boundGflops(gflop / gbytes);
}

namespace {

// Log-log plot area: x is flop per byte, y GFLOPS.
struct Axes {
  double left = 70, top = 40, width = 560, height = 400;
  double xMin = 0.01, xMax = 1000, yMin = 0.01, yMax = 1000;
  double x(double v) const { return left + width * std::log10(v / xMin) / std::log10(xMax / xMin); }
  double y(double v) const { return top + height * (1.0 - std::log10(v / yMin) / std::log10(yMax / yMin)); }
};

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char s[256];
  std::snprintf(s, sizeof s, f, a, b, c, d);
  return s;
}

std::string escape(const std::string& t) {
  std::string out;
  for (char c : t) out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return out;
}

// Each op its own colour in every picture: hues a golden angle apart in op-list order
// (include/cogstereo/op_list.hpp), darker and lighter in turn, so that ops whose hues come
// close (13 apart in the list: 12 degrees) still differ in lightness.
std::string opColour(const std::string& op) {
  size_t index = kOpCount;
  for (size_t i = 0; i < kOpCount; ++i)
    if (op == opKindName(static_cast<OpKind>(i))) index = i;
  if (index == kOpCount) return "#7f7f7f";
  return fmt("hsl(%.0f, 70%%, %.0f%%)", std::fmod(static_cast<double>(index) * 137.508, 360.0),
             index % 2 ? 32.0 : 55.0);
}

}  // namespace

std::string rooflineSvg(const Roofline& roof, const std::vector<NodeTiming>& nodes,
                        const std::vector<GroupTime>& families, const std::string& title) {
  Axes a;
  a.yMax = std::pow(10.0, std::ceil(std::log10(std::max(roof.peakGflops, 1.0) * 2)));
  a.yMin = a.yMax / 1e6;
  const double barsLeft = a.left + a.width + 170, barsWidth = 300;
  std::string svg =
      fmt(R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="%.0f" height="%.0f" font-family="sans-serif" font-size="12">)svg",
          barsLeft + barsWidth + 90, a.top + a.height + 66) +
      "\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += fmt(R"svg(<text x="%.0f" y="20" font-size="14">)svg", a.left) + escape(title) + "</text>\n";
  // Grid and labels, one line per decade.
  for (double v = a.xMin; v <= a.xMax * 1.001; v *= 10)
    svg += fmt(R"svg(<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#ddd"/>)svg", a.x(v), a.top, a.x(v),
               a.top + a.height) +
           fmt(R"svg(<text x="%.1f" y="%.1f" text-anchor="middle">%g</text>)svg", a.x(v), a.top + a.height + 16, v) +
           "\n";
  for (double v = a.yMin; v <= a.yMax * 1.001; v *= 10)
    svg += fmt(R"svg(<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#ddd"/>)svg", a.left, a.y(v),
               a.left + a.width, a.y(v)) +
           fmt(R"svg(<text x="%.1f" y="%.1f" text-anchor="end">%g</text>)svg", a.left - 6, a.y(v) + 4, v) + "\n";
  svg +=
      fmt(R"svg(<text x="%.1f" y="%.1f" text-anchor="middle">arithmetic intensity (flop per byte of the node's tensors)</text>)svg",
          a.left + a.width / 2, a.top + a.height + 36) +
      "\n" +
      fmt(R"svg(<text transform="translate(18,%.1f) rotate(-90)" text-anchor="middle">GFLOPS (GPU timestamps)</text>)svg",
          a.top + a.height / 2) +
      "\n";
  svg +=
      fmt(R"svg(<text x="%.1f" y="%.1f" fill="#555">Winograd nodes count the direct convolution's flops, so they can sit above the roof</text>)svg",
          a.left, a.top + a.height + 54) +
      "\n";
  // The roofs: bandwidth up to the ridge point, then the fp32 peak.
  const double ridge = roof.peakGflops / roof.bandwidthGBps;
  const double x0 = std::max(a.xMin, a.yMin / roof.bandwidthGBps);
  svg += fmt(R"svg(<polyline fill="none" stroke="black" stroke-width="2" points="%.1f,%.1f %.1f,%.1f )svg", a.x(x0),
             a.y(x0 * roof.bandwidthGBps), a.x(ridge), a.y(roof.peakGflops)) +
         fmt(R"svg(%.1f,%.1f"/>)svg", a.x(a.xMax), a.y(roof.peakGflops)) + "\n";
  svg += fmt(R"svg(<text x="%.1f" y="%.1f">fp32 peak %.1f GFLOPS</text>)svg", a.x(ridge) + 6, a.y(roof.peakGflops) - 6,
             roof.peakGflops) +
         fmt(R"svg(<text x="%.1f" y="%.1f" transform="rotate(-35 %.1f %.1f)">)svg", a.x(x0 * 3),
             a.y(x0 * 3 * roof.bandwidthGBps) - 8, a.x(x0 * 3), a.y(x0 * 3 * roof.bandwidthGBps) - 8) +
         fmt("%.1f GB/s</text>\n", roof.bandwidthGBps);
  for (const NodeTiming& n : nodes) {
    if (n.gflop <= 0 || n.gbytes <= 0 || n.ms <= 0) continue;
    const double intensity = std::clamp(n.gflop / n.gbytes, a.xMin, a.xMax);
    const double gflops = std::clamp(n.gflop / (n.ms * 1e-3), a.yMin, a.yMax);
    svg += fmt(R"svg(<circle cx="%.1f" cy="%.1f" r="3" fill-opacity="0.7" fill=")svg", a.x(intensity), a.y(gflops)) +
           opColour(n.op) + "\"><title>" + escape(n.node + " (" + n.op + ")") +
           fmt(": %.3f ms, %.2f GFLOPS, %.2f flop/B</title></circle>\n", n.ms, n.gflop / (n.ms * 1e-3),
               n.gflop / n.gbytes);
  }
  // The op families' GPU time, slowest first, in their colours: the legend as well.
  double total = 0;
  for (const GroupTime& f : families) total += f.ms;
  svg +=
      fmt(R"svg(<text x="%.1f" y="%.1f">GPU time by op family (%.1f ms)</text>)svg", barsLeft - 160, a.top - 6, total) +
      "\n";
  const double rowHeight = std::min(22.0, a.height / std::max<size_t>(1, families.size()));
  for (size_t i = 0; i < families.size(); ++i) {
    const GroupTime& f = families[i];
    const double yRow = a.top + rowHeight * static_cast<double>(i);
    svg += fmt(R"svg(<text x="%.1f" y="%.1f" text-anchor="end">)svg", barsLeft - 6, yRow + rowHeight * 0.7) +
           escape(f.name) + "</text>" +
           fmt(R"svg(<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill=")svg", barsLeft, yRow + 2,
               std::max(1.0, barsWidth * f.ms / std::max(total, 1e-9)), rowHeight - 4) +
           opColour(f.name) + "\"/>" +
           fmt(R"svg(<text x="%.1f" y="%.1f">%.1f ms</text>)svg",
               barsLeft + std::max(1.0, barsWidth * f.ms / std::max(total, 1e-9)) + 4, yRow + rowHeight * 0.7, f.ms) +
           "\n";
  }
  return svg + "</svg>\n";
}

}  // namespace cogstereo::bench
