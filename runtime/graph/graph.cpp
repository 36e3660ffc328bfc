// Graph construction with shape inference at each node.
#include "cogstereo/graph.hpp"

#include <cmath>
#include <utility>

#include "cogstereo/error.hpp"
#include "ops/ops.hpp"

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
  switch (op) {
    case OpKind::Activation:
      return "activation";
    case OpKind::Binary:
      return "binary";
    case OpKind::Conv2d:
      return "conv2d";
    case OpKind::LayerNorm:
      return "layer_norm";
    case OpKind::Attention:
      return "attention";
    case OpKind::ConvTranspose2d:
      return "conv_transpose2d";
    case OpKind::Resize:
      return "resize";
    case OpKind::PrependToken:
      return "prepend_token";
    case OpKind::TokensToImage:
      return "tokens_to_image";
    case OpKind::InstanceNorm:
      return "instance_norm";
    case OpKind::Concat:
      return "concat";
    case OpKind::Conv3d:
      return "conv3d";
    case OpKind::ConvTranspose3d:
      return "conv_transpose3d";
    case OpKind::AvgPool2d:
      return "avg_pool2d";
    case OpKind::GruReset:
      return "gru_reset";
    case OpKind::GruUpdate:
      return "gru_update";
    case OpKind::ContextUpsample:
      return "context_upsample";
    case OpKind::Pad:
      return "pad";
    case OpKind::Crop:
      return "crop";
    case OpKind::Reshape:
      return "reshape";
    case OpKind::DepthToChannels:
      return "depth_to_channels";
    case OpKind::GwcVolume:
      return "gwc_volume";
    case OpKind::DisparityRegression:
      return "disparity_regression";
    case OpKind::AllPairsCorrelation:
      return "all_pairs_correlation";
    case OpKind::GeometryLookup:
      return "geometry_lookup";
    case OpKind::LukssAnchors:
      return "lukss_anchors";
    case OpKind::LukssFit:
      return "lukss_fit";
    case OpKind::LukssApply:
      return "lukss_apply";
  }
  return "?";
}

namespace {
// zr must be cat[z, r] of h: h's shape with twice its channels.
void checkGruGates(const std::string& node, const Shape& zr, const Shape& h) {
  const Shape expected{h.n, 2 * h.c, h.h, h.w};
  if (!(zr == expected))
    throw Error(ErrorKind::InvalidArgument, node + ": zr " + zr.str() + " must be cat[z, r] of h " + h.str() +
                                                ": expected " + expected.str());
}

void checkShape(const std::string& what, const Shape& s) {
  if (s.n < 1 || s.c < 1 || s.h < 1 || s.w < 1 || s.d < 1)
    throw Error(ErrorKind::InvalidArgument, what + ": shape " + s.str() + " has an extent below 1");
}

// Ops written for volumes (N, C, D, H, W). Every other op indexes images only, so a volume
// reaching one is an error at the call, not a silently wrong result.
bool acceptsVolumes(OpKind op) {
  switch (op) {
    case OpKind::Activation:
    case OpKind::Binary:
    case OpKind::Concat:
    case OpKind::Conv3d:
    case OpKind::ConvTranspose3d:
    case OpKind::DisparityRegression:
    case OpKind::GeometryLookup:
    case OpKind::Reshape:
    case OpKind::DepthToChannels:
      return true;
    default:
      return false;
  }
}
}  // namespace

int Graph::addTensor(TensorInfo info) {
  if (names_.count(info.name)) throw Error(ErrorKind::InvalidArgument, "name '" + info.name + "' is used twice in the graph");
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

TensorRef Graph::addNode(OpKind op, std::string name, std::vector<int> inputs, NodeAttrs attrs, Shape outShape) {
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

TensorRef Graph::activation(TensorRef x, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, activationName(act.kind));
  const Shape s = checked(x, n).shape;
  return addNode(OpKind::Activation, n, {x.id}, ActivationAttrs{act}, s);
}

TensorRef Graph::binary(BinaryOp op, TensorRef a, TensorRef b, const std::string& name) {
  const std::string n = nodeName(name, op == BinaryOp::Add ? "add" : "mul");
  const Shape s = ops::inferBinaryShape(n, checked(a, n).shape, checked(b, n).shape);
  return addNode(OpKind::Binary, n, {a.id, b.id}, BinaryAttrs{op}, s);
}

TensorRef Graph::conv2d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, Conv2dParams params,
                        ActivationSpec act, const std::string& name) {
  return addConv2d(x, weight, bias, std::nullopt, 0, params, act, name);
}

