#ifndef ORPOSE_EXPERIMENTS_CODE_VERSION_H_
#define ORPOSE_EXPERIMENTS_CODE_VERSION_H_

#include <string>

namespace orpose {

// The GNU build ID of the running executable (hex), which the linker derives from the
// program's code: two builds of different code differ. "unknown" when the program has none.
// Shards record it so that `orpose merge` refuses shards of different builds.
std::string CodeVersion();

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_CODE_VERSION_H_
