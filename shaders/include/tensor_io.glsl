// How kernels read and write NC4HW4 tensors (vec4 texels), one source for every storage
// variant: a kernel declares its tensors with TENSOR_IN / TENSOR_OUT and touches them only
// through LOAD4 / STORE4, and the build picks the variant by defines (cmake/Shaders.cmake):
//   default               reads through uniform texel buffers: on lavapipe texelFetch is
//                         branch-free where a storage-buffer load at a computed address loops
//                         over the SIMD lanes (docs/design.md §2)
//   TENSOR_READS_STORAGE  reads through storage buffers, for devices whose texel buffers are
//                         too small for the tensors (maxTexelBufferElements of 65536)
// Writes always go through storage buffers.
#ifndef COGSTEREO_TENSOR_IO_GLSL
#define COGSTEREO_TENSOR_IO_GLSL

#ifdef TENSOR_READS_STORAGE
#define TENSOR_IN(binding_, name) layout(binding = binding_) readonly buffer name##Tensor { vec4 name[]; }
#define LOAD4(name, index) name[index]
#else
#define TENSOR_IN(binding_, name) layout(binding = binding_) uniform samplerBuffer name
#define LOAD4(name, index) texelFetch(name, index)
#endif

#define TENSOR_OUT(binding_, name) layout(binding = binding_) writeonly buffer name##Tensor { vec4 name[]; }
#define STORE4(name, index, value) name[index] = (value)

#endif
