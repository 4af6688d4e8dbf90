// What a command may write over (the "--out never destroys what is there" rule, issue 11).
//
//   OutputRequest out{args.out, "eval", args.overwrite, {args.est, args.gt}};
//   CheckOutputFolder(out);            // eval and synth: the folder is replaced on success
//   ClaimOutputFolder(out);            // run, features, track: check, create, mark, clean
//
// Every folder vismap creates as a command's --out holds a marker file `.vismap-owner`
// ({"kind": "run" | "eval" | "dataset"}). A command writes into:
//   - a path that does not exist, or an empty folder (one holding only empty files counts:
//     a shell's `> OUT/run.log` creates one before vismap starts);
//   - a folder whose marker (or, for folders written before markers existed, whose manifest)
//     says it is of the command's kind;
// and refuses with one line (InputError "PATH: ...") a regular file, a non-empty folder of
// another kind or of nobody, and a folder that holds one of the command's own inputs — unless
// the user passed --overwrite.
//
// Interrupted runs (kill -9) leave `NAME.tmp.<pid>` files and `NAME.partial.<pid>` /
// `NAME.old.<pid>` folders. RemoveStaleTemporaries() deletes those of processes that are no
// longer running; ClaimOutputFolder and StagingDir call it, so a resume starts clean and never
// promotes a temporary file.
#pragma once

#include <string>
#include <vector>

namespace vismap {

inline constexpr const char* kOwnerMarker = ".vismap-owner";

struct OutputRequest {
  std::string path;                 // the --out argument
  std::string kind;                 // what the command writes: "run", "eval", "dataset"
  bool overwrite = false;           // --overwrite: replace whatever is there
  std::vector<std::string> inputs;  // files the command reads (must not lie inside `path`)
};

// Throws InputError naming `path` when the command must not write there.
void CheckOutputFolder(const OutputRequest& request);
// CheckOutputFolder, then creates the folder (replacing a file only under --overwrite),
// writes the marker and removes stale temporaries inside it.
void ClaimOutputFolder(const OutputRequest& request);
// For a single output file (detect, feature-eval): refuses a folder and one of the inputs.
void CheckOutputFile(const std::string& path, const std::vector<std::string>& inputs);

void WriteOwnerMarker(const std::string& dir, const std::string& kind);
// The kind the folder's marker names; for unmarked folders written by an older vismap, the
// kind its manifests show; "" when neither.
std::string OwnerKind(const std::string& dir);

// True when `name` ends in ".tmp.<pid>", ".partial.<pid>" or ".old.<pid>"; sets *pid.
bool IsTemporaryName(const std::string& name, long* pid);
// Removes, under `dir` (recursively), the temporaries of processes no longer running and,
// when `own_pid_is_stale` (a command starting, before it wrote anything), those named with
// this process's pid (a previous process's that had the same pid). Returns how many.
int RemoveStaleTemporaries(const std::string& dir, bool own_pid_is_stale = true);
// Removes `path`'s stale siblings `path.partial.<pid>`, `path.old.<pid>`, `path.tmp.<pid>`
// of processes no longer running (StagingDir and AtomicWriteFile call it).
void RemoveStaleSiblings(const std::string& path);

}  // namespace vismap
