// Indices of a dispatch whose 1-D workgroup count the runtime folded into x * y to stay within
// the device's x limit (ops::DispatchBuilder::foldedGroups). The shader's push block, named p,
// holds groupsX: the x count the fold used.
#ifndef COGSTEREO_DISPATCH_INDEX_GLSL
#define COGSTEREO_DISPATCH_INDEX_GLSL

// This workgroup's index in the unfolded 1-D order.
#define FOLDED_GROUP (int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x))
// This invocation's index in the unfolded 1-D order.
#define FOLDED_INVOCATION (FOLDED_GROUP * int(gl_WorkGroupSize.x) + int(gl_LocalInvocationID.x))

#endif
