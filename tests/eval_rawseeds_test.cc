// The evaluator on the real Rawseeds Bicocca 2009-02-25b data: the peer rows of the thesis's
// Table 6.1 reproduced on the thesis segment recorded in the Bicocca descriptor, and the
// figures of every published solution checked against results/baselines/rawseeds_peers.json.
#include <gtest/gtest.h>

#include "evaluation/eval_stage.h"
#include "pipeline/core/config.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

const char* kSession = "rawseeds/Bicocca_2009-02-25b";

Json Baseline() { return ReadJsonFile(std::string(VISMAP_SOURCE_DIR) + "/results/baselines/rawseeds_peers.json"); }

Json ThesisSegment() {
  const Json d = ReadJsonFile(std::string(VISMAP_SOURCE_DIR) + "/datasets/descriptors/bicocca_2009-02-25b.json");
  return d.at("segments").at("thesis_segment");
}

Json Evaluate(const std::string& root, const std::string& solution, const std::string& gt_file, bool segment) {
  EvalOptions o;
  o.est_format = "rawseeds";
  o.gt_format = "rawseeds";
  o.align = "se2";
  o.relations_path = root + "/Bicocca_2009-02-25b.relations";
  if (segment) {
    const Json s = ThesisSegment();
    o.t_start = s.at("t_start").get<double>();
    o.t_end = s.at("t_end").get<double>();
  }
  const std::string out = testing::ScratchDir("rawseeds_" + solution + (segment ? "_seg" : "_full"));
  return RunEval(root + "/solutions/" + solution + ".csv", root + "/" + gt_file, o, out + "/eval");
}

// Table 6.1 gives two decimals (±0.005 m of rounding), and the thesis never names its time
// window: the window recorded in the descriptor reproduces all four figures to within
// 0.013 m. 0.02 m is that worst measured deviation plus the rounding, rounded up.
TEST(EvalRawseeds, ThesisSegmentReproducesTable61PeerRows) {
  VISMAP_REAL_DATA(root, kSession);
  const Json thesis = Baseline().at("thesis_table_6_1");
  for (const char* solution : {"CI-GRAPH_Stereo", "H-SLAM_Trinocular"}) {
    const Json m = Evaluate(root, solution, "Bicocca_2009-02-25b-GT-extended.csv", true);
    EXPECT_NEAR(m["ate"]["mean"].get<double>(), thesis[solution]["mean"].get<double>(), 0.02) << solution;
    EXPECT_NEAR(m["ate"]["std"].get<double>(), thesis[solution]["std"].get<double>(), 0.02) << solution;
    // The thesis's segment is "approx. 190 m" with a ground-truth length of 186.17 m (Table 6.2).
    EXPECT_GT(m["length"]["gt"].get<double>(), 175.0);
    EXPECT_LT(m["length"]["gt"].get<double>(), 195.0);
  }
}

// Every solution, on the segment and on the external ground truth of the whole run, equals the
// committed baseline (a regression guard: 1 mm / 0.01 deg, the baseline's printed precision).
TEST(EvalRawseeds, AllSolutionsMatchTheBaseline) {
  VISMAP_REAL_DATA(root, kSession);
  const Json runs = Baseline().at("runs");
  for (const auto& [solution, by_gt] : runs.items()) {
    for (const auto& [tag, expected] : by_gt.items()) {
      const bool segment = tag == "thesis_segment";
      const Json m = Evaluate(root, solution,
                              segment ? "Bicocca_2009-02-25b-GT-extended.csv" : "Bicocca_2009-02-25b-GROUNDTRUTH.csv",
                              segment);
      const std::string what = solution + "/" + tag;
      EXPECT_EQ(m["matched"].get<int>(), expected["matched"].get<int>()) << what;
      EXPECT_NEAR(m["ate"]["mean"].get<double>(), expected["ate_mean"].get<double>(), 1e-3) << what;
      EXPECT_NEAR(m["ate"]["std"].get<double>(), expected["ate_std"].get<double>(), 1e-3) << what;
      EXPECT_NEAR(m["ate"]["rmse"].get<double>(), expected["ate_rmse"].get<double>(), 1e-3) << what;
      EXPECT_NEAR(m["length"]["gt"].get<double>(), expected["length_gt"].get<double>(), 1e-3) << what;
      EXPECT_NEAR(m["length"]["est"].get<double>(), expected["length_est"].get<double>(), 1e-3) << what;
      EXPECT_EQ(m["rpe"]["relations"]["pairs"].get<int>(), expected["rpe_pairs"].get<int>()) << what;
      EXPECT_NEAR(m["rpe"]["relations"]["trans_rms_m"].get<double>(), expected["rpe_trans_rms"].get<double>(), 1e-3) << what;
      EXPECT_NEAR(m["rpe"]["relations"]["rot_rms_deg"].get<double>(), expected["rpe_rot_rms_deg"].get<double>(), 1e-2) << what;
    }
  }
}

// The external ground truth (fixed cameras and lasers, independent of the robot) and Freiburg's
// laser SLAM agree to centimetres: a broken association or alignment would not.
TEST(EvalRawseeds, LaserSlamAgreesWithExternalGroundTruth) {
  VISMAP_REAL_DATA(root, kSession);
  const Json m = Evaluate(root, "GraphSLAM_Laser", "Bicocca_2009-02-25b-GROUNDTRUTH.csv", false);
  EXPECT_LT(m["ate"]["mean"].get<double>(), 0.10);
  EXPECT_EQ(m["length"]["stretches"].get<int>(), 2);  // the file's two intervals
  EXPECT_NEAR(m["length"]["ratio"].get<double>(), 1.0, 0.02);
}

}  // namespace
}  // namespace vismap
