// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// A synthetic OpenNI2 device driver for the capture tests: OpenNI2 loads it from a private driver
// folder (see tests/capture/openni2/CMakeLists.txt) and serves, through its own stream and frame
// machinery, depth (and colour) frames whose content the tests know (synthetic_device.hpp). A
// producer thread per started stream pushes frames at the device's rate into frames OpenNI2 owns;
// nothing is allocated per frame.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include <Driver/OniDriverAPI.h>

#include "synthetic_device.hpp"
#include "surfgrasp/sim/scenes.hpp"

namespace {

namespace syn = surfgrasp::test::synthetic;
using oni::driver::DeviceBase;
using oni::driver::DriverBase;
using oni::driver::StreamBase;

template <class T>
OniStatus put(void* data, int* size, const T& value) {
  if (*size != static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
  std::memcpy(data, &value, sizeof(T));
  return ONI_STATUS_OK;
}

// The depth images of the scene source: a few noise draws of one simulated table top, in mm.
std::vector<std::vector<std::uint16_t>> render_scene(const syn::DeviceSpec& spec) {
  surfgrasp::sim::TableSceneParams params;
  params.camera.width = spec.width;
  params.camera.height = spec.height;
  const double s = double(spec.width) / 640.0;
  params.camera.fx = params.camera.fy = 525.0 * s;
  params.camera.cx = 319.5 * s + 0.5 * (s - 1.0);
  params.camera.cy = 239.5 * s + 0.5 * (s - 1.0);
  std::vector<std::vector<std::uint16_t>> frames;
  surfgrasp::sim::TableScene scene;
  if (surfgrasp::sim::make_table_scene(spec.seed, params, scene) != surfgrasp::Status::ok) return frames;
  for (std::uint64_t draw = 0; draw < 3; ++draw) {
    const surfgrasp::sim::DepthFrame f =
        draw == 0 ? scene.frame
                  : surfgrasp::sim::render_depth(scene.shapes, params.camera, scene.T_world_camera, params.noise,
                                                 spec.seed * 1000 + draw);
    std::vector<std::uint16_t> mm(static_cast<std::size_t>(f.width * f.height), 0);
    for (std::size_t i = 0; i < mm.size(); ++i) {
      const double z = f.points(2, static_cast<Eigen::Index>(i));
      if (std::isfinite(z) && z > 0.0 && z < 65.0) mm[i] = static_cast<std::uint16_t>(std::lround(1000.0 * z));
    }
    frames.push_back(std::move(mm));
  }
  return frames;
}

class SyntheticStream : public StreamBase {
 public:
  SyntheticStream(const syn::DeviceSpec& spec, OniSensorType type,
                  const std::vector<std::vector<std::uint16_t>>* scene)
      : spec_(spec), type_(type), scene_(scene) {
    mode_.pixelFormat = type == ONI_SENSOR_DEPTH ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
    mode_.resolutionX = spec.width;
    mode_.resolutionY = spec.height;
    mode_.fps = spec.fps;
  }
  ~SyntheticStream() override { stop(); }

  OniStatus start() override {
    if (running_) return ONI_STATUS_OK;
    running_ = true;
    producer_ = std::thread([this] { produce(); });
    return ONI_STATUS_OK;
  }
  void stop() override {
    running_ = false;
    if (producer_.joinable()) producer_.join();
  }

  int getRequiredFrameSize() override { return stride() * mode_.resolutionY; }

  OniBool isPropertySupported(int id) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
      case ONI_STREAM_PROPERTY_MIRRORING:
      case ONI_STREAM_PROPERTY_CROPPING:
      case ONI_STREAM_PROPERTY_STRIDE:
        return TRUE;
      case ONI_STREAM_PROPERTY_MAX_VALUE:
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        return type_ == ONI_SENSOR_DEPTH;
      default:
        return FALSE;
    }
  }

