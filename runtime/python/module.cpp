// The Python module `cogstereo`: the runners (runner.hpp) with numpy arrays in and out.
//   import cogstereo
//   stereo = cogstereo.Stereo("cogstereo-demo.safetensors")
//   out = stereo.run(left_rgb, right_rgb)  # H x W x 3 uint8 each
//   out["disparity"], out["uncertainty"]   # H x W float32 (uncertainty: CogStereo only)
// Bad arguments raise ValueError, the device and the weights RuntimeError, an unreadable image
// OSError, each with the runtime's message. The GIL is released while the device works.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "cogstereo/context.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/runner.hpp"

namespace py = pybind11;
using namespace cogstereo;

namespace {

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// An H x W x 3 uint8 RGB array as the runtime's Image8; a ValueError naming the argument otherwise.
Image8 imageOf(const py::handle& object, const char* name) {
  if (!py::isinstance<py::array>(object))
    throw py::value_error(std::string(name) + " must be a numpy array (H x W x 3 uint8 RGB), got " +
                          std::string(py::str(py::type::of(object).attr("__name__"))));
  const auto a = py::reinterpret_borrow<py::array>(object);
  if (!a.dtype().is(py::dtype::of<uint8_t>()))
    throw py::value_error(std::string(name) + " must have dtype uint8 (8-bit RGB), got " +
                          std::string(py::str(a.dtype())));
  if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) == 0 || a.shape(1) == 0)
    throw py::value_error(std::string(name) + " must be H x W x 3 (RGB), got shape " + shapeText(a));
  const auto rows = py::array_t<uint8_t, py::array::c_style>::ensure(a);  // a copy only when strided
  const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1));
  return image8FromRgb(rows.data(), h, w, static_cast<size_t>(w) * 3);
}

py::array_t<float> arrayOf(const HostTensor& map) {
  py::array_t<float> out({map.shape.h, map.shape.w});
  std::memcpy(out.mutable_data(), map.data.data(), map.data.size() * sizeof(float));
  return out;
}

Precision precisionOf(const std::string& name) {
  if (name == "fp32") return Precision::FP32;
  if (name == "fp16") return Precision::FP16;
  throw py::value_error("precision must be 'fp32' or 'fp16', got '" + name + "'");
}

RunnerOptions runnerOptions(const std::optional<std::string>& device, const std::string& precision,
                            const std::optional<bool>& fp16Arithmetic, int64_t dav2InputSize) {
  RunnerOptions options;
  if (device) options.context.device = *device;
  options.precision = precisionOf(precision);
  if (fp16Arithmetic && options.precision != Precision::FP16)
    throw py::value_error("fp16_arithmetic applies to precision='fp16', got precision='" + precision + "'");
  options.fp16Arithmetic = fp16Arithmetic;
  options.dav2InputSize = dav2InputSize;
  return options;
}

// A runner made from a weights file: its options are the caller's values (ValueError, checked
// first), anything after is the device or the weights (RuntimeError).
template <class Runner>
std::unique_ptr<Runner> openRunner(const std::string& weights, const RunnerOptions& options) {
  checkRunnerOptions(options);
  py::gil_scoped_release release;
  try {
    return std::make_unique<Runner>(weights, options);
  } catch (const Error& e) {
    throw std::runtime_error(e.what());
  }
}

py::dict deviceDict(const DeviceInfo& d) {
  py::dict out;
  out["index"] = d.index;
  out["name"] = d.name;
  out["type"] = deviceTypeName(d.type);
  out["driver"] = d.driverName;
  out["vulkan"] = vulkanVersionString(d.apiVersion);
  const std::string unmet = d.unmetRequirement();
  out["usable"] = unmet.empty();
  out["unmet_requirement"] = unmet;
  return out;
}

}  // namespace

