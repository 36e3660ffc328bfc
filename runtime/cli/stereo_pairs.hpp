#pragma once
// The pairs `cogstereo stereo` runs in batch mode: from a list file or two folders, each with
// the name its outputs take.
#include <string>
#include <vector>

namespace cogstereo::cli {

struct StereoPair {
  std::string left, right;
  std::string name;  // unique within the batch; the outputs' file stem
};

// A list file: one pair a line, "LEFT RIGHT" separated by spaces or tabs; blank lines and lines
// starting with # are skipped; relative paths are relative to the list's folder. Names: the left
// path relative to the folder all left images share, its extension dropped and its '/' made '_'
// (Adirondack/im0.png -> Adirondack_im0). An Error names the file and line of a malformed
// line, or the two pairs that would write one name.
std::vector<StereoPair> pairsFromList(const std::string& listPath);

// The images in leftDir (.png .jpg .jpeg .bmp .ppm .pgm .pfm, sorted by name) paired with the file
// of the same name in rightDir; the name is the file's stem. An Error names a left image with no
// right one, and a folder without images.
std::vector<StereoPair> pairsFromFolders(const std::string& leftDir, const std::string& rightDir);

}  // namespace cogstereo::cli
