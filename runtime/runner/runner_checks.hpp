#pragma once
// What both runners check: their options before they make a Context, an image before it runs.
#include <memory>
#include <string>

#include "cogstereo/context.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/runner.hpp"

namespace cogstereo::detail {

// checkRunnerOptions, then the Context options.context asks for.
std::unique_ptr<Context> checkedContext(const RunnerOptions& options);
// An Error(InvalidArgument) naming the image ("left", "image", ...) unless it has a positive
// size and H x W x 3 bytes.
void checkImage8(const Image8& image, const std::string& which);
// An Error(InvalidArgument) unless the family a weights file holds is a stereo network the
// runtime runs (cogstereo, igev); RAFT-Stereo and Selective-IGEV files convert already, and are
// told apart from files that hold no stereo network at all.
void checkStereoFamily(const std::string& weightsPath, const std::string& family);

}  // namespace cogstereo::detail
