// Shared pieces of the libFuzzer harnesses (tests/fuzz/*_fuzz.cc, docs/fuzzing.md).
//
// Every harness is one LLVMFuzzerTestOneInput that hands the input to one parser of vismap.
// The parsers read files, so the input is first written to a private scratch folder. A
// parser may reject an input with vismap::InputError (the expected rejection); any other
// exception escaping it is a finding: RunParser prints it and aborts, which libFuzzer (and
// the corpus replay of `make test`, replay_main.cc) reports as a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <typeinfo>
#include <utility>

#include "pipeline/core/errors.h"

namespace vismap::fuzz {

// A folder of this process's own (under $TMPDIR, removed at exit), created on first use.
const std::string& ScratchDir();

// Writes `bytes` to ScratchDir()/name (sub-folders created) and returns the path.
std::string WriteScratchFile(const std::string& name, const std::string& bytes);
// Removes ScratchDir()/name (file or folder) if it exists.
void RemoveScratch(const std::string& name);

// The input as a string.
inline std::string AsString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// The input split at its first NUL byte: (before, after); after is empty without a NUL.
std::pair<std::string, std::string> SplitAtNul(const std::string& input);

// Wraps `payload` in a valid binary artifact container (pipeline/core/artifact.h: magic,
// version, size, payload, FNV-1a checksum), so that a harness reaches the payload parser
// instead of stopping at the checksum.
std::string WrapInContainer(const std::string& magic, uint32_t version, const std::string& payload);
// The container harnesses' input: one that starts with `magic` is the whole file, any other
// the payload, wrapped as above.
std::string WholeFileOrWrapped(const std::string& input, const std::string& magic, uint32_t version);

// Tiny datasets on disk for the descriptor and dataset-file harnesses, made once per process
// under ScratchDir() (which is also VISMAP_DATA for them):
//  - "rawseeds/": SVS_L/ and SVS_R/, each with two 8x6 grey PNGs (SVS_x_1.000000.png,
//    SVS_x_1.100000.png), nothing else; kRawseedsDescriptor opens it (prefix "P").
//  - "kitti/": image_0/ and image_1/ with 000000.png and 000001.png (8x6) and calib.txt
//    (kKittiCalib); kKittiDescriptor opens it.
void MakeTinyDatasets();
extern const char kRawseedsDescriptor[];
extern const char kKittiDescriptor[];
extern const char kKittiCalib[];

[[noreturn]] void ReportEscape(const char* type, const char* what);

// True when VISMAP_FUZZ_VERBOSE is set: RunParser then prints each rejection (to check that
// a seed reaches as far as it is meant to).
bool Verbose();

// How many inputs RunParser has rejected in this process: the corpus replay checks that a seed
// named valid* is accepted, so a format change that leaves the seeds behind (rejected at the
// version, the parser behind it never reached) fails `make test`.
int& RejectionCount();

// Runs `parse()`: InputError is swallowed (the expected rejection), anything else aborts.
template <typename Parse>
void RunParser(Parse&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    ++RejectionCount();
    if (Verbose()) std::fprintf(stderr, "fuzz: rejected: %s\n", e.what());
    return;
  } catch (const std::exception& e) {
    ReportEscape(typeid(e).name(), e.what());
  } catch (...) {
    ReportEscape("(not a std::exception)", "");
  }
}

}  // namespace vismap::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
