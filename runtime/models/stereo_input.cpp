#include "models/stereo_input.hpp"

namespace cogstereo::models {

StereoInput stereoInput(Graph& g, int64_t height, int64_t width) {
  const int64_t ph = (-height % 32 + 32) % 32, pw = (-width % 32 + 32) % 32;
  StereoInput in{g.input("left", {1, 3, height, width}),
                 g.input("right", {1, 3, height, width}),
                 height,
                 width,
                 static_cast<int>(ph / 2),
                 static_cast<int>(pw / 2),
                 width + pw};
  if (ph || pw) {
    in.left = g.pad(in.left, in.top, static_cast<int>(ph) - in.top, in.leftPad, static_cast<int>(pw) - in.leftPad,
                    PadMode::Replicate, "pad_left");
    in.right = g.pad(in.right, in.top, static_cast<int>(ph) - in.top, in.leftPad, static_cast<int>(pw) - in.leftPad,
                     PadMode::Replicate, "pad_right");
  }
  return in;
}

TensorRef StereoInput::crop(Graph& g, TensorRef x, const std::string& name) const {
  const Shape s = g.shape(x);
  if (s.h == height && s.w == width) return x;
  return g.crop(x, top, leftPad, height, width, name);
}

}  // namespace cogstereo::models