TensorRef Graph::conv2dAdd(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, TensorRef residual,
                           int residualOffset, Conv2dParams params, ActivationSpec act, const std::string& name) {
  return addConv2d(x, weight, bias, residual, residualOffset, params, act, name);
}

TensorRef Graph::addConv2d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias,
                           std::optional<TensorRef> residual, int residualOffset, Conv2dParams params,
                           ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv2d");
  const TensorInfo& xi = checked(x, n);
  const TensorInfo& wi = checked(weight, n);
  if (wi.kind != TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument, n + ": the weight must be a constant (it is laid out for the kernel at compile)");
  if (wi.shape.isVolume())
    throw Error(ErrorKind::InvalidArgument, n + ": weight " + wi.shape.str() + " has a kernel depth; conv2d takes {Cout, Cin/groups, KH, KW}");
  const TensorInfo* bi = bias ? &checked(*bias, n) : nullptr;
  if (bi && bi->kind != TensorKind::Constant) throw Error(ErrorKind::InvalidArgument, n + ": the bias must be a constant");
  const Shape s = ops::inferConv2dShape(n, xi.shape, wi.shape, bi ? &bi->shape : nullptr, params);
  std::vector<int> inputs = {x.id, weight.id};
  if (bias) inputs.push_back(bias->id);
  Conv2dAttrs attrs{params, act, bias.has_value()};
  if (residual) {
    const Shape rs = checked(*residual, n).shape;
    if (residualOffset < 0 || residualOffset % 4)
      throw Error(ErrorKind::InvalidArgument, n + ": residual channel offset " + std::to_string(residualOffset) +
                                                  ", expected a multiple of 4 (>= 0)");
    if (rs.n != s.n || rs.h != s.h || rs.w != s.w || rs.d != 1 || rs.c < residualOffset + s.c)
      throw Error(ErrorKind::InvalidArgument,
                  n + ": residual " + rs.str() + ", expected " + std::to_string(s.n) + "x(>= " +
                      std::to_string(residualOffset + s.c) + ")x" + std::to_string(s.h) + "x" + std::to_string(s.w) +
                      " (output " + s.str() + " at channel offset " + std::to_string(residualOffset) + ")");
    inputs.push_back(residual->id);
    attrs.hasResidual = true;
    attrs.residualOffset = residualOffset;
  }
  return addNode(OpKind::Conv2d, n, std::move(inputs), attrs, s);
}

TensorRef Graph::linear(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, ActivationSpec act,
                        const std::string& name) {
  const std::string n = nodeName(name, "linear");
  const Shape xs = checked(x, n).shape, ws = checked(weight, n).shape;
  if (xs.h != 1)
    throw Error(ErrorKind::InvalidArgument, n + ": linear takes a token matrix {B, K, 1, M}, got " + xs.str());
  if (ws.h != 1 || ws.w != 1 || ws.c != xs.c)
    throw Error(ErrorKind::InvalidArgument, n + ": weight " + ws.str() + " does not fit input " + xs.str() +
                                                "; expected {N, " + std::to_string(xs.c) + ", 1, 1}");
  return conv2d(x, weight, bias, Conv2dParams{}, act, n);
}

TensorRef Graph::layerNorm(TensorRef x, TensorRef gamma, TensorRef beta, float eps, const std::string& name) {
  const std::string n = nodeName(name, "layer_norm");
  const Shape xs = checked(x, n).shape;
  for (const auto& [p, what] : {std::pair{gamma, "gamma"}, std::pair{beta, "beta"}}) {
    const TensorInfo& pi = checked(p, n);
    if (pi.kind != TensorKind::Constant)
      throw Error(ErrorKind::InvalidArgument, n + ": " + what + " must be a constant; '" + pi.name + "' is not");
    if (!(pi.shape == Shape{1, xs.c, 1, 1}))
      throw Error(ErrorKind::InvalidArgument, n + ": " + what + " " + pi.shape.str() + ", expected 1x" +
                                                  std::to_string(xs.c) + "x1x1");
  }
  if (!(eps > 0.0f)) throw Error(ErrorKind::InvalidArgument, n + ": eps must be positive");
  return addNode(OpKind::LayerNorm, n, {x.id, gamma.id, beta.id}, LayerNormAttrs{eps}, xs);
}

