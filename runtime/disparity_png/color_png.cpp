// A map as a colour PNG with its colour bar and value range, through OpenCV (cogstereo_tools).
#include "cogstereo/disparity_png.hpp"
#include "disparity_png/picture.hpp"

namespace cogstereo {

void writeColorPng(const std::string& path, const HostTensor& map, ColourMap colours, const std::string& label) {
  picture::checkMap(map, "cannot write '" + path + "'");
  const picture::ValueRange range = picture::finiteRange(map);
  picture::writePng(path, picture::withColourBar(picture::colourise(map, colours, range), colours, range, label));
}

}  // namespace cogstereo
