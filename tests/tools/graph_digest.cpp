// Runs the sample graph once on the default device and writes the raw bits of its outputs
// to a file, so a test can compare runs under different LP_NUM_THREADS settings.
//   graph_digest OUT_FILE
#include <cstdio>
#include <fstream>

#include "cogstereo/cogstereo.hpp"
#include "sample_graph.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: graph_digest OUT_FILE\n");
    return 2;
  }
  try {
    cogstereo::Context ctx;
    const cogstereo::Graph g = testutil::buildSampleGraph();
    cogstereo::Executor exec(ctx, g);
    const auto out = exec.run({{"image", testutil::sampleTensor(testutil::sampleInputShape(), 99, 1.0f)}});
    std::ofstream f(argv[1], std::ios::binary);
    for (const auto& [name, t] : out)
      f.write(reinterpret_cast<const char*>(t.data.data()), static_cast<std::streamsize>(t.data.size() * sizeof(float)));
    return f ? 0 : 1;
  } catch (const cogstereo::Error& e) {
    std::fprintf(stderr, "graph_digest: %s\n", e.what());
    return 1;
  }
}
