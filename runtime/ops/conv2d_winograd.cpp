// Winograd F(4x4, 3x3) for 3x3, stride-1, pad-1 convolutions (groups = 1): per chunk of 4x4
// output tiles, an input transform into scratch, 36 GEMMs [tiles x Cin] @ [Cin x Cout] on the
// implicit-GEMM kernel (one weight set per tile position), and an output transform with bias,
// residual and activation fused. 2.25x fewer multiplies than the direct sum, at the price of
// different rounding (the transforms scale values by up to 8; tests allow for it).
#include "cogstereo/error.hpp"
#include "ops/conv2d_winograd.hpp"

#include <algorithm>

#include "ops/conv_gemm_launch.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/fused_activation.hpp"
#include "ops/layout.hpp"

namespace cogstereo::ops {

namespace {

constexpr int kPositions = 36;  // 6x6 transformed tile
constexpr uint32_t kLocal = 64;
// A chunk's scratch stays within this many bytes (and the device's binding limits): small
// enough to stay near the caches, large enough that the GEMM has rows to fill its tiles.
constexpr uint64_t kChunkBytes = 64ull << 20;

// G of F(4x4, 3x3): the 6x3 matrix that spreads a 3-tap filter over the 6 transformed taps.
constexpr double kG[6][3] = {{1.0 / 4, 0, 0},
                             {-1.0 / 6, -1.0 / 6, -1.0 / 6},
                             {-1.0 / 6, 1.0 / 6, -1.0 / 6},
                             {1.0 / 24, 1.0 / 12, 1.0 / 6},
                             {1.0 / 24, -1.0 / 12, 1.0 / 6},
                             {0, 0, 1}};

// U = G g G^T for every (co, ci), in double, rounded once: texel ((e * cin4 + c4) * 4 + lane) *
// cout4 + n4 as conv_gemm reads its weights, e = 6 * row + column of the transformed tile.
std::vector<float> transformWeights(const HostTensor& w, int64_t cin4, int64_t cout4) {
  const int64_t cout = w.shape.n, cin = w.shape.c;
  std::vector<float> u(static_cast<size_t>(kPositions * cin4 * 4 * cout4 * 4), 0.0f);
  for (int64_t co = 0; co < cout; ++co)
    for (int64_t ci = 0; ci < cin; ++ci) {
      double gg[6][3];  // G g
      for (int r = 0; r < 6; ++r)
        for (int kx = 0; kx < 3; ++kx) {
          gg[r][kx] = 0.0;
          for (int ky = 0; ky < 3; ++ky) gg[r][kx] += kG[r][ky] * w.at(co, ci, ky, kx);
        }
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
          double s = 0.0;
          for (int kx = 0; kx < 3; ++kx) s += gg[r][kx] * kG[c][kx];
          const int64_t e = r * 6 + c;
          u[static_cast<size_t>((e * cin4 * 4 + ci) * cout4 * 4 + co)] = static_cast<float>(s);
        }
    }
  return u;
}

}  // namespace

bool useWinograd(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& p = std::get<Conv2dAttrs>(node.attrs).params;
  const Shape& x = graph.tensors()[node.inputs[0]].shape;
  const Shape& w = graph.tensors()[node.inputs[1]].shape;
  const bool fits = w.h == 3 && w.w == 3 && p.strideH == 1 && p.strideW == 1 && p.padH == 1 && p.padW == 1 &&
                    p.dilationH == 1 && p.dilationW == 1 && p.groups == 1;
  if (!fits) return false;
  // Narrow layers leave the GEMM too little work per transformed texel to pay for the transforms.
  // F(4x4, 3x3)'s output transform multiplies by up to 8 what rounding its tiles leave: stored
  // in fp16 they gave 1/100 of the output's range (conv2d kernel cases), so fp16 storage runs
  // the direct GEMM unless Winograd is forced, and a forced one keeps its tiles and weights fp32.
  return options.winograd.value_or(x.c >= 16 && w.n >= 16 && options.precision == Precision::FP32);
}

