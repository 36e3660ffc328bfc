#pragma once
// Model configs from the JSON a converted file's metadata holds: a file of one model has it as
// "config", a CogStereo file has its parts' as "igev_config" (the base's, whichever the base)
// and "dav2_config". Each missing,
// mistyped or unsupported field is an Error naming the file.
#include <string>

#include "cogstereo/dav2.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "weights/json.hpp"

namespace cogstereo::models {

// selective: Selective-IGEV, whose channel attention needs a GRU width of at least 16.
IgevConfig igevConfigFromJson(const json::Value& config, const std::string& name, const std::string& path,
                              bool selective = false);
RaftStereoConfig raftStereoConfigFromJson(const json::Value& config, const std::string& name, const std::string& path);
Dav2Config dav2ConfigFromJson(const json::Value& config, const std::string& name, const std::string& path);

}  // namespace cogstereo::models
