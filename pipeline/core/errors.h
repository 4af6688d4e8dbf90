// Two tiers of errors (STYLE.md, rule 4):
//  - InputError: bad input from a user (a file, a key, a value). The CLI prints its message
//    as one line and exits non-zero. The message names the file and, where known, the line
//    or key.
//  - VISMAP_CHECK: an invariant of the code itself; throws std::logic_error with file:line.
// The library never calls exit().
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace vismap {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "FILE:LINE: what" or "FILE: what" when line <= 0.
std::string FormatInputError(const std::string& file, int line, const std::string& what);

[[noreturn]] inline void ThrowInputError(const std::string& file, int line,
                                         const std::string& what) {
  throw InputError(FormatInputError(file, line, what));
}

[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);

}  // namespace vismap

#define VISMAP_CHECK(condition, message)                                              \
  do {                                                                                \
    if (!(condition)) {                                                               \
      std::ostringstream vismap_check_stream_;                                        \
      vismap_check_stream_ << message;                                                \
      ::vismap::ThrowCheckFailure(__FILE__, __LINE__, #condition,                     \
                                  vismap_check_stream_.str());                        \
    }                                                                                 \
  } while (false)