  OniStatus getProperty(int id, void* data, int* size) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
        return put(data, size, mode_);
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
        return put(data, size, spec_.report_fov ? float(syn::kinect_hfov(spec_.width)) : 0.0f);
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
        return put(data, size, spec_.report_fov ? float(syn::kinect_vfov(spec_.width, spec_.height)) : 0.0f);
      case ONI_STREAM_PROPERTY_MIRRORING:
        return put(data, size, OniBool(FALSE));
      case ONI_STREAM_PROPERTY_CROPPING: {
        OniCropping c{};
        return put(data, size, c);
      }
      case ONI_STREAM_PROPERTY_STRIDE:
        return put(data, size, stride());
      case ONI_STREAM_PROPERTY_MAX_VALUE:
        return put(data, size, int(mode_.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM ? 65535 : 10000));
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        return put(data, size, int(0));
      default:
        return ONI_STATUS_NOT_SUPPORTED;
    }
  }

  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_STREAM_PROPERTY_MIRRORING) {
      if (size != static_cast<int>(sizeof(OniBool))) return ONI_STATUS_BAD_PARAMETER;
      OniBool on;
      std::memcpy(&on, data, sizeof on);
      return on ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    }
    if (id != ONI_STREAM_PROPERTY_VIDEO_MODE) return ONI_STATUS_NOT_SUPPORTED;
    if (size != static_cast<int>(sizeof(OniVideoMode)) || running_) return ONI_STATUS_BAD_PARAMETER;
    OniVideoMode m;
    std::memcpy(&m, data, sizeof m);
    const bool depth_format = m.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_1_MM || m.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM;
    const bool format_ok = type_ == ONI_SENSOR_DEPTH ? depth_format : m.pixelFormat == ONI_PIXEL_FORMAT_RGB888;
    if (!format_ok || m.resolutionX != spec_.width || m.resolutionY != spec_.height || m.fps != spec_.fps)
      return ONI_STATUS_NOT_SUPPORTED;
    mode_ = m;
    return ONI_STATUS_OK;
  }

 private:
  int bytes_per_pixel() const { return type_ == ONI_SENSOR_DEPTH ? 2 : 3; }
  int stride() const { return mode_.resolutionX * bytes_per_pixel() + spec_.pad; }

  void fill(OniFrame& f, long k) const {
    const int w = mode_.resolutionX, h = mode_.resolutionY;
    auto* bytes = static_cast<std::uint8_t*>(f.data);
    std::memset(bytes, 0xAB, static_cast<std::size_t>(stride()) * static_cast<std::size_t>(h));  // the padding shows
    for (int v = 0; v < h; ++v) {
      std::uint8_t* row = bytes + static_cast<std::size_t>(v) * static_cast<std::size_t>(stride());
      if (type_ == ONI_SENSOR_DEPTH) {
        const int scale = mode_.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM ? 10 : 1;
        for (int u = 0; u < w; ++u) {
          const int mm = spec_.source == "scene"
                             ? (*scene_)[static_cast<std::size_t>(k) % scene_->size()][static_cast<std::size_t>(u + v * w)]
                             : syn::pattern_depth_mm(u, v, k);
          const auto d = static_cast<std::uint16_t>(std::min(65535, mm * scale));
          std::memcpy(row + 2 * u, &d, 2);
        }
      } else {
        for (int u = 0; u < w; ++u) syn::pattern_rgb(u, v, k, row + 3 * u);
      }
    }
  }

  void produce() {
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::nanoseconds(1000000000ll / spec_.fps);
    auto next = clock::now();
    for (long k = 1; running_; ++k) {
      if (spec_.frames > 0 && k > spec_.frames) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      next += period;
      std::this_thread::sleep_until(next);
      if (!running_) break;
      OniFrame* f = getServices().acquireFrame();
      if (f == nullptr) continue;
      fill(*f, k);
      f->sensorType = type_;
      f->timestamp = syn::timestamp_us(k, spec_.fps);
      f->frameIndex = static_cast<int>(k);
      f->videoMode = mode_;
      f->width = mode_.resolutionX - (spec_.lie ? 1 : 0);
      f->height = mode_.resolutionY;
      f->croppingEnabled = FALSE;
      f->cropOriginX = f->cropOriginY = 0;
      f->stride = stride();
      raiseNewFrame(f);
      getServices().releaseFrame(f);
    }
  }

  syn::DeviceSpec spec_;
  OniSensorType type_;
  const std::vector<std::vector<std::uint16_t>>* scene_;
  OniVideoMode mode_{};
  std::atomic<bool> running_{false};
  std::thread producer_;
};

