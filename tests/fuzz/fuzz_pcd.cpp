// Fuzz target "pcd": checkPcdBytes over any bytes; an input it accepts is
// then written to a file and loaded with loadFrame (PCL's reader), which must
// not crash, read out of bounds or fail with anything but semloc::Error.
#include <pcl/console/print.h>

#include <string_view>

#include "fuzz_common.hpp"
#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "semloc/pcd_check.hpp"

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const std::string file = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // PCL's warnings: noise here
    return semloc::fuzz::scratchFile("cloud.pcd");
  }();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    semloc::checkPcdBytes(bytes, "fuzz.pcd");
  } catch (const semloc::Error&) {
    return 0;  // rejected: fine
  }
  semloc::fuzz::writeFile(file, data, size);
  try {
    semloc::FrameCloud f = semloc::loadFrame(file);
    // what checkPcd accepted PCL must have read in full
    const semloc::PcdInfo info = semloc::checkPcdBytes(bytes, "fuzz.pcd");
    if (f.cloud->size() != info.points) __builtin_trap();
  } catch (const semloc::Error&) {
  }
  return 0;
}
