// How kernels read and write NC4HW4 tensors (vec4 texels), one source for every storage
// variant: a kernel declares its tensors with TENSOR_IN / TENSOR_OUT and touches them only
// through LOAD4 / STORE4, and the build picks the read path by defines (cmake/Shaders.cmake):
//   default               reads through uniform texel buffers: on lavapipe texelFetch is
//                         branch-free where a storage-buffer load at a computed address loops
//                         over the SIMD lanes (docs/design.md §2)
//   TENSOR_READS_STORAGE  reads through storage buffers, for devices whose texel buffers are
//                         too small for the tensors (maxTexelBufferElements of 65536)
// Writes always go through storage buffers.
//
// Each binding's storage precision is a specialization constant, NAME_HALF with id
// kHalfSpecBase + binding (20, runtime/vk/shader_interface.hpp), set per dispatch by the
// precision plan (runtime/graph/precision_plan.hpp): false, vec4 texels of fp32; true, of fp16,
// 8 bytes a texel. A texel buffer reads either through its view's format (R16G16B16A16_SFLOAT
// converts on the fetch); storage reads and all writes go through a uvec2 alias of the binding
// and unpackHalf2x16 / packHalf2x16, so fp16 storage needs no device feature. Arithmetic stays
// fp32. A binding whose values must keep fp32 (indices, coordinates, disparities, LU-KSS keys)
// is declared TENSOR_IN_F32 / TENSOR_OUT_F32: it has no such constant, and a tensor any
// kernel binds that way keeps fp32.
//
// Arithmetic: a kernel written with ARITH4 for its operands and sums (conv_gemm) computes in
// fp32, or in fp16 in an fp16-arithmetic twin, a shader that enables
// GL_EXT_shader_explicit_arithmetic_types_float16, defines TENSOR_ARITH_FP16 and includes the
// kernel's body (conv_gemm_f16.comp). The runtime plans a twin only where the device enables
// shaderFloat16 (CompileOptions::fp16Arithmetic).
#ifndef COGSTEREO_TENSOR_IO_GLSL
#define COGSTEREO_TENSOR_IO_GLSL

// TO_ARITH4 / FROM_ARITH4 convert a vec4 to the arithmetic type and back: no code in fp32.
#ifdef TENSOR_ARITH_FP16
#define ARITH4 f16vec4
#define TO_ARITH4(v) f16vec4(v)
#define FROM_ARITH4(v) vec4(v)
#else
#define ARITH4 vec4
#define TO_ARITH4(v) (v)
#define FROM_ARITH4(v) (v)
#endif

#define TENSOR_HALF_FLAG(binding_, name) layout(constant_id = 20 + binding_) const bool name##_HALF = false

#ifdef TENSOR_READS_STORAGE
#define TENSOR_IN_F32(binding_, name) layout(binding = binding_) readonly buffer name##Tensor { vec4 name[]; }
#define TENSOR_IN(binding_, name)                                                     \
  TENSOR_HALF_FLAG(binding_, name);                                                   \
  layout(binding = binding_) readonly buffer name##Tensor { vec4 name[]; };           \
  layout(binding = binding_) readonly buffer name##Tensor16 { uvec2 name##_16[]; }
#define TENSOR_LOAD_HALF(name, index) \
  vec4(unpackHalf2x16(name##_16[index].x), unpackHalf2x16(name##_16[index].y))
// name##_HALF exists only for TENSOR_IN bindings; LOAD4 of a TENSOR_IN_F32 one is LOAD4_F32.
#define LOAD4(name, index) (name##_HALF ? TENSOR_LOAD_HALF(name, index) : name[index])
#define LOAD4_F32(name, index) name[index]
#else
#define TENSOR_IN_F32(binding_, name) layout(binding = binding_) uniform samplerBuffer name
#define TENSOR_IN(binding_, name) \
  TENSOR_HALF_FLAG(binding_, name); \
  layout(binding = binding_) uniform samplerBuffer name
#define LOAD4(name, index) texelFetch(name, index)
#define LOAD4_F32(name, index) texelFetch(name, index)
#endif

#define TENSOR_OUT_F32(binding_, name) layout(binding = binding_) writeonly buffer name##Tensor { vec4 name[]; }
#define TENSOR_OUT(binding_, name)                                           \
  TENSOR_HALF_FLAG(binding_, name);                                          \
  layout(binding = binding_) writeonly buffer name##Tensor { vec4 name[]; }; \
  layout(binding = binding_) writeonly buffer name##Tensor16 { uvec2 name##_16[]; }
#define STORE4(name, index, value)                                                        \
  do {                                                                                    \
    const vec4 stored_ = (value);                                                         \
    if (name##_HALF)                                                                      \
      name##_16[index] = uvec2(packHalf2x16(stored_.xy), packHalf2x16(stored_.zw));       \
    else                                                                                  \
      name[index] = stored_;                                                              \
  } while (false)
#define STORE4_F32(name, index, value) name[index] = (value)

#endif