class SyntheticDevice : public DeviceBase {
 public:
  explicit SyntheticDevice(const syn::DeviceSpec& spec) : spec_(spec) {
    if (spec.source == "scene") scene_ = render_scene(spec);
    for (const int format : {int(ONI_PIXEL_FORMAT_DEPTH_1_MM), int(ONI_PIXEL_FORMAT_DEPTH_100_UM)})
      depth_modes_.push_back(OniVideoMode{OniPixelFormat(format), spec.width, spec.height, spec.fps});
    color_modes_.push_back(OniVideoMode{ONI_PIXEL_FORMAT_RGB888, spec.width, spec.height, spec.fps});
    if (spec.depth) sensors_.push_back(OniSensorInfo{ONI_SENSOR_DEPTH, int(depth_modes_.size()), depth_modes_.data()});
    if (spec.color) sensors_.push_back(OniSensorInfo{ONI_SENSOR_COLOR, int(color_modes_.size()), color_modes_.data()});
  }
  bool ok() const { return spec_.source != "scene" || !scene_.empty(); }

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_.data();
    *count = static_cast<int>(sensors_.size());
    return ONI_STATUS_OK;
  }
  StreamBase* createStream(OniSensorType type) override {
    if ((type == ONI_SENSOR_DEPTH && spec_.depth) || (type == ONI_SENSOR_COLOR && spec_.color))
      return new SyntheticStream(spec_, type, &scene_);
    return nullptr;
  }
  void destroyStream(StreamBase* s) override { delete s; }

 private:
  syn::DeviceSpec spec_;
  std::vector<std::vector<std::uint16_t>> scene_;
  std::vector<OniVideoMode> depth_modes_, color_modes_;
  std::vector<OniSensorInfo> sensors_;
};

class SyntheticDriver : public DriverBase {
 public:
  explicit SyntheticDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected, oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback changed, void* cookie) override {
    const OniStatus s = DriverBase::initialize(connected, disconnected, changed, cookie);
    if (s == ONI_STATUS_OK) announce("surfgrasp-synthetic://pattern");
    return s;
  }
  OniStatus tryDevice(const char* uri) override {
    syn::DeviceSpec spec;
    if (!syn::parse_uri(uri, spec)) return ONI_STATUS_ERROR;
    announce(uri);
    return ONI_STATUS_OK;
  }
  DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    syn::DeviceSpec spec;
    if (!syn::parse_uri(uri, spec)) return nullptr;
    auto* d = new SyntheticDevice(spec);
    if (!d->ok()) {
      delete d;
      return nullptr;
    }
    return d;
  }
  void deviceClose(DeviceBase* d) override { delete d; }
  void shutdown() override {}
  // Depth-colour frame sync: the streams are produced in step anyway; a token stands for the group
  // (OpenNI2 2.2 leaks its own bookkeeping when a driver refuses).
  void* enableFrameSync(StreamBase** /*streams*/, int count) override { return count > 0 ? new int(count) : nullptr; }
  void disableFrameSync(void* group) override { delete static_cast<int*>(group); }

 private:
  void announce(const char* uri) {
    OniDeviceInfo info{};
    std::strncpy(info.uri, uri, ONI_MAX_STR - 1);
    std::strncpy(info.vendor, "surfgrasp", ONI_MAX_STR - 1);
    std::strncpy(info.name, "synthetic depth camera", ONI_MAX_STR - 1);
    deviceConnected(&info);
  }
};

}  // namespace

// ONI_EXPORT_DRIVER's body uses XnLib's allocation macros, which libopenni2-dev does not ship.
#define XN_NEW(type, arg) new type(arg)
#define XN_DELETE(p) delete (p)
ONI_EXPORT_DRIVER(SyntheticDriver)
