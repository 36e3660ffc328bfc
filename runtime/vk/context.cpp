// Instance and device creation, device choice, the validation-layer hook.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "vk/allocator.hpp"
#include "vk/check.hpp"
#include "vk/context_impl.hpp"
#include "vk/device_choice.hpp"
#include "vk/device_info.hpp"
#include "vk/device_wait.hpp"
#include "vk/logical_device.hpp"
#include "vk/memory_limit.hpp"
#include "vk/pipeline.hpp"
#include "vk/pipeline_cache.hpp"

namespace cogstereo {

const char* deviceTypeName(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return "discrete GPU";
    case DeviceType::IntegratedGpu:
      return "integrated GPU";
    case DeviceType::VirtualGpu:
      return "virtual GPU";
    case DeviceType::Cpu:
      return "CPU";
    default:
      return "other";
  }
}

std::string vulkanVersionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool envFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

bool hasInstanceLayer(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  return std::any_of(layers.begin(), layers.end(), [&](const auto& l) { return std::strcmp(l.layerName, name) == 0; });
}

// layer: nullptr for the extensions of the loader and drivers, else those a layer provides.
bool hasInstanceExtension(const char* name, const char* layer = nullptr) {
  uint32_t count = 0;
  vkEnumerateInstanceExtensionProperties(layer, &count, nullptr);
  std::vector<VkExtensionProperties> exts(count);
  vkEnumerateInstanceExtensionProperties(layer, &count, exts.data());
  return std::any_of(exts.begin(), exts.end(), [&](const auto& e) { return std::strcmp(e.extensionName, name) == 0; });
}

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* impl = static_cast<Context::Impl*>(user);
  std::string text = std::string(severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error: " : "warning: ") +
                     (data->pMessage ? data->pMessage : "");
  std::fprintf(stderr, "[vulkan validation] %s\n", text.c_str());
  std::lock_guard lock(impl->messagesMutex);
  impl->messages.push_back(std::move(text));
  return VK_FALSE;
}

VkInstance createInstance(bool validation, bool synchronization, Context::Impl* impl,
                          VkDebugUtilsMessengerEXT* messenger) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "cogstereo";
  app.pEngineName = "CogStereo-VK";
  // The newest core version used where the device has it (1.2: timeline semaphores, float16
  // features); devices of 1.1 are still accepted, as any loader since 1.1 allows.
  app.apiVersion = VK_API_VERSION_1_2;

  std::vector<const char*> layers, extensions;
  VkInstanceCreateFlags flags = 0;
  // MoltenVK and other layered drivers only enumerate with the portability extension.
  if (hasInstanceExtension(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  if (validation) {
    if (!hasInstanceLayer(kValidationLayer))
      throw Error(ErrorKind::Unsupported, std::string("validation was requested but the layer ") + kValidationLayer +
                                              " is not installed (Debian package vulkan-validationlayers)");
    if (!hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME))
      throw Error(ErrorKind::Unsupported, "validation was requested but VK_EXT_debug_utils is missing");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  if (synchronization) {
    if (!hasInstanceExtension(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME, kValidationLayer))
      throw Error(ErrorKind::Unsupported, std::string("synchronization validation was requested but the layer ") +
                                              kValidationLayer + " does not offer VK_EXT_validation_features");
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  }

  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.flags = flags;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();

  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = onValidationMessage;
  mci.pUserData = impl;
  if (validation) ci.pNext = &mci;  // also catches messages from vkCreateInstance itself
  const VkValidationFeatureEnableEXT syncFeature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &syncFeature;
  if (synchronization) {
    features.pNext = ci.pNext;
    ci.pNext = &features;
  }

  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw Error(ErrorKind::Unsupported,
                "no Vulkan 1.1 driver found (install mesa-vulkan-drivers for the lavapipe CPU driver)");
  vk::check(r, "vkCreateInstance");
  if (validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    vk::check(create(instance, &mci, nullptr, messenger), "vkCreateDebugUtilsMessengerEXT");
  }
  return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  return devices;
}

}  // namespace