TensorRef Graph::instanceNorm(TensorRef x, float eps, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "instance_norm");
  const Shape xs = checked(x, n).shape;
  // PyTorch refuses it too: a single value has no spread to normalise by.
  if (xs.h * xs.w < 2)
    throw Error(ErrorKind::InvalidArgument, n + ": instance norm needs more than 1 spatial element, got " + xs.str());
  if (!(eps > 0.0f)) throw Error(ErrorKind::InvalidArgument, n + ": eps must be positive");
  return addNode(OpKind::InstanceNorm, n, {x.id}, InstanceNormAttrs{eps, act}, xs);
}

TensorRef Graph::concat(const std::vector<TensorRef>& inputs, const std::string& name) {
  const std::string n = nodeName(name, "concat");
  if (inputs.empty()) throw Error(ErrorKind::InvalidArgument, n + ": concat needs at least one input");
  const Shape first = checked(inputs[0], n).shape;
  Shape out = first;
  out.c = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const Shape s = checked(inputs[i], n).shape;
    if (s.n != first.n || s.h != first.h || s.w != first.w || s.d != first.d)
      throw Error(ErrorKind::InvalidArgument, n + ": input " + std::to_string(i) + " is " + s.str() +
                                                  "; every input must have input 0's N, H, W and depth (" + first.str() + ")");
    out.c += s.c;
  }
  if (inputs.size() > kConcatMaxInputs) {
    const std::vector<TensorRef> head(inputs.begin(), inputs.begin() + kConcatMaxInputs);
    std::vector<TensorRef> rest = {concat(head, n + ".head")};
    rest.insert(rest.end(), inputs.begin() + kConcatMaxInputs, inputs.end());
    return concat(rest, n);
  }
  std::vector<int> ids;
  for (TensorRef t : inputs) ids.push_back(t.id);
  return addNode(OpKind::Concat, n, std::move(ids), ConcatAttrs{}, out);
}

TensorRef Graph::attention(TensorRef q, TensorRef k, TensorRef v, AttentionParams params, const std::string& name) {
  const std::string n = nodeName(name, "attention");
  const Shape s = ops::inferAttentionShape(n, checked(q, n).shape, checked(k, n).shape, checked(v, n).shape, params);
  if (params.scale == 0.0f) params.scale = 1.0f / std::sqrt(static_cast<float>(params.dim / params.heads));
  return addNode(OpKind::Attention, n, {q.id, k.id, v.id}, AttentionAttrs{params}, s);
}

TensorRef Graph::convTranspose2d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias,
                                 ConvTranspose2dParams params, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv_transpose2d");
  const TensorInfo& wi = checked(weight, n);
  if (wi.kind != TensorKind::Constant) throw Error(ErrorKind::InvalidArgument, n + ": the weight must be a constant");
  const TensorInfo* bi = bias ? &checked(*bias, n) : nullptr;
  if (bi && bi->kind != TensorKind::Constant) throw Error(ErrorKind::InvalidArgument, n + ": the bias must be a constant");
  const Shape s = ops::inferConvTranspose2dShape(n, checked(x, n).shape, wi.shape, bi ? &bi->shape : nullptr, params);
  std::vector<int> inputs = {x.id, weight.id};
  if (bias) inputs.push_back(bias->id);
  return addNode(OpKind::ConvTranspose2d, n, std::move(inputs), ConvTranspose2dAttrs{params, act, bias.has_value()}, s);
}

TensorRef Graph::conv3d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, Conv3dParams params,
                        ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv3d");
  const TensorInfo& wi = checked(weight, n);
  if (wi.kind != TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument, n + ": the weight must be a constant (it is laid out for the kernel at compile)");
  const TensorInfo* bi = bias ? &checked(*bias, n) : nullptr;
  if (bi && bi->kind != TensorKind::Constant) throw Error(ErrorKind::InvalidArgument, n + ": the bias must be a constant");
  const Shape s = ops::inferConv3dShape(n, checked(x, n).shape, wi.shape, bi ? &bi->shape : nullptr, params);
  std::vector<int> inputs = {x.id, weight.id};
  if (bias) inputs.push_back(bias->id);
  return addNode(OpKind::Conv3d, n, std::move(inputs), Conv3dAttrs{params, act, bias.has_value()}, s);
}