PYBIND11_MODULE(cogstereo, m) {
  m.doc() = "CogStereo-VK: stereo disparity and monocular depth networks on any Vulkan device.";
  m.attr("__version__") = COGSTEREO_VERSION;

  // Error(InvalidArgument) is the caller's value: ValueError; Io: OSError; OutOfMemory:
  // MemoryError; the rest: RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::InvalidArgument)
        PyErr_SetString(PyExc_ValueError, e.what());
      else if (e.kind() == ErrorKind::Io)
        PyErr_SetString(PyExc_OSError, e.what());
      else if (e.kind() == ErrorKind::OutOfMemory)
        PyErr_SetString(PyExc_MemoryError, e.what());
      else
        PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def(
      "devices",
      [] {
        py::list out;
        for (const DeviceInfo& d : listDevices()) out.append(deviceDict(d));
        return out;
      },
      "The Vulkan devices the loader sees, as dicts: index, name, type, driver, vulkan, usable, "
      "unmet_requirement. device= takes an index or a part of a name.");

  m.def(
      "read_image",
      [](const std::string& path) {
        const Image8 image = readImage8(path);
        const std::vector<unsigned char> rgb = rgbBytes(image);
        py::array_t<uint8_t> out({image.height, image.width, 3});
        std::memcpy(out.mutable_data(), rgb.data(), rgb.size());
        return out;
      },
      py::arg("path"),
      "An image file (PNG, JPEG, BMP, PGM/PPM, PFM) as H x W x 3 uint8 RGB, decoded as the "
      "cogstereo command decodes it.");

  py::class_<StereoRunner>(
      m, "Stereo",
      "IGEV-Stereo, RAFT-Stereo or CogStereo, whichever the weights file holds, compiled once per image "
      "size (the last two sizes are kept).")
      .def(py::init([](const std::string& weights, const std::optional<std::string>& device,
                       const std::optional<int>& iters, const std::string& precision, int64_t dav2InputSize,
                       const std::optional<bool>& fp16Arithmetic) {
             RunnerOptions options = runnerOptions(device, precision, fp16Arithmetic, dav2InputSize);
             if (iters) options.iterations = *iters;
             return openRunner<StereoRunner>(weights, options);
           }),
           py::arg("weights"), py::arg("device") = py::none(), py::arg("iters") = py::none(),
           py::arg("precision") = "fp32", py::arg("dav2_input_size") = 518, py::arg("fp16_arithmetic") = py::none())
      .def(
          "run",
          [](StereoRunner& runner, const py::handle& left, const py::handle& right) {
            const Image8 l = imageOf(left, "left"), r = imageOf(right, "right");
            StereoResult result;
            {
              py::gil_scoped_release release;
              result = runner.run(l, r);
            }
            py::dict out;
            out["disparity"] = arrayOf(result.disparity);
            if (result.uncertainty) out["uncertainty"] = arrayOf(*result.uncertainty);
            return out;
          },
          py::arg("left"), py::arg("right"),
          "Disparity of the left image of a rectified pair (H x W x 3 uint8 RGB each, one size): a dict "
          "with 'disparity' (H x W float32, pixels) and, for CogStereo, 'uncertainty' (log variance).")
      .def_property_readonly("family", &StereoRunner::family)
      .def_property_readonly("name", &StereoRunner::name)
      .def_property_readonly("has_uncertainty", &StereoRunner::hasUncertainty)
      .def_property_readonly("iterations", &StereoRunner::iterations)
      .def_property_readonly("device", [](const StereoRunner& r) { return r.device().name; });

  py::class_<MonoRunner>(m, "Mono",
                         "Depth-Anything-V2 ViT-S/B/L: relative inverse depth, compiled once per image size.")
      .def(py::init([](const std::string& weights, const std::optional<std::string>& device, int64_t inputSize,
                       const std::string& precision, const std::optional<bool>& fp16Arithmetic) {
             return openRunner<MonoRunner>(weights, runnerOptions(device, precision, fp16Arithmetic, inputSize));
           }),
           py::arg("weights"), py::arg("device") = py::none(), py::arg("input_size") = 518,
           py::arg("precision") = "fp32", py::arg("fp16_arithmetic") = py::none())
      .def(
          "run",
          [](MonoRunner& runner, const py::handle& image) {
            const Image8 i = imageOf(image, "image");
            HostTensor depth;
            {
              py::gil_scoped_release release;
              depth = runner.run(i);
            }
            return arrayOf(depth);
          },
          py::arg("image"), "Relative inverse depth (larger = nearer), H x W float32, of an H x W x 3 uint8 RGB image.")
      .def_property_readonly("name", &MonoRunner::name)
      .def_property_readonly("device", [](const MonoRunner& r) { return r.device().name; });
}
