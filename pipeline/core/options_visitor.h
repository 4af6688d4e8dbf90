// One description of an Options struct's fields serves reading and writing, so the two cannot
// drift: a `Visit(V& v, Options& o)` template lists the fields once, calling
//   v("key", &o.field);  v.Choice("key", {"a", "b"}, &o.choice);  v.Object("key", [&](auto& m) {...});
// and is run with an OptionsReader (from a JsonFields, unknown keys rejected by Finish) or an
// OptionsWriter (into a Json object).
#pragma once

#include <string>
#include <vector>

#include "pipeline/core/config.h"

namespace vismap {

struct OptionsReader {
  JsonFields* fields;
  template <typename T>
  void operator()(const char* key, T* value) {
    fields->Read(key, value);
  }
  void Choice(const char* key, const std::vector<std::string>& allowed, std::string* value) {
    fields->ReadChoice(key, allowed, value);
  }
  template <typename Fn>
  void Object(const char* key, Fn fn) {
    JsonFields sub = fields->Object(key);
    OptionsReader r{&sub};
    fn(r);
    sub.Finish();
  }
};

struct OptionsWriter {
  Json* json;
  template <typename T>
  void operator()(const char* key, T* value) {
    (*json)[key] = *value;
  }
  void Choice(const char* key, const std::vector<std::string>&, std::string* value) { (*json)[key] = *value; }
  template <typename Fn>
  void Object(const char* key, Fn fn) {
    Json sub = Json::object();
    OptionsWriter w{&sub};
    fn(w);
    (*json)[key] = sub;
  }
};

}  // namespace vismap
