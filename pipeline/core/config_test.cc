#include "pipeline/core/config.h"

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"

namespace vismap {
namespace {

struct Options {
  double threshold = 100.0;
  int octaves = 4;
  std::string mode = "a";
  void Read(const Json& j) {
    JsonFields f(j, "variant.json");
    f.Read("threshold", &threshold);
    f.Read("octaves", &octaves);
    f.ReadChoice("mode", {"a", "b"}, &mode);
    f.Finish();
  }
};

TEST(Config, DefaultsStayWhenKeysAreAbsent) {
  Options o;
  o.Read(Json::parse(R"({"octaves": 3})"));
  EXPECT_EQ(o.octaves, 3);
  EXPECT_EQ(o.threshold, 100.0);
}

TEST(Config, UnknownKeyIsAnErrorNamingIt) {
  Options o;
  try {
    o.Read(Json::parse(R"({"octaves": 3, "treshold": 5})"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'treshold'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("variant.json"), std::string::npos);
  }
}

TEST(Config, WrongTypeIsAnError) {
  Options o;
  EXPECT_THROW(o.Read(Json::parse(R"({"octaves": 3.5})")), InputError);
  EXPECT_THROW(o.Read(Json::parse(R"({"threshold": "high"})")), InputError);
  EXPECT_THROW(o.Read(Json::parse(R"({"mode": "c"})")), InputError);
}

TEST(Config, NestedKeysAreNamedWithTheirPath) {
  JsonFields f(Json::parse(R"({"ba": {"window": 10, "x": 1}})"), "v.json");
  JsonFields ba = f.Object("ba");
  int window = 0;
  ba.Read("window", &window);
  EXPECT_EQ(window, 10);
  try {
    ba.Finish();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'ba.x'"), std::string::npos) << e.what();
  }
}

TEST(Config, MergeOverrides) {
  const Json merged = MergeJson(Json::parse(R"({"a": {"b": 1, "c": 2}, "d": 3})"), Json::parse(R"({"a": {"c": 5}})"));
  EXPECT_EQ(merged["a"]["b"], 1);
  EXPECT_EQ(merged["a"]["c"], 5);
  EXPECT_EQ(merged["d"], 3);
}

}  // namespace
}  // namespace vismap
