#include "pipeline/core/errors.h"

namespace vismap {

std::string FormatInputError(const std::string& file, int line, const std::string& what) {
  std::ostringstream out;
  out << file;
  if (line > 0) out << ":" << line;
  out << ": " << what;
  return out.str();
}

void ThrowCheckFailure(const char* file, int line, const char* condition,
                       const std::string& message) {
  std::ostringstream out;
  out << file << ":" << line << ": check failed: " << condition;
  if (!message.empty()) out << " (" << message << ")";
  throw std::logic_error(out.str());
}

}  // namespace vismap
