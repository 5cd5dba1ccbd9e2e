// libFuzzer target: the joint-position table parser.

#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/motion.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)orpose::sim::ParsePositionTable(text, "fuzz.txt", orpose::sim::SourceUnits());
  return 0;
}
