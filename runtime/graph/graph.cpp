// The graph itself: tensors, names, the checks every node gets, outputs and marks. Each op's
// builder, with its own checks and shape inference, is in runtime/ops/<op>.cpp.
#include "cogstereo/graph.hpp"

#include <utility>

#include "cogstereo/error.hpp"

namespace cogstereo {

const char* activationName(Activation a) {
  switch (a) {
    case Activation::None:
      return "none";
    case Activation::ReLU:
      return "relu";
    case Activation::ReLU6:
      return "relu6";
    case Activation::LeakyReLU:
      return "leaky_relu";
    case Activation::Sigmoid:
      return "sigmoid";
    case Activation::Tanh:
      return "tanh";
    case Activation::GELU:
      return "gelu";
  }
  return "?";
}

const char* opKindName(OpKind op) {
#define COGSTEREO_OP_NAME(Kind, name, volumes) name,
  static constexpr const char* kNames[] = {COGSTEREO_OPS(COGSTEREO_OP_NAME)};
#undef COGSTEREO_OP_NAME
  const auto i = static_cast<size_t>(op);
  return i < kOpCount ? kNames[i] : "?";
}

namespace {
void checkShape(const std::string& what, const Shape& s) {
  if (s.n < 1 || s.c < 1 || s.h < 1 || s.w < 1 || s.d < 1)
    throw Error(ErrorKind::InvalidArgument, what + ": shape " + s.str() + " has an extent below 1");
}

// Ops written for volumes (N, C, D, H, W), as the op list says. Every other op indexes images
// only, so a volume reaching one is an error at the call, not a silently wrong result.
bool acceptsVolumes(OpKind op) {
#define COGSTEREO_OP_VOLUMES(Kind, name, volumes) volumes,
  static constexpr bool kVolumes[] = {COGSTEREO_OPS(COGSTEREO_OP_VOLUMES)};
#undef COGSTEREO_OP_VOLUMES
  return kVolumes[static_cast<size_t>(op)];
}
}  // namespace

int Graph::addTensor(TensorInfo info) {
  if (names_.count(info.name))
    throw Error(ErrorKind::InvalidArgument, "name '" + info.name + "' is used twice in the graph");
  names_[info.name] = static_cast<int>(tensors_.size());
  tensors_.push_back(std::move(info));
  return static_cast<int>(tensors_.size() - 1);
}

const Graph::TensorInfo& Graph::checked(TensorRef t, const std::string& what) const {
  if (t.id < 0 || t.id >= static_cast<int>(tensors_.size()))
    throw Error(ErrorKind::InvalidArgument, what + ": tensor id " + std::to_string(t.id) + " is not in this graph");
  return tensors_[t.id];
}

const Graph::TensorInfo& Graph::info(TensorRef t) const { return checked(t, "Graph::info"); }

std::string Graph::nodeName(const std::string& given, const char* op) const {
  return given.empty() ? std::string(op) + "_" + std::to_string(nodes_.size()) : given;
}

TensorRef Graph::input(const std::string& name, Shape shape) {
  checkShape("input '" + name + "'", shape);
  return {addTensor({name, shape, TensorKind::Input, -1})};
}

TensorRef Graph::constant(const std::string& name, HostTensor value) {
  checkShape("constant '" + name + "'", value.shape);
  if (static_cast<int64_t>(value.data.size()) != value.shape.numel())
    throw Error(ErrorKind::InvalidArgument, "constant '" + name + "' of shape " + value.shape.str() + " holds " +
                                                std::to_string(value.data.size()) + " values");
  const int id = addTensor({name, value.shape, TensorKind::Constant, -1});
  constants_[id] = std::move(value);
  return {id};
}

TensorRef Graph::addNode(std::string name, std::vector<int> inputs, NodeAttrs attrs, Shape outShape) {
  const auto op = static_cast<OpKind>(attrs.index());
  if (!acceptsVolumes(op))
    for (size_t i = 0; i < inputs.size(); ++i) {
      const TensorInfo& t = tensors_[inputs[i]];
      if (t.shape.isVolume() && t.kind != TensorKind::Constant)
        throw Error(ErrorKind::InvalidArgument, name + ": input " + std::to_string(i) + " is the volume " +
                                                    t.shape.str() + "; " + opKindName(op) + " takes images (depth 1)");
    }
  const int nodeIndex = static_cast<int>(nodes_.size());
  const int out = addTensor({name + ":out", outShape, TensorKind::Intermediate, nodeIndex});
  nodes_.push_back({op, std::move(name), std::move(inputs), out, std::move(attrs)});
  return {out};
}

Graph::ConvInputs Graph::convInputs(const std::string& node, TensorRef x, TensorRef weight,
                                    std::optional<TensorRef> bias) const {
  ConvInputs in;
  in.x = checked(x, node).shape;
  const TensorInfo& wi = checked(weight, node);
  if (wi.kind != TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument,
                node + ": the weight must be a constant (it is laid out for the kernel at compile)");
  in.weight = wi.shape;
  in.ids = {x.id, weight.id};
  if (bias) {
    const TensorInfo& bi = checked(*bias, node);
    if (bi.kind != TensorKind::Constant)
      throw Error(ErrorKind::InvalidArgument, node + ": the bias must be a constant");
    in.bias = bi.shape;
    in.ids.push_back(bias->id);
  }
  return in;
}

void Graph::mark(const std::string& label) {
  if (!marks_.empty() && marks_.back().nodeCount == nodes_.size())
    throw Error(ErrorKind::InvalidArgument, "mark '" + label + "': no node since mark '" + marks_.back().label + "'");
  marks_.push_back({nodes_.size(), label});
}

void Graph::output(const std::string& name, TensorRef t) {
  checked(t, "output '" + name + "'");
  if (outputs_.count(name)) throw Error(ErrorKind::InvalidArgument, "output '" + name + "' is declared twice");
  if (tensors_[t.id].kind == TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument, "output '" + name + "' is a constant; outputs must be computed");
  outputs_[name] = t.id;
}

void Graph::keepFp32(TensorRef t) {
  checked(t, "keepFp32");
  tensors_[t.id].keepFp32 = true;
}

}  // namespace cogstereo
