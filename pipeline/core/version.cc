#include "pipeline/core/version.h"

#ifndef VISMAP_VERSION
#define VISMAP_VERSION "0.0.0"
#endif

namespace vismap {
const char* ToolVersion() { return VISMAP_VERSION; }
}  // namespace vismap
