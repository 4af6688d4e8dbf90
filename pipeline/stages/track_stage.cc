#include "pipeline/stages/track_stage.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/core/hash.h"
#include "pipeline/core/log.h"
#include "pipeline/core/parallel_slices.h"
#include "pipeline/core/version.h"
#include "pipeline/frontend/tracker.h"
#include "pipeline/fusion/fusion_run.h"
#include "pipeline/loop/tracker_loop_closer.h"
#include "pipeline/loop/tracker_relocalizer.h"
#include "pipeline/stages/features_check.h"
#include "pipeline/stages/features_feed.h"
#include "pipeline/stages/features_prefetch.h"
#include "pipeline/stages/features_stage.h"
#include "pipeline/stages/input_hash.h"
#include "pipeline/stages/keyframe_inputs_ahead.h"
#include "pipeline/stages/loops_stage.h"
#include "pipeline/stages/track_outputs.h"

namespace vismap {

namespace {

constexpr int kKeyframesVersion = 2;  // 2: keyframes.bin holds poses only (map.bin the features)

frontend::StereoRig RigOf(const StereoCalibration& calibration) {
  frontend::StereoRig rig;
  rig.left = calibration.left;
  rig.right = calibration.right;
  rig.right_from_left = calibration.right_from_left;
  return rig;
}

bool OnlineLoops(const Variant& variant) { return variant.loops.enabled && variant.loops.online.enabled; }

// The loop options that shape the track (not the ground-truth thresholds; the vocabulary file
// by its content hash). It is also the online loop_candidates/'s config, so that an offline
// `vismap loops` (LoopCandidatesConfig, without "online") never mistakes it for its own.
Json OnlineLoopsConfig(const loop::LoopClosingOptions& options) {
  Json j = LoopCandidatesConfig(options);
  j.erase("ground_truth");
  j["online"] = options.online.ToJson();
  return j;
}

// The configuration that determines the stage's output (what the manifest hashes).
Json EffectiveConfig(const TrackStageInputs& in) {
  Json j;
  j["variant"] = in.variant.name;
  j["features"] = in.variant.FeaturesJson();
  j["track"] = in.variant.TrackJson();
  if (in.variant.fusion.enabled) j["fusion"] = in.variant.fusion.ToJson();  // absent: hashes as before
  if (in.variant.relocalization.enabled)
    j["relocalization"] = in.variant.relocalization.ToJson();  // likewise
  if (OnlineLoops(in.variant)) j["loops_online"] = OnlineLoopsConfig(in.variant.loops);  // likewise
  j["segment"] = in.segment;
  j["max_frames"] = in.max_frames;
  return j;
}

struct StageTotals {
  double load_images = 0, corners = 0, predict = 0, associate = 0, refine = 0, map_building = 0, local_ba = 0;
};

// RUN/loop_candidates/ from the online queries, in the files of the loops stage (loops_stage.h),
// over the finished map just written to local_ba/.
void WriteOnlineLoopCandidates(const TrackStageInputs& in, const loop::TrackerLoopCloser& closer,
                               const frontend::Map& map, const StereoDataset* dataset,
                               const std::string& local_ba_dir) {
  const loop::LoopClosingOptions& options = in.variant.loops;
  Manifest wanted;
  wanted.stage = "loop_candidates";
  wanted.format_version = kLoopCandidatesVersion;
  wanted.config_hash = HashHex(OnlineLoopsConfig(options).dump());
  wanted.input_hashes["map"] = HashFileHex(local_ba_dir + "/map.bin");
  if (options.vocabulary_source == "file") wanted.input_hashes["vocabulary"] = HashFileHex(options.vocabulary_file);
  stages::AddLoopTruthHash(dataset, &wanted);
  const loop::TrackerLoopCloserSummary& s = closer.summary();
  LoopCandidatesRecord record;
  record.results = &closer.results();
  record.loops = &closer.accepted_loops();
  const loop::VocabularyTree* tree = closer.tree();
  record.saved_tree = options.vocabulary_source == "file" ? nullptr : tree;
  record.vocabulary_source = closer.vocabulary_source();
  record.vocabulary_hash = tree ? tree->Hash() : "";
  record.vocabulary_words = tree ? tree->num_words() : 0;
  record.timings_s = {{"vocabulary", s.training_s},
                      {"detect", s.detect_s},
                      {"per_keyframe_mean", s.detect_s / std::max(1, s.queried)},
                      {"correction", s.correction_s},
                      {"revisit_queries", s.revisit_s},
                      {"per_revisit_query_mean", s.revisit_s / std::max(1, s.revisit_queries)}};
  record.elapsed_s = s.training_s + s.detect_s + s.correction_s + s.revisit_s;
  record.extra["source"] = "online, in the track stage (loops.online)";
  record.extra["unqueried_keyframes"] = s.unqueried;
  record.extra["revisit_queries"] = s.revisit_queries;
  record.extra["revisit_loops"] = s.revisit_loops;
  Json ground_truth;
  const std::map<std::string, int64_t> counts =
      WriteLoopCandidates(in.run_dir + "/loop_candidates", map, dataset, options, wanted, record, &ground_truth);
  LogInfo("loops (online): " + std::to_string(s.queried) + " keyframes queried, " +
          std::to_string(s.revisit_queries) + " revisit queries (" + std::to_string(s.revisit_loops) +
          " made a keyframe), " +
          std::to_string(counts.at("accepted_loops")) + " loops closed" +
          (counts.count("false_accepted") ? ", " + std::to_string(counts.at("false_accepted")) + " false" : ""));
}

}  // namespace

TrackStageResult RunTrackStage(const TrackStageInputs& in) {
  const Stopwatch total;
  TrackStageResult out;
  out.keyframes_dir = in.run_dir + "/keyframes";
  out.local_ba_dir = in.run_dir + "/local_ba";
  if (in.max_frames < 0) ThrowInputError("--max-frames", 0, "must be >= 1");
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(in.dataset_descriptor, in.segment);
  const std::vector<StereoFrameInfo>& frames = dataset->frames();
  const int n = in.max_frames > 0 ? std::min<int>(in.max_frames, static_cast<int>(frames.size()))
                                  : static_cast<int>(frames.size());
  if (n == 0) ThrowInputError(in.dataset_descriptor, 0, "the dataset selection has no frames");
  const Json config = EffectiveConfig(in);
  Manifest wanted_kf;
  wanted_kf.stage = "keyframes";
  wanted_kf.format_version = kKeyframesVersion;
  wanted_kf.config_hash = HashHex(config.dump());
  wanted_kf.input_hashes["dataset_descriptor"] = HashFileHex(in.dataset_descriptor);
  wanted_kf.input_hashes["images"] = stages::DatasetFramesHash(*dataset, n);
  if (in.variant.fusion.enabled && !dataset->odometry().empty()) {
    // The fused poses depend on the odometry's content: its samples are part of the key.
    const std::vector<OdometrySample>& odometry = dataset->odometry();
    wanted_kf.input_hashes["odometry"] = HashHex(std::string(reinterpret_cast<const char*>(odometry.data()),
                                                             odometry.size() * sizeof(OdometrySample)));
  }
  const loop::TrackRelocalizationOptions& relocalization = in.variant.relocalization;
  if (relocalization.enabled && relocalization.vocabulary_source == "file")
    wanted_kf.input_hashes["relocalization_vocabulary"] = HashFileHex(relocalization.vocabulary_file);
  const loop::LoopClosingOptions& loops = in.variant.loops;
  if (OnlineLoops(in.variant) && loops.vocabulary_source == "file")
    wanted_kf.input_hashes["loops_vocabulary"] = HashFileHex(loops.vocabulary_file);
  const std::string features_dir = in.run_dir + "/features";
  // A feed (`vismap run`) brings the frames of the features stage running beside this one,
  // made with the variant's options by construction: its manifest-to-be is the input.
  const bool have_features = in.features_feed || std::filesystem::exists(features_dir + "/manifest.json");
  if (in.features_feed) {
    wanted_kf.input_hashes["features"] = in.features_manifest_hash;
  } else if (have_features) {
    const Manifest features = stages::CheckFeaturesFor(features_dir, in, *dataset, n);
    wanted_kf.input_hashes["features"] = stages::ManifestContentHash(features);
  }
  Manifest wanted_ba = wanted_kf;
  wanted_ba.stage = "local_ba";
  wanted_ba.format_version = kLocalBaFormatVersion;
  if (!in.force && ManifestMatches(out.keyframes_dir, wanted_kf) &&
      ManifestMatches(out.local_ba_dir, wanted_ba)) {
    out.skipped = true;
    out.counts = ReadManifest(out.local_ba_dir, "local_ba", kLocalBaFormatVersion).ToJson()["counts"];
    LogInfo("track: up to date, skipped (" + out.local_ba_dir + ")");
    return out;
  }

  if (std::filesystem::exists(out.local_ba_dir + "/manifest.json")) {
    LogWarning(in.force ? "track: --force, recomputing " + out.local_ba_dir
                        : "track: " + out.local_ba_dir +
                              " was made with another configuration or input; recomputing");
  }
  frontend::Tracker tracker(RigOf(dataset->calibration()), in.variant.track);
  const int tracker_threads = ThreadsOrAllCores(in.threads);
  const fusion::FusionRun fusion_run =
      fusion::PrepareFusion(in.variant.fusion, *dataset, n, in.dataset_descriptor);
  if (fusion_run.hook) tracker.SetHook(fusion_run.hook.get());
  std::unique_ptr<loop::TrackerRelocalizer> relocalizer;
  if (relocalization.enabled) {
    relocalizer = std::make_unique<loop::TrackerRelocalizer>(relocalization);
    tracker.SetRelocalizationHook(relocalizer.get());
  }
  std::unique_ptr<loop::TrackerLoopCloser> loop_closer;
  if (OnlineLoops(in.variant)) {
    loop_closer = std::make_unique<loop::TrackerLoopCloser>(loops);
    loop_closer->set_threads(tracker_threads);
    tracker.SetLoopClosingHook(loop_closer.get(), loops.online.map_reuse);
  }
  LogInfo("track: " + fusion_run.mode);
  StageTotals totals;
  // The right corners the features stage skips with right_camera "keyframes": the same
  // detector and patch filter, without what the tracker makes itself (descriptors) or never
  // reads (blobs, patches).
  features::FeatureOptions right_corner_options = in.variant.features;
  right_corner_options.surf_keypoints = false;
  right_corner_options.patches = false;
  right_corner_options.corner_surf_scale = 0.0;
  // On cached features, with more than one thread: the next frames' features read and left
  // images decoded beside the tracker (features_prefetch.h); the same bytes.
  std::unique_ptr<stages::FeaturesPrefetch> prefetch;
  if (!in.features_feed && have_features && tracker_threads > 1)
    prefetch = std::make_unique<stages::FeaturesPrefetch>(*dataset, features_dir, n, in.variant.features);
  stages::FeaturesFeed* const feed = in.features_feed ? in.features_feed
                                     : prefetch       ? &prefetch->feed()
                                                      : nullptr;
  // With right_camera "keyframes" the features stage skips the right image: a keyframe loads it
  // and detects its corners (frame.h).
  const bool right_at_keyframes = in.variant.features.right_camera_keyframes_only && have_features;
  const auto set_right_loader = [images = dataset.get()](int i, frontend::StereoFrame* frame) {
    frame->load_right_image = [images, i] {
      cv::Mat right;
      images->LoadImage(i, 1, &right);
      return right;
    };
  };
  const auto set_right_detector = [&right_corner_options](frontend::StereoFrame* frame) {
    frame->detect_right_corners = [&right_corner_options](const cv::Mat& right) {
      return features::ComputeCameraFeatures(right, right_corner_options, true).corners;
    };
  };
  // How descriptors the frame lacks are made, and where its features' are kept.
  const auto set_describing = [&](frontend::StereoFrame* frame) {
    if (have_features) frame->corner_surf_scale = in.variant.features.corner_surf_scale;
    frame->corner_surf_upright = in.variant.features.corner_surf_upright;
    frame->threads = tracker_threads;
  };
  // Frame i as the tracker takes it: from the feed, from features/frames/ or detected here.
  auto make_frame = [&](int i) {
    Stopwatch watch;
    frontend::StereoFrame frame;
    frame.index = frames[i].index;
    frame.timestamp = frames[i].timestamp;
    features::FrameFeatures f;
    if (feed) {
      stages::FeedFrame item = feed->Take(i);  // decoded by the features stage or the prefetch
      frame.image[0] = item.image[0];
      frame.image[1] = item.image[1];  // empty with right_camera "keyframes"
      f = std::move(item.features);
    } else if (have_features) {
      // The right image only when a keyframe needs it: half the PNG decoding (issue 12).
      dataset->LoadImage(i, 0, &frame.image[0]);
      totals.load_images += watch.Seconds();
      watch.Restart();
      f = stages::ReadFeaturesFrame(features_dir, i);
    } else {
      dataset->LoadFrame(i, &frame.image[0], &frame.image[1]);
      totals.load_images += watch.Seconds();
      watch.Restart();
    }
    if (frame.image[1].empty()) set_right_loader(i, &frame);
    if (right_at_keyframes) set_right_detector(&frame);
    if (have_features) {
      frame.corners[0] = std::move(f.left.corners);
      frame.corners[1] = std::move(f.right.corners);
      frame.corner_descriptors[0] = f.left.corner_descriptors;
      frame.corner_descriptors[1] = f.right.corner_descriptors;
    } else {
      for (int side = 0; side < 2; ++side) {
        frame.corners[side] = features::DetectCorners(frame.image[side], in.variant.features.corners);
      }
    }
    set_describing(&frame);
    totals.corners += watch.Seconds();
    return frame;
  };
  // Frame i's right image as a keyframe reads it, before the frame itself (whose left image and
  // corners come from the features stage in order), for making it ahead.
  auto make_right_loaders = [&](int i) {
    frontend::StereoFrame frame;
    frame.index = frames[i].index;
    frame.timestamp = frames[i].timestamp;
    set_right_loader(i, &frame);
    set_right_detector(&frame);
    set_describing(&frame);
    return frame;
  };
  // A frame's keyframe inputs are made beside the tracker, while it works on the frames before,
  // where the frame is likely to be a keyframe (keyframe_inputs_ahead.h). In a run of keyframes
  // (the last two frames; every frame on the KITTI slice) the next frame is made and prepared
  // whole, and takes them before it is tracked, since its coarse pass reads the descriptors too.
  // Elsewhere the right image's part is made for the first of the next kForecastFrames that the
  // motion model puts at the keyframe distance (bicocca, icg), and only a keyframe waits for it,
  // so a wrong guess costs the tracker nothing. (Waiting at every frame prepared after a keyframe
  // made bicocca's 1,500 frames take 10.6-10.9 s against 9.1-9.6.) The same bytes either way.
  // Bicocca's first 1,500 frames: map building 13.0 ms a keyframe at 2, 11.3 at 4, 10.2 at 8.
  constexpr int kForecastFrames = 4;
  stages::KeyframeInputsAhead ahead(in.variant.track.map_points.described(),
                                    in.variant.track.map_points.surf_scale);
  std::optional<frontend::StereoFrame> next;  // frame i, made in a run of keyframes
  int keyframe_run = 0;                       // the last frames that were keyframes, in a row
  Progress progress("track", n);
  for (int i = 0; i < n; ++i) {
    const bool made_in_run = next.has_value();
    frontend::StereoFrame frame = made_in_run ? std::move(*next) : make_frame(i);
    next.reset();
    if (ahead.Attach(i, &frame) && made_in_run) stages::TakeKeyframeInputs(&frame);
    if (tracker_threads > 1 && i + 1 < n && !ahead.busy()) {
      if (keyframe_run >= 2) {
        next = make_frame(i + 1);
        ahead.Start(i + 1, *next);
      } else if (right_at_keyframes && ahead.running_index() <= i) {  // none made ahead still to come
        // The first of the next frames where a keyframe becomes due (not already at the one before).
        bool due_before = tracker.KeyframeDueAt(frames[i].timestamp);
        for (int j = i + 1; j <= std::min(i + kForecastFrames, n - 1); ++j) {
          const bool due = tracker.KeyframeDueAt(frames[j].timestamp);
          if (due && !due_before) {
            ahead.Start(j, make_right_loaders(j));
            break;
          }
          due_before = due;
        }
      }
    }
    const frontend::FrameResult& r = tracker.ProcessFrame(frame);
    keyframe_run = r.keyframe ? keyframe_run + 1 : 0;
    totals.predict += r.time.predict;
    totals.associate += r.time.associate;
    totals.refine += r.time.refine;
    totals.map_building += r.time.map_building;
    totals.local_ba += r.time.local_ba;
    if (r.status == frontend::FrameStatus::kLost || r.status == frontend::FrameStatus::kSkipped ||
        r.status == frontend::FrameStatus::kReinitialized ||
        r.status == frontend::FrameStatus::kRelocalized) {
      LogVerbose("track: frame " + std::to_string(r.index) + " " + frontend::FrameStatusName(r.status) +
                 (r.note.empty() ? "" : ": " + r.note));
    }
    progress.Tick();
  }
  totals.local_ba += tracker.FinishPendingWork();
  if (ahead.started())
    LogVerbose("track: keyframe inputs made ahead for " + std::to_string(ahead.started()) +
               " frames, taken by " + std::to_string(ahead.taken()));
  if (prefetch) prefetch->Finish();
  progress.Done();

  // Counts and frame lists shared by both manifests.
  std::map<std::string, int64_t> counts;
  Json lost = Json::array(), skipped = Json::array(), reinit = Json::array(), relocalized = Json::array();
  for (const frontend::FrameResult& r : tracker.results()) {
    ++counts["frames"];
    counts["tracked"] +=
        r.status == frontend::FrameStatus::kTracked || r.status == frontend::FrameStatus::kInitialized;
    if (r.status == frontend::FrameStatus::kLost) lost.push_back(r.index);
    if (r.status == frontend::FrameStatus::kSkipped) skipped.push_back(r.index);
    if (r.status == frontend::FrameStatus::kReinitialized) reinit.push_back(r.index);
    if (r.status == frontend::FrameStatus::kRelocalized) relocalized.push_back(r.index);
  }
  counts["lost_frames"] = static_cast<int64_t>(lost.size());
  if (in.variant.track.patches.coarse_when == "fine_fails") {
    // Frames tracked by the fine pass alone (the coarse pass skipped): only with that option,
    // so the manifests of the other variants keep their bytes.
    int64_t fine_only = 0;
    for (const frontend::FrameResult& r : tracker.results()) fine_only += r.coarse_skipped;
    counts["fine_only_frames"] = fine_only;
  }
  counts["skipped_frames"] = static_cast<int64_t>(skipped.size());
  counts["reinitializations"] = static_cast<int64_t>(reinit.size());
  if (relocalizer) {
    counts["relocalizations"] = static_cast<int64_t>(relocalized.size());
    counts["relocalization_attempts"] = relocalizer->summary().attempts;
  }
  if (fusion_run.hook) {
    const fusion::FusionSummary& f = fusion_run.hook->summary();
    counts["frames_on_odometry"] = f.frames_on_odometry;
    counts["weak_keyframes"] = f.weak_keyframes;
    counts["synthetic_points"] = f.synthetic_points;
    counts["odometry_factors"] = f.odometry_factors;
  }
  if (loop_closer) {
    counts["loops_closed"] = tracker.loops_closed();
    counts["map_reuse_frames"] = tracker.map_reuse_frames();
    counts["revisit_keyframes"] = tracker.revisit_keyframes();
  }
  counts["keyframes"] = static_cast<int64_t>(tracker.map().keyframes().size());
  counts["map_points"] = static_cast<int64_t>(tracker.map().points().size());
  counts["observations"] = tracker.map().num_observations();
  counts["local_ba_runs"] = static_cast<int64_t>(tracker.local_ba_summaries().size());
  std::map<std::string, double> timings = {
      {"load_images", totals.load_images}, {"corners", totals.corners}, {"predict", totals.predict},
      {"associate", totals.associate},     {"refine", totals.refine},   {"map_building", totals.map_building},
      {"local_ba", totals.local_ba}};
  Json extra;
  extra["lost_frames"] = lost;
  extra["skipped_frames"] = skipped;
  extra["reinitialized_frames"] = reinit;
  if (relocalizer) {
    const loop::TrackerRelocalizerSummary& rs = relocalizer->summary();
    extra["relocalized_frames"] = relocalized;
    extra["relocalization"] = {{"vocabulary", relocalizer->vocabulary_source()},
                               {"attempts", rs.attempts},
                               {"localized_by_tree", rs.localized},
                               {"trainings", rs.trainings},
                               {"trained_on_keyframes", rs.trained_on},
                               {"database_keyframes", rs.database_keyframes}};
    timings["relocalization_training"] = rs.training_s;
  }
  if (loop_closer) {
    const loop::TrackerLoopCloserSummary& ls = loop_closer->summary();
    extra["loops_online"] = {{"vocabulary", loop_closer->vocabulary_source()},
                             {"queried_keyframes", ls.queried},
                             {"unqueried_keyframes", ls.unqueried},
                             {"accepted_loops", ls.accepted},
                             {"trainings", ls.trainings},
                             {"trained_on_keyframes", ls.trained_on},
                             {"max_correction_m", ls.max_correction_m},
                             {"revisit_queries", ls.revisit_queries},
                             {"revisit_loops", ls.revisit_loops}};
    timings["loops_training"] = ls.training_s;
    timings["loops_detect"] = ls.detect_s;
    timings["loops_correction"] = ls.correction_s;
    timings["loops_revisit_queries"] = ls.revisit_s;
  }
  extra["config"] = config;
  extra["dataset"] = {{"descriptor", in.dataset_descriptor},
                      {"name", dataset->name()},
                      {"ground_truth", dataset->ground_truth_path()},
                      {"ground_truth_format", dataset->ground_truth_format()}};
  extra["fusion"] = fusion::FusionReport(fusion_run);
  extra["features_source"] = have_features ? features_dir : "corners detected in the track stage";

  {
    StagingDir staging(out.keyframes_dir);
    AtomicWriteFile(staging.File("trajectory_frames.tum"),
                    TumOfFrames(tracker, PoseVersion::kAsTracked, false));
    AtomicWriteFile(staging.File("trajectory_keyframes.tum"),
                    TumOfFrames(tracker, PoseVersion::kAsTracked, true));
    AtomicWriteFile(staging.File("frames.csv"), FramesCsv(tracker.results()));
    WriteKeyframesBinary(staging.File("keyframes.bin"), tracker);
    Manifest m = wanted_kf;
    m.counts = counts;
    m.timings_s = timings;
    m.tool_version = ToolVersion();
    m.extra = extra;
    WriteManifest(staging.path(), m);
    staging.Commit();
  }
  {
    StagingDir staging(out.local_ba_dir);
    AtomicWriteFile(staging.File("trajectory_frames.tum"),
                    TumOfFrames(tracker, PoseVersion::kAnchored, false));
    AtomicWriteFile(staging.File("trajectory_keyframes.tum"),
                    TumOfFrames(tracker, PoseVersion::kAnchored, true));
    AtomicWriteFile(staging.File("local_ba.csv"), LocalBaCsv(tracker.local_ba_summaries()));
    AtomicWriteFile(staging.File("frame_anchors.csv"), FrameAnchorsCsv(tracker));
    AtomicWriteFile(staging.File("map.ply"), MapPly(tracker.map()));
    WriteMapBinary(staging.File("map.bin"), tracker.map());
    if (!fusion_run.track.empty()) {
      std::vector<double> times;
      for (int i = 0; i < n; ++i) times.push_back(frames[i].timestamp);
      AtomicWriteFile(staging.File("trajectory_odometry.tum"),
                      TumOfPoses(fusion::OdometryPoses(fusion_run.track, times)));
    }
    if (fusion_run.hook)
      AtomicWriteFile(staging.File("odometry_factors.csv"),
                      fusion::OdometryFactorsCsv(fusion_run.hook->factors(), tracker.map()));
    Manifest m = wanted_ba;
    m.counts = counts;
    m.timings_s = timings;
    m.timings_s["total"] = total.Seconds();
    m.tool_version = ToolVersion();
    m.extra = extra;
    WriteManifest(staging.path(), m);
    staging.Commit();
  }
  if (loop_closer) WriteOnlineLoopCandidates(in, *loop_closer, tracker.map(), dataset.get(), out.local_ba_dir);
  if (in.keep_map) out.map = MapAsStored(tracker.TakeMap());
  out.counts = Json(counts);
  LogInfo("track: " + std::to_string(n) + " frames, " + std::to_string(counts["keyframes"]) + " keyframes, " +
          std::to_string(counts["map_points"]) + " map points, " + std::to_string(lost.size()) +
          " lost frames");
  if (!lost.empty()) LogWarning("track: lost frames " + lost.dump());
  return out;
}

}  // namespace vismap
