// JSON configuration with defaults in code. Each Options struct reads itself through a
// JsonFields, which type-checks every key it is asked for and, at Finish(), rejects the keys
// nobody asked for, naming them. Errors are InputError "<source>: key 'a.b': ...".
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vismap {

using Json = nlohmann::json;

class JsonFields {
 public:
  // `source` names the file (or "--config") for messages; `prefix` the key path so far.
  JsonFields(const Json& object, std::string source, std::string prefix = "");

  void Read(const char* key, double* value);
  void Read(const char* key, int* value);
  void Read(const char* key, int64_t* value);
  void Read(const char* key, uint64_t* value);
  void Read(const char* key, bool* value);
  void Read(const char* key, std::string* value);
  void Read(const char* key, std::vector<double>* value);
  void Read(const char* key, std::vector<int>* value);
  void Read(const char* key, std::vector<std::string>* value);
  // A string that must be one of `allowed`.
  void ReadChoice(const char* key, const std::vector<std::string>& allowed, std::string* value);
  // Nested object: returns a JsonFields for it (an empty object when absent).
  JsonFields Object(const char* key);
  bool Has(const char* key) const;
  // True when the key is present and null (it is then counted as read).
  bool IsNull(const char* key);
  // Throws InputError naming the first key that was never read.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  const std::string& source() const { return source_; }

 private:
  const Json* Find(const char* key);
  std::string Path(const std::string& key) const;

  Json object_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> used_;
};

// Parses a JSON file; InputError naming the file (and the parser's position) when it is not.
Json ReadJsonFile(const std::string& path);
// Merges `overrides` into `base` recursively (objects merge, everything else replaces).
Json MergeJson(Json base, const Json& overrides);

}  // namespace vismap