NodeKernels planWinograd(const Graph& graph, const Graph::Node& node, std::vector<float> bias, const PlanOptions& opt) {
  const auto& attrs = std::get<Conv2dAttrs>(node.attrs);
  const Shape& x = graph.tensors()[node.inputs[0]].shape;
  const Shape& y = graph.tensors()[node.output].shape;
  const int64_t cin4 = channels4(x), cout4 = channels4(y);
  const int64_t tilesH = ceilDiv(y.h, 4), tilesW = ceilDiv(y.w, 4), tilesPerImage = tilesH * tilesW;
  const int64_t tiles = y.n * tilesPerImage;
  const DeviceInfo& dev = *opt.device;
  uint64_t limit =
      std::min<uint64_t>({kChunkBytes, dev.maxStorageBufferRange, uint64_t(dev.maxTexelBufferElements) * 16});
  if (opt.maxScratchBytes) limit = std::min(limit, opt.maxScratchBytes);
  const uint64_t tileBytes = uint64_t(kPositions) * std::max(cin4, cout4) * 16;
  const int64_t chunk = std::max<int64_t>(1, std::min<int64_t>(tiles, static_cast<int64_t>(limit / tileBytes)));
  const int residualInput = static_cast<int>(node.inputs.size()) - 1;
  const int64_t resC4 = attrs.hasResidual ? channels4(graph.tensors()[node.inputs[residualInput]].shape) : 0;

  NodeKernels k;
  const HostTensor& w = graph.constants().at(node.inputs[1]);
  k.prepared.push_back(
      {"winograd:" + std::to_string(node.inputs[1]) + ":" + std::to_string(cin4) + ":" + std::to_string(cout4),
       [&w, cin4, cout4] { return transformWeights(w, cin4, cout4); }, true});
  k.prepared.push_back(preparedValue(std::move(bias)));
  // The GEMM adds no bias.
  k.prepared.push_back(preparedValue(std::vector<float>(static_cast<size_t>(cout4 * 4), 0.0f)));
  k.scratchBytes = {static_cast<uint64_t>(kPositions * cin4 * chunk * 16),
                    static_cast<uint64_t>(kPositions * cout4 * chunk * 16)};
  for (int64_t base = 0; base < tiles; base += chunk) {
    const int64_t count = std::min(chunk, tiles - base);
    k.dispatches.push_back(DispatchBuilder(vk::Shader::winograd_input, node.name)
                               .push({{"inH", x.h},
                                      {"inW", x.w},
                                      {"cin4", cin4},
                                      {"tilesW", tilesW},
                                      {"tilesPerImage", tilesPerImage},
                                      {"tileBase", base},
                                      {"chunk", count}})
                               .read(tensor(node.inputs[0]))
                               .write(scratch(0))
                               .invocations(count * cin4, kLocal, dev)
                               .build());

    ConvGemmShape gs;
    gs.batch = kPositions;
    gs.inH = gs.outH = 1;
    gs.inW = gs.outW = count;
    gs.cin4 = cin4;
    gs.cout = y.c;
    gs.weightSetTexels = cin4 * 4 * cout4;
    k.dispatches.push_back(convGemmDispatches(gs, opt, node.name)[0]
                               .read(scratch(0))
                               .read(prepared(0))
                               .read(prepared(2))
                               .write(scratch(1))
                               .read(scratch(0))
                               .build());

    DispatchBuilder out(vk::Shader::winograd_output, node.name);
    k.dispatches.push_back(specifyActivation(out, attrs.act)
                               .spec({{"RESIDUAL", attrs.hasResidual}})
                               .push({{"outH", y.h},
                                      {"outW", y.w},
                                      {"cout", y.c},
                                      {"cout4", cout4},
                                      {"tilesW", tilesW},
                                      {"tilesPerImage", tilesPerImage},
                                      {"tileBase", base},
                                      {"chunk", count},
                                      {"resC4", resC4},
                                      {"resOff4", attrs.residualOffset / 4}})
                               .read(scratch(1))
                               .read(prepared(1))
                               .write(tensor(node.output))
                               .read(attrs.hasResidual ? tensor(node.inputs[residualInput]) : scratch(1))
                               .invocations(count * cout4, kLocal, dev)
                               .build());
  }
  return k;
}

}  // namespace cogstereo::ops
