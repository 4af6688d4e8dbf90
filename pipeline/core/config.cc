#include "pipeline/core/config.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "pipeline/core/errors.h"

namespace vismap {

JsonFields::JsonFields(const Json& object, std::string source, std::string prefix)
    : object_(object), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (object_.is_null()) object_ = Json::object();
  if (!object_.is_object())
    throw InputError(source_ + ": " + (prefix_.empty() ? std::string("configuration") : "key '" + prefix_ + "'") +
                     " must be a JSON object");
}

std::string JsonFields::Path(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

void JsonFields::Fail(const std::string& key, const std::string& what) const {
  throw InputError(source_ + ": key '" + Path(key) + "': " + what);
}

bool JsonFields::Has(const char* key) const { return object_.contains(key); }

bool JsonFields::IsNull(const char* key) {
  const Json* j = Find(key);
  return j && j->is_null();
}

const Json* JsonFields::Find(const char* key) {
  used_.insert(key);
  auto it = object_.find(key);
  if (it == object_.end()) return nullptr;
  return &*it;
}

void JsonFields::Read(const char* key, double* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_number()) Fail(key, "expected a number, got " + std::string(j->type_name()));
    *value = j->get<double>();
    if (!std::isfinite(*value)) Fail(key, "must be finite");
  }
}

void JsonFields::Read(const char* key, int* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_number_integer()) Fail(key, "expected an integer, got " + j->dump());
    *value = j->get<int>();
  }
}

void JsonFields::Read(const char* key, int64_t* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_number_integer()) Fail(key, "expected an integer, got " + j->dump());
    *value = j->get<int64_t>();
  }
}

void JsonFields::Read(const char* key, uint64_t* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_number_unsigned()) Fail(key, "expected a non-negative integer, got " + j->dump());
    *value = j->get<uint64_t>();
  }
}

void JsonFields::Read(const char* key, bool* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_boolean()) Fail(key, "expected true or false, got " + j->dump());
    *value = j->get<bool>();
  }
}

void JsonFields::Read(const char* key, std::string* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_string()) Fail(key, "expected a string, got " + j->dump());
    *value = j->get<std::string>();
  }
}

void JsonFields::Read(const char* key, std::vector<double>* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_array()) Fail(key, "expected an array of numbers");
    value->clear();
    for (const Json& e : *j) {
      if (!e.is_number()) Fail(key, "expected an array of numbers, found " + e.dump());
      value->push_back(e.get<double>());
    }
  }
}

void JsonFields::Read(const char* key, std::vector<int>* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_array()) Fail(key, "expected an array of integers");
    value->clear();
    for (const Json& e : *j) {
      if (!e.is_number_integer()) Fail(key, "expected an array of integers, found " + e.dump());
      value->push_back(e.get<int>());
    }
  }
}

void JsonFields::Read(const char* key, std::vector<std::string>* value) {
  if (const Json* j = Find(key)) {
    if (!j->is_array()) Fail(key, "expected an array of strings");
    value->clear();
    for (const Json& e : *j) {
      if (!e.is_string()) Fail(key, "expected an array of strings, found " + e.dump());
      value->push_back(e.get<std::string>());
    }
  }
}

void JsonFields::ReadChoice(const char* key, const std::vector<std::string>& allowed,
                            std::string* value) {
  std::string v = *value;
  Read(key, &v);
  for (const auto& a : allowed) {
    if (a == v) {
      *value = v;
      return;
    }
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  Fail(key, "'" + v + "' is not one of: " + list);
}

JsonFields JsonFields::Object(const char* key) {
  const Json* j = Find(key);
  if (j && !j->is_object()) Fail(key, "expected an object, got " + std::string(j->type_name()));
  return JsonFields(j ? *j : Json::object(), source_, Path(key));
}

void JsonFields::Finish() const {
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    if (!used_.count(it.key())) Fail(it.key(), "unknown key");
  }
}

Json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, "cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  try {
    return Json::parse(buffer.str());
  } catch (const Json::parse_error& e) {
    // nlohmann reports the byte offset; give the line too.
    const std::string text = buffer.str();
    const size_t offset = std::min<size_t>(e.byte, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
    ThrowInputError(path, line, "invalid JSON");
  } catch (const Json::out_of_range& e) {  // a number beyond double's range, 1e999 (docs/fuzzing.md)
    ThrowInputError(path, 0, std::string("invalid JSON: ") + e.what());
  }
}

Json MergeJson(Json base, const Json& overrides) {
  if (!base.is_object() || !overrides.is_object()) return overrides;
  for (auto it = overrides.begin(); it != overrides.end(); ++it) {
    if (base.contains(it.key()) && base[it.key()].is_object() && it.value().is_object())
      base[it.key()] = MergeJson(base[it.key()], it.value());
    else
      base[it.key()] = it.value();
  }
  return base;
}

}  // namespace vismap