TensorRef Graph::convTranspose3d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, Conv3dParams params,
                                 ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv_transpose3d");
  const TensorInfo& wi = checked(weight, n);
  if (wi.kind != TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument, n + ": the weight must be a constant (it is laid out for the kernel at compile)");
  const TensorInfo* bi = bias ? &checked(*bias, n) : nullptr;
  if (bi && bi->kind != TensorKind::Constant) throw Error(ErrorKind::InvalidArgument, n + ": the bias must be a constant");
  const Shape s = ops::inferConvTranspose3dShape(n, checked(x, n).shape, wi.shape, bi ? &bi->shape : nullptr, params);
  std::vector<int> inputs = {x.id, weight.id};
  if (bias) inputs.push_back(bias->id);
  return addNode(OpKind::ConvTranspose3d, n, std::move(inputs), ConvTranspose3dAttrs{params, act, bias.has_value()}, s);
}

TensorRef Graph::resize(TensorRef x, int64_t outH, int64_t outW, ResizeMode mode, const std::string& name) {
  const std::string n = nodeName(name, "resize");
  const Shape xs = checked(x, n).shape;
  if (outH < 1 || outW < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": output size " + std::to_string(outH) + "x" + std::to_string(outW) +
                                                " must be at least 1x1");
  return addNode(OpKind::Resize, n, {x.id}, ResizeAttrs{mode}, Shape{xs.n, xs.c, outH, outW});
}

TensorRef Graph::avgPool2d(TensorRef x, int kernel, int stride, int pad, const std::string& name) {
  const std::string n = nodeName(name, "avg_pool2d");
  const Shape xs = checked(x, n).shape;
  // PyTorch's own limits: a positive kernel and stride, padding at most half the kernel.
  if (kernel < 1 || stride < 1 || pad < 0 || 2 * pad > kernel)
    throw Error(ErrorKind::InvalidArgument, n + ": kernel " + std::to_string(kernel) + ", stride " + std::to_string(stride) +
                                                ", pad " + std::to_string(pad) +
                                                "; expected kernel >= 1, stride >= 1 and 0 <= pad <= kernel / 2");
  const int64_t outH = (xs.h + 2 * pad - kernel) / stride + 1, outW = (xs.w + 2 * pad - kernel) / stride + 1;
  if (xs.h + 2 * pad < kernel || xs.w + 2 * pad < kernel)
    throw Error(ErrorKind::InvalidArgument, n + ": input " + xs.str() + " padded by " + std::to_string(pad) +
                                                " is smaller than the kernel " + std::to_string(kernel));
  return addNode(OpKind::AvgPool2d, n, {x.id}, AvgPool2dAttrs{kernel, stride, pad}, Shape{xs.n, xs.c, outH, outW});
}

TensorRef Graph::gruReset(TensorRef zr, TensorRef h, const std::string& name) {
  const std::string n = nodeName(name, "gru_reset");
  const Shape hs = checked(h, n).shape;
  checkGruGates(n, checked(zr, n).shape, hs);
  return addNode(OpKind::GruReset, n, {zr.id, h.id}, GruGateAttrs{}, hs);
}

TensorRef Graph::gruUpdate(TensorRef h, TensorRef zr, TensorRef q, const std::string& name) {
  const std::string n = nodeName(name, "gru_update");
  const Shape hs = checked(h, n).shape;
  checkGruGates(n, checked(zr, n).shape, hs);
  const Shape qs = checked(q, n).shape;
  if (!(qs == hs)) throw Error(ErrorKind::InvalidArgument, n + ": q " + qs.str() + " must have h's shape " + hs.str());
  return addNode(OpKind::GruUpdate, n, {h.id, zr.id, q.id}, GruGateAttrs{}, hs);
}

TensorRef Graph::contextUpsample(TensorRef disp, TensorRef logits, float scale, const std::string& name) {
  const std::string n = nodeName(name, "context_upsample");
  const Shape ds = checked(disp, n).shape, ls = checked(logits, n).shape;
  if (ds.c != 1) throw Error(ErrorKind::InvalidArgument, n + ": disp " + ds.str() + " must have 1 channel");
  if (ls.c != 9) throw Error(ErrorKind::InvalidArgument, n + ": logits " + ls.str() + " must have 9 channels");
  if (ls.n != ds.n)
    throw Error(ErrorKind::InvalidArgument, n + ": logits " + ls.str() + " and disp " + ds.str() + " differ in batch");
  if (ls.h % ds.h != 0 || ls.w % ds.w != 0 || ls.h / ds.h != ls.w / ds.w)
    throw Error(ErrorKind::InvalidArgument, n + ": logits " + ls.str() + " must be an integer multiple f of disp " +
                                                ds.str() + ", the same f on both axes");
  return addNode(OpKind::ContextUpsample, n, {disp.id, logits.id}, ContextUpsampleAttrs{scale}, Shape{ds.n, 1, ls.h, ls.w});
}

