// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/render/library_version.h"

#include <embree3/rtcore.h>

namespace serpentine {
std::string render_library_version() {
  // The version of the library actually loaded, asked of a device.
  RTCDevice device = rtcNewDevice("threads=1");
  std::string v = "Embree (unavailable)";
  if (device) {
    const long n = long(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION));
    v = "Embree " + std::to_string(n / 10000) + "." + std::to_string((n / 100) % 100) + "." +
        std::to_string(n % 100);
    rtcReleaseDevice(device);
  }
  return v;
}
}  // namespace serpentine
