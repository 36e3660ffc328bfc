// Runs a fixed computation once on the default device and writes the raw bits of its outputs
// to a file, so a test can compare runs under different LP_NUM_THREADS settings.
//   graph_digest OUT_FILE                   the sample graph (one node of each kernel family)
//   graph_digest OUT_FILE --dav2 WEIGHTS    Depth-Anything-V2 on a fixed 40x50 image
//   graph_digest OUT_FILE --igev WEIGHTS    IGEV-Stereo (or Selective-IGEV), 3 iterations, on a fixed 48x70 pair
//   graph_digest OUT_FILE --raft-stereo WEIGHTS  RAFT-Stereo, 3 iterations, on the same pair
//   graph_digest OUT_FILE --cogstereo WEIGHTS  CogStereo, 3 iterations, on the same pair: disparity, then uncertainty
//   graph_digest OUT_FILE --winograd        two Winograd 3x3 convs (batch 2, odd sizes, residual)
//   graph_digest OUT_FILE --lukss           LU-KSS anchors, fit and apply on a 61x83 map, both non-anchor modes
#include <cstdio>
#include <fstream>
#include <string>

#include "cogstereo/cogstereo.hpp"
#include "cogstereo/dav2.hpp"
#include "sample_graph.hpp"

namespace {
void write(std::ofstream& f, const cogstereo::HostTensor& t) {
  f.write(reinterpret_cast<const char*>(t.data.data()), static_cast<std::streamsize>(t.data.size() * sizeof(float)));
}
}  // namespace

int main(int argc, char** argv) {
  const std::string model = argc >= 3 ? argv[2] : "";
  const bool stereo = model == "--igev" || model == "--raft-stereo" || model == "--cogstereo";
  if (argc != 2 && !(argc == 4 && (model == "--dav2" || stereo)) &&
      !(argc == 3 && (model == "--winograd" || model == "--lukss"))) {
    std::fprintf(stderr,
                 "usage: graph_digest OUT_FILE [--dav2 WEIGHTS | --igev WEIGHTS | --raft-stereo WEIGHTS | --cogstereo "
                 "WEIGHTS | --winograd | --lukss]\n");
    return 2;
  }
  try {
    cogstereo::Context ctx;
    std::ofstream f(argv[1], std::ios::binary);
    if (stereo) {
      cogstereo::Image8 left{48, 70, std::vector<unsigned char>(48 * 70 * 3)}, right = left;
      for (size_t i = 0; i < left.bgr.size(); ++i) {
        left.bgr[i] = static_cast<unsigned char>((i * 2654435761u) >> 24);
        right.bgr[i] = static_cast<unsigned char>(((i + 5) * 2654435761u) >> 24);
      }
      if (model == "--igev") {
        cogstereo::IgevStereo net(ctx, argv[3], 48, 70, 3);
        write(f, net.run(left, right));
      } else if (model == "--raft-stereo") {
        cogstereo::RaftStereo net(ctx, argv[3], 48, 70, 3);
        write(f, net.run(left, right));
      } else {
        cogstereo::CogStereo net(ctx, argv[3], 48, 70, 3, 56);
        const cogstereo::CogStereo::Result r = net.run(left, right);
        write(f, r.disparity);
        write(f, r.uncertainty);
      }
    } else if (model == "--dav2") {
      cogstereo::Image8 image{40, 50, std::vector<unsigned char>(40 * 50 * 3)};
      for (size_t i = 0; i < image.bgr.size(); ++i) image.bgr[i] = static_cast<unsigned char>((i * 2654435761u) >> 24);
      cogstereo::DepthAnythingV2 model(ctx, argv[3], 40, 50, 56);
      write(f, model.run(image));
    } else if (model == "--winograd") {
      using namespace cogstereo;
      const Conv2dParams same{.padH = 1, .padW = 1};
      Graph g;
      auto x = g.input("x", {2, 36, 23, 29});
      auto a = g.conv2d(x, g.constant("a.w", testutil::sampleTensor({40, 36, 3, 3}, 11, 0.2f)),
                        g.constant("a.b", testutil::sampleTensor({1, 40, 1, 1}, 12, 0.2f)), same, {Activation::ReLU});
      g.output("y", g.conv2dAdd(a, g.constant("b.w", testutil::sampleTensor({30, 40, 3, 3}, 13, 0.2f)), std::nullopt, x,
                                4, same, {Activation::Tanh}));
      CompileOptions o;
      o.winograd = true;
      Executor exec(ctx, g, o);
      for (const auto& [name, t] : exec.run({{"x", testutil::sampleTensor({2, 36, 23, 29}, 14, 1.0f)}})) write(f, t);
    } else if (model == "--lukss") {
      using namespace cogstereo;
      const Shape map{1, 1, 61, 83};
      Graph g;
      auto u = g.input("u", map), x = g.input("x", map), y = g.input("y", map);
      for (const bool knn : {false, true}) {
        LukssParams p;
        p.knnNonAnchor = knn;
        auto graph = g.lukssAnchors(u, p);
        auto fit = g.lukssFit(x, y, graph, p);
        g.output(knn ? "knn_graph" : "global_graph", graph);
        g.output(knn ? "knn_aligned" : "global_aligned", g.lukssApply(x, fit));
      }
      Executor exec(ctx, g);
      for (const auto& [name, t] : exec.run({{"u", testutil::sampleTensor(map, 21, 1.0f)},
                                             {"x", testutil::sampleTensor(map, 22, 5.0f)},
                                             {"y", testutil::sampleTensor(map, 23, 5.0f)}}))
        write(f, t);
    } else {
      const cogstereo::Graph g = testutil::buildSampleGraph();
      cogstereo::Executor exec(ctx, g);
      for (const auto& [name, t] :
           exec.run({{"image", testutil::sampleTensor(testutil::sampleInputShape(), 99, 1.0f)}}))
        write(f, t);
    }
    return f ? 0 : 1;
  } catch (const cogstereo::Error& e) {
    std::fprintf(stderr, "graph_digest: %s\n", e.what());
    return 1;
  }
}