TensorRef Graph::pad(TensorRef x, int top, int bottom, int left, int right, PadMode mode, const std::string& name) {
  const std::string n = nodeName(name, "pad");
  const Shape xs = checked(x, n).shape;
  if (top < 0 || bottom < 0 || left < 0 || right < 0)
    throw Error(ErrorKind::InvalidArgument, n + ": pads (top " + std::to_string(top) + ", bottom " + std::to_string(bottom) +
                                                ", left " + std::to_string(left) + ", right " + std::to_string(right) +
                                                ") must not be negative");
  return addNode(OpKind::Pad, n, {x.id}, PadAttrs{top, bottom, left, right, mode},
                 Shape{xs.n, xs.c, xs.h + top + bottom, xs.w + left + right});
}

TensorRef Graph::reshape(TensorRef x, Shape shape, const std::string& name) {
  const std::string n = nodeName(name, "reshape");
  const Shape xs = checked(x, n).shape;
  if (shape.n != xs.n || shape.c != xs.c || shape.d * shape.h * shape.w != xs.d * xs.h * xs.w || shape.numel() < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": cannot view " + xs.str() + " as " + shape.str() +
                                                ": N and C must stay and D x H x W keep its size");
  return addNode(OpKind::Reshape, n, {x.id}, ReshapeAttrs{}, shape);
}

TensorRef Graph::depthToChannels(TensorRef volume, const std::string& name) {
  const std::string n = nodeName(name, "depth_to_channels");
  const Shape xs = checked(volume, n).shape;
  if (xs.c != 1) throw Error(ErrorKind::InvalidArgument, n + ": volume " + xs.str() + " must have one channel");
  return addNode(OpKind::DepthToChannels, n, {volume.id}, DepthToChannelsAttrs{}, Shape{xs.n, xs.d, xs.h, xs.w});
}

TensorRef Graph::crop(TensorRef x, int top, int left, int64_t h, int64_t w, const std::string& name) {
  const std::string n = nodeName(name, "crop");
  const Shape xs = checked(x, n).shape;
  if (top < 0 || left < 0 || h < 1 || w < 1 || top + h > xs.h || left + w > xs.w)
    throw Error(ErrorKind::InvalidArgument, n + ": rows [" + std::to_string(top) + ", " + std::to_string(top + h) +
                                                ") and columns [" + std::to_string(left) + ", " + std::to_string(left + w) +
                                                ") are not inside " + xs.str());
  return addNode(OpKind::Crop, n, {x.id}, CropAttrs{top, left}, Shape{xs.n, xs.c, h, w});
}

TensorRef Graph::prependToken(TensorRef image, TensorRef token, const std::string& name) {
  const std::string n = nodeName(name, "prepend_token");
  const Shape xs = checked(image, n).shape;
  const TensorInfo& ti = checked(token, n);
  if (!(ti.shape == Shape{1, xs.c, 1, 1}))
    throw Error(ErrorKind::InvalidArgument, n + ": token " + ti.shape.str() + ", expected 1x" + std::to_string(xs.c) + "x1x1");
  return addNode(OpKind::PrependToken, n, {image.id, token.id}, PrependTokenAttrs{}, Shape{xs.n, xs.c, 1, 1 + xs.h * xs.w});
}

TensorRef Graph::tokensToImage(TensorRef tokens, int skip, int64_t h, int64_t w, const std::string& name) {
  const std::string n = nodeName(name, "tokens_to_image");
  const Shape ts = checked(tokens, n).shape;
  if (ts.h != 1 || skip < 0 || h < 1 || w < 1 || ts.w != skip + h * w)
    throw Error(ErrorKind::InvalidArgument, n + ": tokens " + ts.str() + " do not hold " + std::to_string(skip) + " + " +
                                                std::to_string(h) + "x" + std::to_string(w) + " tokens");
  return addNode(OpKind::TokensToImage, n, {tokens.id}, TokensToImageAttrs{skip}, Shape{ts.n, ts.c, h, w});
}

