#pragma once
// Every op of the graph, one line each: X(Kind, "name", takes volumes).
//
// The list is the one shared place an op is named. From it come OpKind, NodeAttrs (whose
// alternatives are Kind##Attrs in this order, so a node's attributes say its op), the op's
// printed name, whether it accepts volumes {N, C, D, H, W}, and the runtime's tables of
// planners and CPU references. Everything else about an op lives in its own files:
// runtime/ops/<op>.cpp (builder, checks, shape inference, kernel planning), <op>_ref.cpp (the
// plain C++ reference) and shaders/<op>*.comp. docs/CONTRIBUTING.md walks through adding one.
#define COGSTEREO_OPS(X) \
  X(Activation, "activation", true) \
  X(Binary, "binary", true) \
  X(Conv2d, "conv2d", false) \
  X(LayerNorm, "layer_norm", false) \
  X(Attention, "attention", false) \
  X(ConvTranspose2d, "conv_transpose2d", false) \
  X(Resize, "resize", false) \
  X(PrependToken, "prepend_token", false) \
  X(TokensToImage, "tokens_to_image", false) \
  X(InstanceNorm, "instance_norm", false) \
  X(Concat, "concat", true) \
  X(Conv3d, "conv3d", true) \
  X(ConvTranspose3d, "conv_transpose3d", true) \
  X(AvgPool2d, "avg_pool2d", false) \
  X(GruReset, "gru_reset", false) \
  X(GruUpdate, "gru_update", false) \
  X(ContextUpsample, "context_upsample", false) \
  X(Pad, "pad", false) \
  X(Crop, "crop", false) \
  X(GwcVolume, "gwc_volume", false) \
  X(DisparityRegression, "disparity_regression", true) \
  X(AllPairsCorrelation, "all_pairs_correlation", false) \
  X(GeometryLookup, "geometry_lookup", true) \
  X(Reshape, "reshape", true) \
  X(DepthToChannels, "depth_to_channels", true) \
  X(LukssAnchors, "lukss_anchors", false) \
  X(LukssFit, "lukss_fit", false) \
  X(LukssApply, "lukss_apply", false) \
  X(Blend, "blend", false) \
  X(Reduce, "reduce", false) \
  /* a new op's line goes above this one */
