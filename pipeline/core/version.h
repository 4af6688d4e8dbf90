#pragma once

namespace vismap {
// The tool version recorded in every manifest.
const char* ToolVersion();
}  // namespace vismap