void Graph::mark(const std::string& label) {
  if (!marks_.empty() && marks_.back().nodeCount == nodes_.size())
    throw Error(ErrorKind::InvalidArgument, "mark '" + label + "': no node since mark '" + marks_.back().label + "'");
  marks_.push_back({nodes_.size(), label});
}

TensorRef Graph::gwcVolume(TensorRef left, TensorRef right, int groups, int disparities, const std::string& name) {
  const std::string n = nodeName(name, "gwc_volume");
  const Shape l = checked(left, n).shape, r = checked(right, n).shape;
  if (!(l == r))
    throw Error(ErrorKind::InvalidArgument, n + ": left " + l.str() + " and right " + r.str() + " must have the same shape");
  if (groups < 1 || l.c % groups != 0)
    throw Error(ErrorKind::InvalidArgument, n + ": " + std::to_string(l.c) + " channels do not split into " +
                                                std::to_string(groups) + " groups (C % groups must be 0)");
  if (disparities < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": disparities must be at least 1, got " + std::to_string(disparities));
  Shape out{l.n, groups, l.h, l.w};
  out.d = disparities;
  return addNode(OpKind::GwcVolume, n, {left.id, right.id}, GwcVolumeAttrs{groups, disparities}, out);
}

TensorRef Graph::disparityRegression(TensorRef logits, const std::string& name) {
  const std::string n = nodeName(name, "disparity_regression");
  const Shape s = checked(logits, n).shape;
  if (s.c != 1)
    throw Error(ErrorKind::InvalidArgument, n + ": logits " + s.str() + " have " + std::to_string(s.c) +
                                                " channels; expected a one-channel volume {N, 1, D, H, W}");
  return addNode(OpKind::DisparityRegression, n, {logits.id}, DisparityRegressionAttrs{}, Shape{s.n, 1, s.h, s.w});
}

TensorRef Graph::allPairsCorrelation(TensorRef left, TensorRef right, const std::string& name) {
  const std::string n = nodeName(name, "all_pairs_correlation");
  const Shape l = checked(left, n).shape, r = checked(right, n).shape;
  if (!(l == r))
    throw Error(ErrorKind::InvalidArgument, n + ": left " + l.str() + " and right " + r.str() + " must have the same shape");
  return addNode(OpKind::AllPairsCorrelation, n, {left.id, right.id}, AllPairsCorrelationAttrs{}, Shape{l.n, l.w, l.h, l.w});
}

TensorRef Graph::geometryLookup(TensorRef geo, TensorRef corr, TensorRef disp, int levels, int radius,
                                const std::string& name) {
  const std::string n = nodeName(name, "geometry_lookup");
  const Shape g = checked(geo, n).shape, c = checked(corr, n).shape, d = checked(disp, n).shape;
  const Shape wantCorr{g.n, g.w, g.h, g.w}, wantDisp{g.n, 1, g.h, g.w};
  if (!(c == wantCorr))
    throw Error(ErrorKind::InvalidArgument, n + ": corr " + c.str() + " does not fit geo " + g.str() +
                                                "; expected {N, W, H, W} = " + wantCorr.str());
  if (!(d == wantDisp))
    throw Error(ErrorKind::InvalidArgument, n + ": disp " + d.str() + " does not fit geo " + g.str() +
                                                "; expected {N, 1, H, W} = " + wantDisp.str());
  if (levels < 1 || levels > kGeometryMaxLevels)
    throw Error(ErrorKind::InvalidArgument, n + ": levels must be 1 to " + std::to_string(kGeometryMaxLevels) +
                                                ", got " + std::to_string(levels));
  if ((g.d >> (levels - 1)) < 1 || (g.w >> (levels - 1)) < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": " + std::to_string(levels) + " levels pool depth " +
                                                std::to_string(g.d) + " or width " + std::to_string(g.w) +
                                                " to nothing (each level halves them, rounding down)");
  if (radius < 0) throw Error(ErrorKind::InvalidArgument, n + ": radius must be at least 0, got " + std::to_string(radius));
  const Shape out{g.n, int64_t{levels} * (2 * radius + 1) * (g.c + 1), g.h, g.w};
  return addNode(OpKind::GeometryLookup, n, {geo.id, corr.id, disp.id}, GeometryLookupAttrs{levels, radius}, out);
}

