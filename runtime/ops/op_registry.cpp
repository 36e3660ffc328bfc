// Dispatches a node to its op family: kernel planning and the CPU reference run.
#include "cogstereo/error.hpp"
#include "ops/ops.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

void foldGroups(uint64_t groups, const DeviceInfo& device, uint32_t out[3], const std::string& node) {
  const uint64_t maxX = device.maxComputeWorkGroupCount[0];
  const uint64_t x = groups < maxX ? groups : maxX;
  const uint64_t y = (groups + x - 1) / x;
  if (y > device.maxComputeWorkGroupCount[1])
    throw Error(ErrorKind::Unsupported, node + ": " + std::to_string(groups) +
                                            " workgroups exceed the device's dispatch limits");
  out[0] = static_cast<uint32_t>(x ? x : 1);
  out[1] = static_cast<uint32_t>(y ? y : 1);
  out[2] = 1;
}

NodeKernels planNode(const Graph& graph, int node, const PlanOptions& options) {
  const Graph::Node& n = graph.nodes()[node];
  switch (n.op) {
    case OpKind::Activation:
    case OpKind::Binary:
      return planElementwise(graph, n, options);
    case OpKind::Conv2d:
      return planConv2d(graph, n, options);
    case OpKind::LayerNorm:
      return planLayerNorm(graph, n, options);
    case OpKind::Attention:
      return planAttention(graph, n, options);
    case OpKind::ConvTranspose2d:
      return planConvTranspose2d(graph, n, options);
    case OpKind::Resize:
      return planResize(graph, n, options);
    case OpKind::PrependToken:
    case OpKind::TokensToImage:
      return planTokens(graph, n, options);
    case OpKind::InstanceNorm:
      return planInstanceNorm(graph, n, options);
    case OpKind::Concat:
      return planConcat(graph, n, options);
    case OpKind::Conv3d:
      return planConv3d(graph, n, options);
    case OpKind::ConvTranspose3d:
      return planConvTranspose3d(graph, n, options);
    case OpKind::AvgPool2d:
      return planAvgPool2d(graph, n, options);
    case OpKind::GruReset:
    case OpKind::GruUpdate:
      return planGruGate(graph, n, options);
    case OpKind::ContextUpsample:
      return planContextUpsample(graph, n, options);
    case OpKind::Pad:
    case OpKind::Crop:
      return planWindowCopy(graph, n, options);
    case OpKind::GwcVolume:
      return planGwcVolume(graph, n, options);
    case OpKind::DisparityRegression:
      return planDisparityRegression(graph, n, options);
    case OpKind::AllPairsCorrelation:
      return planAllPairsCorrelation(graph, n, options);
    case OpKind::GeometryLookup:
      return planGeometryLookup(graph, n, options);
    case OpKind::Reshape:
      return planReshape(graph, n, options);
    case OpKind::DepthToChannels:
      return planDepthToChannels(graph, n, options);
    case OpKind::LukssAnchors:
      return planLukssAnchors(graph, n, options);
    case OpKind::LukssFit:
      return planLukssFit(graph, n, options);
    case OpKind::LukssApply:
      return planLukssApply(graph, n, options);
  }
  throw Error(ErrorKind::Unsupported, n.name + ": no kernel for this op");
}

