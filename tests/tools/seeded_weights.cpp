// Writes seeded weights for the model a golden file describes (writeSeededWeightsOfGolden), so a
// script can run the models without real checkpoints (scripts/output_digests.sh).
//   seeded_weights GOLDEN.safetensors FAMILY SEED OUT.safetensors
#include <cstdio>
#include <string>

#include "cogstereo/error.hpp"
#include "cogstereo/weights.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: seeded_weights GOLDEN.safetensors FAMILY SEED OUT.safetensors\n");
    return 2;
  }
  try {
    cogstereo::writeSeededWeightsOfGolden(argv[4], std::stoull(argv[3]), cogstereo::WeightStore(argv[1]), argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seeded_weights: %s\n", e.what());
    return 1;
  }
  return 0;
}