void Graph::output(const std::string& name, TensorRef t) {
  checked(t, "output '" + name + "'");
  if (outputs_.count(name)) throw Error(ErrorKind::InvalidArgument, "output '" + name + "' is declared twice");
  if (tensors_[t.id].kind == TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument, "output '" + name + "' is a constant; outputs must be computed");
  outputs_[name] = t.id;
}

namespace {
// LU-KSS works on one map {1, 1, h, w} whose pixel indices are exact floats.
void checkLukssMap(const std::string& node, const char* what, const Shape& s) {
  if (s.n != 1 || s.c != 1)
    throw Error(ErrorKind::InvalidArgument, node + ": " + what + " " + s.str() + " must be one map {1, 1, h, w}");
  if (s.h * s.w >= (int64_t{1} << 24))
    throw Error(ErrorKind::InvalidArgument, node + ": " + what + " " + s.str() + " has " + std::to_string(s.h * s.w) +
                                                " pixels; pixel indices are floats, so at most 2^24 - 1");
}

void checkLukssParams(const std::string& node, const LukssParams& p) {
  if (!(p.theta >= 0.0 && p.theta <= 1.0))
    throw Error(ErrorKind::InvalidArgument, node + ": theta must be in [0, 1], got " + std::to_string(p.theta));
  if (p.knn < 1 || p.knn > Graph::kLukssMaxKnn)
    throw Error(ErrorKind::InvalidArgument, node + ": knn must be 1 to " + std::to_string(Graph::kLukssMaxKnn) +
                                                ", got " + std::to_string(p.knn));
  if (!(p.knnEps > 0.0f))
    throw Error(ErrorKind::InvalidArgument, node + ": knnEps must be positive, got " + std::to_string(p.knnEps));
  if (!(p.ridge >= 0.0f))
    throw Error(ErrorKind::InvalidArgument, node + ": ridge must be at least 0, got " + std::to_string(p.ridge));
}
}  // namespace

TensorRef Graph::lukssAnchors(TensorRef uncertainty, const LukssParams& p, const std::string& name) {
  const std::string n = nodeName(name, "lukss_anchors");
  const Shape u = checked(uncertainty, n).shape;
  checkLukssParams(n, p);
  checkLukssMap(n, "uncertainty", u);
  if ((u.h - 1) * (u.h - 1) + (u.w - 1) * (u.w - 1) > int64_t{0xFFFFFFFF})
    throw Error(ErrorKind::InvalidArgument, n + ": uncertainty " + u.str() +
                                                " is too long for 32-bit squared pixel distances");
  return addNode(OpKind::LukssAnchors, n, {uncertainty.id}, LukssAnchorsAttrs{p}, Shape{1, 1 + 2 * int64_t{p.knn}, u.h, u.w});
}

TensorRef Graph::lukssFit(TensorRef dNew, TensorRef dPrev, TensorRef anchorGraph, const LukssParams& p,
                          const std::string& name) {
  const std::string n = nodeName(name, "lukss_fit");
  const Shape x = checked(dNew, n).shape, y = checked(dPrev, n).shape, a = checked(anchorGraph, n).shape;
  checkLukssParams(n, p);
  checkLukssMap(n, "dNew", x);
  if (!(y == x))
    throw Error(ErrorKind::InvalidArgument, n + ": dPrev " + y.str() + " must have dNew's shape " + x.str());
  const Shape want{1, 1 + 2 * int64_t{p.knn}, x.h, x.w};
  if (!(a == want))
    throw Error(ErrorKind::InvalidArgument, n + ": anchor graph " + a.str() + " does not fit dNew " + x.str() +
                                                " and knn " + std::to_string(p.knn) + "; expected " + want.str());
  return addNode(OpKind::LukssFit, n, {dNew.id, dPrev.id, anchorGraph.id}, LukssFitAttrs{p}, Shape{1, 2, x.h, x.w});
}

TensorRef Graph::lukssApply(TensorRef dNew, TensorRef fit, const std::string& name) {
  const std::string n = nodeName(name, "lukss_apply");
  const Shape x = checked(dNew, n).shape, f = checked(fit, n).shape;
  checkLukssMap(n, "dNew", x);
  const Shape want{1, 2, x.h, x.w};
  if (!(f == want))
    throw Error(ErrorKind::InvalidArgument, n + ": fit " + f.str() + " does not fit dNew " + x.str() + "; expected " +
                                                want.str());
  return addNode(OpKind::LukssApply, n, {dNew.id, fit.id}, LukssApplyAttrs{}, x);
}

}  // namespace cogstereo