std::map<std::string, HostTensor> referenceRun(const Graph& graph, const std::map<std::string, HostTensor>& inputs) {
  std::vector<HostTensor> values(graph.tensors().size());
  for (size_t i = 0; i < graph.tensors().size(); ++i) {
    const auto& t = graph.tensors()[i];
    if (t.kind == TensorKind::Input) {
      auto it = inputs.find(t.name);
      if (it == inputs.end()) throw Error(ErrorKind::InvalidArgument, "input '" + t.name + "' was not given");
      values[i] = it->second;
    } else if (t.kind == TensorKind::Constant) {
      values[i] = graph.constants().at(static_cast<int>(i));
    }
  }
  for (const Graph::Node& n : graph.nodes()) {
    const auto in = [&](int k) -> const HostTensor& { return values[n.inputs[k]]; };
    switch (n.op) {
      case OpKind::Activation:
        values[n.output] = referenceActivation(in(0), std::get<ActivationAttrs>(n.attrs).act);
        break;
      case OpKind::Binary:
        values[n.output] = referenceBinary(std::get<BinaryAttrs>(n.attrs).op, in(0), in(1));
        break;
      case OpKind::Conv2d: {
        const auto& a = std::get<Conv2dAttrs>(n.attrs);
        values[n.output] = referenceConv2d(in(0), in(1), a.hasBias ? &in(2) : nullptr, a.params, a.act,
                                           a.hasResidual ? &in(static_cast<int>(n.inputs.size()) - 1) : nullptr,
                                           a.residualOffset);
        break;
      }
      case OpKind::LayerNorm:
        values[n.output] = referenceLayerNorm(in(0), in(1), in(2), std::get<LayerNormAttrs>(n.attrs).eps);
        break;
      case OpKind::Attention:
        values[n.output] = referenceAttention(in(0), in(1), in(2), std::get<AttentionAttrs>(n.attrs).params);
        break;
      case OpKind::ConvTranspose2d: {
        const auto& a = std::get<ConvTranspose2dAttrs>(n.attrs);
        values[n.output] = referenceConvTranspose2d(in(0), in(1), a.hasBias ? &in(2) : nullptr, a.params, a.act);
        break;
      }
      case OpKind::Resize: {
        const Shape& s = graph.tensors()[n.output].shape;
        values[n.output] = referenceResize(in(0), s.h, s.w, std::get<ResizeAttrs>(n.attrs).mode);
        break;
      }
      case OpKind::PrependToken:
        values[n.output] = referencePrependToken(in(0), in(1));
        break;
      case OpKind::TokensToImage: {
        const Shape& s = graph.tensors()[n.output].shape;
        values[n.output] = referenceTokensToImage(in(0), std::get<TokensToImageAttrs>(n.attrs).skip, s.h, s.w);
        break;
      }
      case OpKind::InstanceNorm: {
        const auto& a = std::get<InstanceNormAttrs>(n.attrs);
        values[n.output] = referenceInstanceNorm(in(0), a.eps, a.act);
        break;
      }
      case OpKind::Concat: {
        std::vector<const HostTensor*> parts;
        for (size_t k = 0; k < n.inputs.size(); ++k) parts.push_back(&in(static_cast<int>(k)));
        values[n.output] = referenceConcat(parts);
        break;
      }
      case OpKind::Conv3d: {
        const auto& a = std::get<Conv3dAttrs>(n.attrs);
        values[n.output] = referenceConv3d(in(0), in(1), a.hasBias ? &in(2) : nullptr, a.params, a.act);
        break;
      }
      case OpKind::ConvTranspose3d: {
        const auto& a = std::get<ConvTranspose3dAttrs>(n.attrs);
        values[n.output] = referenceConvTranspose3d(in(0), in(1), a.hasBias ? &in(2) : nullptr, a.params, a.act);
        break;
      }
      case OpKind::AvgPool2d: {
        const auto& a = std::get<AvgPool2dAttrs>(n.attrs);
        values[n.output] = referenceAvgPool2d(in(0), a.kernel, a.stride, a.pad);
        break;
      }
      case OpKind::GruReset:
        values[n.output] = referenceGruReset(in(0), in(1));
        break;
      case OpKind::GruUpdate:
        values[n.output] = referenceGruUpdate(in(0), in(1), in(2));
        break;
      case OpKind::ContextUpsample:
        values[n.output] = referenceContextUpsample(in(0), in(1), std::get<ContextUpsampleAttrs>(n.attrs).scale);
        break;
      case OpKind::Pad: {
        const auto& a = std::get<PadAttrs>(n.attrs);
        values[n.output] = referencePad(in(0), a.top, a.bottom, a.left, a.right);
        break;
      }
      case OpKind::Crop: {
        const auto& a = std::get<CropAttrs>(n.attrs);
        const Shape& s = graph.tensors()[n.output].shape;
        values[n.output] = referenceCrop(in(0), a.top, a.left, s.h, s.w);
        break;
      }
      case OpKind::Reshape:
        values[n.output] = HostTensor(graph.tensors()[n.output].shape, in(0).data);  // NCDHW order is kept
        break;
      case OpKind::DepthToChannels:
        values[n.output] = referenceDepthToChannels(in(0));
        break;
      case OpKind::GwcVolume: {
        const auto& a = std::get<GwcVolumeAttrs>(n.attrs);
        values[n.output] = referenceGwcVolume(in(0), in(1), a.groups, a.disparities);
        break;
      }
      case OpKind::DisparityRegression:
        values[n.output] = referenceDisparityRegression(in(0));
        break;
      case OpKind::AllPairsCorrelation:
        values[n.output] = referenceAllPairsCorrelation(in(0), in(1));
        break;
      case OpKind::GeometryLookup: {
        const auto& a = std::get<GeometryLookupAttrs>(n.attrs);
        values[n.output] = referenceGeometryLookup(in(0), in(1), in(2), a.levels, a.radius);
        break;
      }
      case OpKind::LukssAnchors:
        values[n.output] = referenceLukssAnchors(in(0), std::get<LukssAnchorsAttrs>(n.attrs).params);
        break;
      case OpKind::LukssFit:
        values[n.output] = referenceLukssFit(in(0), in(1), in(2), std::get<LukssFitAttrs>(n.attrs).params);
        break;
      case OpKind::LukssApply:
        values[n.output] = referenceLukssApply(in(0), in(1));
        break;
    }
  }
  std::map<std::string, HostTensor> out;
  for (const auto& [name, id] : graph.outputs()) out[name] = values[id];
  return out;
}

}  // namespace cogstereo::ops
