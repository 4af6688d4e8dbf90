// The variant files name every parameter (SPEC.md): each key the code knows is present in
// both files, unknown or mistyped keys are errors that name the key, and the effective
// configuration round-trips.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/core/errors.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

// Paths of all leaves of a JSON object ("track.local_ba.window_keyframes").
void Leaves(const Json& j, const std::string& prefix, std::set<std::string>* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      Leaves(*it, key, out);
    } else {
      out->insert(key);
    }
  }
}

std::string VariantPath(const char* name) {
  return std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/" + name;
}

TEST(Variants, FilesNameEveryTrackAndFeaturesParameter) {
  for (const char* name : {"surf_ptam.json", "stereo_ptam.json"}) {
    const Variant v = LoadVariant(VariantPath(name));
    const Json file = ReadJsonFile(VariantPath(name));
    std::set<std::string> in_code, in_file;
    Leaves(v.TrackJson(), "track", &in_code);
    Leaves(file["track"], "track", &in_file);
    EXPECT_EQ(in_code, in_file) << name;
    std::set<std::string> corners_in_file;
    Leaves(file["features"], "features", &corners_in_file);
    EXPECT_GE(corners_in_file.size(), 6u) << name;
    // Round trip: the effective values read back equal.
    frontend::TrackerOptions again;
    again.FromJson(v.TrackJson(), "roundtrip");
    EXPECT_EQ(again.ToJson(), v.TrackJson());
  }
  EXPECT_EQ(LoadVariant(VariantPath("surf_ptam.json")).track.map_points.source, "surf");
  EXPECT_EQ(LoadVariant(VariantPath("stereo_ptam.json")).track.map_points.source, "corners");
}

// The fusion variants: the track object as SURF PTAM's, every fusion parameter named in the
// file, the two methods (synthetic points / odometry factors) one each.
TEST(Variants, FusionVariantsNameEveryFusionParameter) {
  const Variant base = LoadVariant(VariantPath("surf_ptam.json"));
  for (const char* name : {"surf_ptam_fusion.json", "surf_ptam_fusion_odometry.json"}) {
    const Variant v = LoadVariant(VariantPath(name));
    EXPECT_EQ(v.TrackJson(), base.TrackJson()) << name;
    const Json file = ReadJsonFile(VariantPath(name));
    std::set<std::string> in_code, in_file;
    Leaves(v.fusion.ToJson(), "fusion", &in_code);
    Leaves(file["fusion"], "fusion", &in_file);
    EXPECT_EQ(in_code, in_file) << name;
    EXPECT_TRUE(v.fusion.enabled) << name;
    fusion::FusionOptions again;
    again.FromJson(v.fusion.ToJson(), "roundtrip");
    EXPECT_EQ(again.ToJson(), v.fusion.ToJson());
  }
  const Variant points = LoadVariant(VariantPath("surf_ptam_fusion.json"));
  const Variant factors = LoadVariant(VariantPath("surf_ptam_fusion_odometry.json"));
  EXPECT_TRUE(points.fusion.synthetic_points.enabled && !points.fusion.odometry_factors);
  EXPECT_TRUE(!factors.fusion.synthetic_points.enabled && factors.fusion.odometry_factors);
  EXPECT_FALSE(base.fusion.enabled);  // no fusion object: vision only
}

// surf_ptam_upright is SURF PTAM with upright corner SURF and nothing else changed.
TEST(Variants, UprightVariantDiffersFromSurfPtamOnlyInTheOrientation) {
  const Variant base = LoadVariant(VariantPath("surf_ptam.json"));
  const Variant upright = LoadVariant(VariantPath("surf_ptam_upright.json"));
  EXPECT_EQ(upright.TrackJson(), base.TrackJson());
  EXPECT_FALSE(base.features.corner_surf_upright);
  EXPECT_TRUE(upright.features.corner_surf_upright);
  Json features = upright.FeaturesJson();
  features.erase("corner_surf_upright");
  EXPECT_EQ(features, base.FeaturesJson());
}

// surf_ptam_fast is SURF PTAM with the coarse pass only where the fine pass fails, its corners
// described by the tracker, and nothing else changed.
TEST(Variants, FastVariantDiffersFromSurfPtamOnlyInTheCoarsePolicy) {
  const Variant base = LoadVariant(VariantPath("surf_ptam.json"));
  const Variant fast = LoadVariant(VariantPath("surf_ptam_fast.json"));
  EXPECT_EQ(base.track.patches.coarse_when, "always");
  EXPECT_EQ(fast.track.patches.coarse_when, "fine_fails");
  Json track = fast.TrackJson();
  track["patch_tracking"]["coarse_when"] = "always";
  EXPECT_EQ(track, base.TrackJson());
  EXPECT_EQ(fast.features.corner_surf_scale, 0.0);
  EXPECT_TRUE(fast.features.right_camera_keyframes_only);
  EXPECT_TRUE(base.features.right_camera_keyframes_only);
  EXPECT_FALSE(base.features.corner_descriptors_stored);  // computed beside the tracker, not stored
  features::FeatureOptions options = fast.features;
  options.corner_surf_scale = base.features.corner_surf_scale;
  options.corner_descriptors_stored = false;
  EXPECT_EQ(options.ToJson(), base.FeaturesJson());
}

TEST(Variants, BadKeysAreNamed) {
  const std::string dir = testing::ScratchDir("frontend_variants");
  auto write = [&](const std::string& text) {
    std::ofstream(dir + "/v.json") << text;
    return dir + "/v.json";
  };
  try {
    LoadVariant(write(R"({"track": {"local_ba": {"window_keyframs": 10}}})"));
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("window_keyframs"), std::string::npos) << e.what();
  }
  try {
    LoadVariant(write(R"({"track": {"map_points": {"source": "sift"}}})"));
    FAIL() << "bad choice accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("source"), std::string::npos) << e.what();
  }
  try {
    LoadVariant(write(R"({"track": {"pose_refinement": {"max_iterations": 0}}})"));
    FAIL() << "invalid value accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations"), std::string::npos) << e.what();
  }
  try {
    LoadVariant(write(R"({"fusion": {"synthetic_points": {"max_pionts": 80}}})"));
    FAIL() << "unknown fusion key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_pionts"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadVariant(write(R"({"fusion": {"prediction": "magic"}})")), InputError);
  try {
    LoadVariant(write(R"({"track": {"patch_tracking": {"coarse_when": "sometimes"}}})"));
    FAIL() << "bad coarse_when accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coarse_when"), std::string::npos) << e.what();
  }
  try {  // the fine-first policy needs a coarse pass that is not the fine one
    LoadVariant(write(R"({"track": {"patch_tracking": {"coarse": "patch", "coarse_when": "fine_fails"}}})"));
    FAIL() << "fine_fails with coarse patch accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coarse_when"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadVariant(write(R"({"trak": {}})")), InputError);
  EXPECT_THROW(LoadVariant(write(R"({"track": [1, 2]})")), InputError);
}

}  // namespace
}  // namespace vismap
