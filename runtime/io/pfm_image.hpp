#pragma once
// A PFM file's floats as stored, top row first: the image reader and the map reader share it.
#include <cstdint>
#include <string>
#include <vector>

namespace cogstereo {

struct PfmImage {
  int64_t height = 0, width = 0, channels = 1;  // "Pf": 1, "PF": 3 (RGB)
  std::vector<float> values;                    // H x W x channels
};
PfmImage readPfmImage(const std::string& path);

}  // namespace cogstereo
