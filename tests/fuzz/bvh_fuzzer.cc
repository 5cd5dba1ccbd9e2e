// libFuzzer target: the BVH parser.

#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/motion.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  orpose::sim::SourceUnits units;
  (void)orpose::sim::ParseBvh(text, "fuzz.bvh", units);
  units.up_axis = orpose::sim::UpAxis::kY;
  (void)orpose::sim::ParseBvh(text, "fuzz.bvh", units);
  return 0;
}
