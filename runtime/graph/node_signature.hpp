#pragma once
// What a node computes, apart from its values: its tensors' shapes and the attributes that change
// the work (strides, padding, groups, heads, ...). Two nodes with the same op and signature run the
// same kernel on the same amount of data, which is how `cogstereo bench kernels` finds a model's
// unique kernel shapes.
#include <string>

#include "cogstereo/graph.hpp"

namespace cogstereo::graph {

// e.g. "1x32x60x80, 64x32x3x3, 1x64x1x1 -> 1x64x30x40 stride 2x2 pad 1x1"
std::string nodeSignature(const Graph& graph, int node);

}  // namespace cogstereo::graph