std::vector<DeviceInfo> listDevices() {
  VkDebugUtilsMessengerEXT none = VK_NULL_HANDLE;
  VkInstance instance = createInstance(false, false, nullptr, &none);
  std::vector<DeviceInfo> out;
  try {
    auto devices = physicalDevices(instance);
    for (uint32_t i = 0; i < devices.size(); ++i) out.push_back(vk::readDeviceInfo(devices[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

Context::Impl::~Impl() {
  if (device) vkDeviceWaitIdle(device);
  pipelines.reset();
  if (pipelineCache) pipelineCache->save();
  pipelineCache.reset();
  allocator.reset();
  if (device) vkDestroyDevice(device, nullptr);
  if (messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance, messenger, nullptr);
  }
  if (instance) vkDestroyInstance(instance, nullptr);
}

void Context::Impl::submitAndWait(VkCommandBuffer cmd, const std::string& what) {
  checkUsable();
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFence(device, &fci, nullptr, &fence));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VkResult r;
  {
    std::lock_guard lock(queueMutex);
    r = vkQueueSubmit(queue, 1, &si, fence);
  }
  if (r != VK_SUCCESS) {
    vkDestroyFence(device, fence, nullptr);
    vk::check(r, "vkQueueSubmit");
  }
  r = waitForFence(fence);
  settleIfLost();
  vkDestroyFence(device, fence, nullptr);
  checkWait(r, what);
}

Context::Context(const ContextOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.gpuTimeoutNs = vk::gpuTimeoutNs(options.gpuTimeoutSeconds);
  s.simulatedFault = vk::simulatedFaultFromEnvironment();
  const char* validationEnv = std::getenv("COGSTEREO_VALIDATION");
  const bool synchronization =
      options.synchronizationValidation || (validationEnv && std::strcmp(validationEnv, "sync") == 0);
  s.validation = options.validation || synchronization || envFlag("COGSTEREO_VALIDATION");
  s.instance = createInstance(s.validation, synchronization, &s, &s.messenger);

  auto devices = physicalDevices(s.instance);
  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(vk::readDeviceInfo(devices[i], i));
  std::string request = options.device;
  if (request.empty()) {
    const char* env = std::getenv("COGSTEREO_DEVICE");
    if (env) request = env;
  }
  const size_t chosen = vk::chooseDevice(infos, request);
  s.physical = devices[chosen];
  s.info = infos[chosen];

  // A device asked for by name or index is refused here, with the same reason.
  if (const std::string why = s.info.unmetRequirement(); !why.empty())
    throw Error(ErrorKind::Unsupported, "device '" + s.info.name + "' " + why);
  s.queueFamily = static_cast<uint32_t>(vk::computeQueueFamily(s.physical));

  s.device = vk::createLogicalDevice(s.physical, s.info, s.queueFamily);
  vkGetDeviceQueue(s.device, s.queueFamily, 0, &s.queue);

  const uint64_t memoryLimit = vk::effectiveMemoryLimit(options.deviceMemoryLimit);
  if (memoryLimit) s.info.deviceLocalBytes = std::min(s.info.deviceLocalBytes, memoryLimit);
  s.allocator = std::make_unique<vk::Allocator>(s.physical, s.device, s.info, memoryLimit);
  s.pipelineCache = std::make_unique<vk::PersistentPipelineCache>(s.device, s.info, options.pipelineCacheDir);
  s.pipelines = std::make_unique<vk::PipelineRegistry>(s.device, s.pipelineCache->handle());
}

Context::~Context() = default;

const DeviceInfo& Context::device() const { return impl_->info; }
bool Context::validationEnabled() const { return impl_->validation; }

std::vector<std::string> Context::validationMessages() const {
  std::lock_guard lock(impl_->messagesMutex);
  return impl_->messages;
}

void Context::savePipelineCache() { impl_->pipelineCache->save(); }

}  // namespace cogstereo
