#include "bench/groups.hpp"

#include <algorithm>
#include <functional>

namespace cogstereo::bench {

namespace {

std::vector<GroupTime> groupBy(const std::vector<NodeTiming>& nodes,
                               const std::function<std::string(const NodeTiming&)>& groupOf) {
  std::map<std::string, GroupTime> by;
  for (const NodeTiming& t : nodes) {
    const std::string name = groupOf(t);
    GroupTime& g = by[name];
    g.name = name;
    ++g.nodes;
    g.ms += t.ms;
    g.gflop += t.gflop;
    g.gbytes += t.gbytes;
  }
  return slowestFirst(by);
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// DAv2's nodes (runtime/models/dav2.cpp): the ViT's are "pretrained.*", "tokens" and
// "pos_embed"; the DPT head's everything after them.
std::string dav2Stage(const std::string& node) {
  if (startsWith(node, "pretrained.") || node == "tokens" || node == "pos_embed") return "DINOv2 encoder";
  return "DPT head";
}

// IGEV's nodes (runtime/models/igev_graph.cpp) and CogStereo's additions (cogstereo_graph.cpp).
std::string stereoStage(const std::string& node) {
  const auto starts = [&](const char* p) { return startsWith(node, p); };
  if (starts("dav2.")) return "CogStereo: DAv2 features (left)";
  if (starts("adapter.")) return "CogStereo: uncertainty adapter";
  if (starts("ugsca.")) return "CogStereo: UG-SCA";
  if (starts("lukss.")) return "CogStereo: LU-KSS anchor graph";
  if (starts("uncertainty_")) return "CogStereo: uncertainty upsample";
  if (starts("left.feature") || starts("right.feature")) return "feature (MobileNetV2 + neck, L+R)";
  if (starts("left.stem") || starts("right.stem")) return "stem_2 + stem_4 (L+R)";
  if (starts("left.") || starts("right.")) return "match conv + desc (L+R)";
  if (starts("gwc_volume") || starts("corr_stem") || starts("corr_feature_att")) return "gwc volume + corr_stem + att";
  if (starts("cost_agg")) return "cost_agg hourglass (3-D)";
  if (starts("classifier") || starts("init_disp")) return "classifier + disparity regression";
  if (starts("cnet")) return "cnet context encoder";
  if (starts("context_zqr")) return "context_zqr_convs";
  if (starts("all_pairs_corr")) return "all-pairs correlation";
  if (starts("iter")) {  // "iter<N>.<layer>"
    const std::string layer = node.substr(node.find('.') + 1);
    if (startsWith(layer, "geo_feat")) return "update: geometry lookup";
    if (startsWith(layer, "lukss")) return "update: LU-KSS";
    if (startsWith(layer, "gru")) return "update: " + layer.substr(0, 5);
    if (startsWith(layer, "encoder")) return "update: motion encoder";
    if (startsWith(layer, "disp")) return "update: disp head";
    if (startsWith(layer, "mask")) return "update: mask_feat_4 (last)";
    return "update: pool / interp";
  }
  return "final upsample";
}

}  // namespace

std::vector<GroupTime> slowestFirst(const std::map<std::string, GroupTime>& groups) {
  std::vector<GroupTime> out;
  for (const auto& [name, g] : groups) out.push_back(g);
  std::stable_sort(out.begin(), out.end(), [](const GroupTime& a, const GroupTime& b) { return a.ms > b.ms; });
  return out;
}

std::vector<GroupTime> familyTimes(const std::vector<NodeTiming>& nodes) {
  return groupBy(nodes, [](const NodeTiming& t) { return t.op; });
}

std::string stageOf(const std::string& family, const std::string& node) {
  return family == "dav2" ? dav2Stage(node) : stereoStage(node);
}

std::vector<GroupTime> stageTimes(const std::string& family, const std::vector<NodeTiming>& nodes) {
  return groupBy(nodes, [&](const NodeTiming& t) { return stageOf(family, t.node); });
}

}  // namespace cogstereo::bench
