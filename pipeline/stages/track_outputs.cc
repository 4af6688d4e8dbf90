#include "pipeline/stages/track_outputs.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "evaluation/trajectory_io.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"

namespace vismap {

using frontend::CameraSide;
using frontend::FrameResult;
using frontend::FrameStatus;

namespace {

PoseSample Sample(double t, const Rigid3d& world_from_left) {
  PoseSample s;
  s.t = t;
  s.position = world_from_left.translation;
  s.rotation = world_from_left.rotation;
  return s;
}

bool HasPose(const FrameResult& r) {
  return r.status == FrameStatus::kTracked || r.status == FrameStatus::kInitialized ||
         r.status == FrameStatus::kReinitialized || r.status == FrameStatus::kOdometry ||
         r.status == FrameStatus::kRelocalized;
}

void PutPose(ByteWriter* w, const Rigid3d& pose) {
  const Eigen::Quaterniond& q = pose.rotation;
  for (double v :
       {q.x(), q.y(), q.z(), q.w(), pose.translation.x(), pose.translation.y(), pose.translation.z()}) {
    w->Put<double>(v);
  }
}

Rigid3d GetPose(ByteReader* r) {
  double v[7];
  for (double& x : v) x = r->Get<double>();
  return Rigid3d(Eigen::Quaterniond(v[3], v[0], v[1], v[2]), Eigen::Vector3d(v[4], v[5], v[6]));
}

void PutCamera(ByteWriter* w, const PinholeCamera& c) {
  w->Put<int32_t>(c.width);
  w->Put<int32_t>(c.height);
  for (double v : {c.fx, c.fy, c.cx, c.cy}) w->Put<double>(v);
  for (double k : c.kc) w->Put<double>(k);
}

PinholeCamera GetCamera(ByteReader* r) {
  PinholeCamera c;
  c.width = r->Get<int32_t>();
  c.height = r->Get<int32_t>();
  c.fx = r->Get<double>();
  c.fy = r->Get<double>();
  c.cx = r->Get<double>();
  c.cy = r->Get<double>();
  for (double& k : c.kc) k = r->Get<double>();
  return c;
}

std::vector<double> Flatten(const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<double> flat;
  flat.reserve(2 * pixels.size());
  for (const Eigen::Vector2d& p : pixels) {
    flat.push_back(p.x());
    flat.push_back(p.y());
  }
  return flat;
}

std::vector<Eigen::Vector2d> Unflatten(const std::vector<double>& flat) {
  std::vector<Eigen::Vector2d> pixels;
  for (size_t i = 0; i + 1 < flat.size(); i += 2) pixels.emplace_back(flat[i], flat[i + 1]);
  return pixels;
}

}  // namespace

std::string TumOfFrames(const frontend::Tracker& tracker, PoseVersion version, bool keyframes_only) {
  Trajectory t;
  for (const FrameResult& r : tracker.results()) {
    if (!HasPose(r) || (keyframes_only && !r.keyframe)) continue;
    const Rigid3d pose =
        version == PoseVersion::kAnchored ? tracker.AnchoredPose(r) : r.tracked_world_from_left;
    t.samples.push_back(Sample(r.timestamp, pose));
  }
  return FormatTum(t);
}

std::string TumOfPoses(const std::vector<std::pair<double, Rigid3d>>& poses) {
  Trajectory t;
  for (const auto& [time, pose] : poses) t.samples.push_back(Sample(time, pose));
  return FormatTum(t);
}

std::string FrameAnchorsCsv(const frontend::Tracker& tracker) {
  std::ostringstream out;
  out << "index,timestamp,reference_keyframe,qx,qy,qz,qw,tx,ty,tz\n";
  char line[512];
  for (const FrameResult& r : tracker.results()) {
    if (!HasPose(r)) continue;
    const bool anchored = r.reference_keyframe.valid() && tracker.map().HasKeyframe(r.reference_keyframe);
    const Rigid3d& pose = anchored ? r.reference_from_left : r.world_from_left;
    const Eigen::Quaterniond& q = pose.rotation;
    const Eigen::Vector3d& t = pose.translation;
    std::snprintf(line, sizeof(line), "%d,%.9f,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.index,
                  r.timestamp, static_cast<long long>(anchored ? r.reference_keyframe.value : -1), q.x(),
                  q.y(), q.z(), q.w(), t.x(), t.y(), t.z());
    out << line;
  }
  return out.str();
}

std::vector<FrameAnchor> ReadFrameAnchors(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, "cannot open the frame anchors (re-run the track stage)");
  std::vector<FrameAnchor> anchors;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line.rfind("index,timestamp,reference_keyframe", 0) != 0)
        ThrowInputError(path, 1, "not a frame anchors file");
      continue;
    }
    if (line.empty()) continue;
    FrameAnchor a;
    long long keyframe = -1;
    double v[7];
    char tail = 0;
    if (std::sscanf(line.c_str(), "%d,%lf,%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf%c", &a.index, &a.timestamp,
                    &keyframe, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &tail) != 10) {
      ThrowInputError(path, number, "expected 10 comma-separated numbers");
    }
    for (double x : v) {
      if (!std::isfinite(x)) ThrowInputError(path, number, "non-finite pose");
    }
    a.reference_keyframe = frontend::KeyframeId(keyframe);
    a.reference_from_left =
        Rigid3d(Eigen::Quaterniond(v[3], v[0], v[1], v[2]), Eigen::Vector3d(v[4], v[5], v[6]));
    anchors.push_back(a);
  }
  return anchors;
}

std::string FramesCsv(const std::vector<FrameResult>& results) {
  std::ostringstream out;
  out << "index,timestamp,status,quality,keyframe,attempted,found,inliers,sigma_px,new_points,reobserved,"
         "predict_s,associate_s,refine_s,map_building_s,local_ba_s,note\n";
  char line[512];
  for (const FrameResult& r : results) {
    std::snprintf(line, sizeof(line), "%d,%.6f,%s,%s,%d,%d,%d,%d,%.3f,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,",
                  r.index, r.timestamp, frontend::FrameStatusName(r.status),
                  frontend::TrackingQualityName(r.quality), r.keyframe ? 1 : 0, r.attempted, r.found,
                  r.inliers, r.sigma_px, r.new_points, r.reobserved, r.time.predict, r.time.associate,
                  r.time.refine, r.time.map_building, r.time.local_ba);
    std::string note = r.note;
    for (char& c : note) c = (c == ',' || c == '\n') ? ';' : c;
    out << line << note << "\n";
  }
  return out.str();
}

std::string LocalBaCsv(const std::vector<frontend::LocalBaSummary>& summaries) {
  std::ostringstream out;
  out << "run,success,free_keyframes,fixed_keyframes,points,observations,iterations,initial_rms_px,final_rms_"
         "px,"
         "sigma_px,tukey_k_px,observations_removed,points_removed,seconds\n";
  char line[256];
  for (size_t i = 0; i < summaries.size(); ++i) {
    const frontend::LocalBaSummary& s = summaries[i];
    std::snprintf(line, sizeof(line), "%zu,%d,%d,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%d,%d,%.6f\n", i,
                  s.success ? 1 : 0, s.free_keyframes, s.fixed_keyframes, s.points, s.observations,
                  s.iterations, s.initial_rms_px, s.final_rms_px, s.sigma_px, s.tukey_k_px,
                  s.observations_removed, s.points_removed, s.seconds);
    out << line;
  }
  return out.str();
}

std::string MapPly(const frontend::Map& map) {
  size_t real = 0;
  for (const auto& [id, p] : map.points()) real += !p.synthetic;
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment vismap map points in the world frame (the first left camera)\n"
      << "element vertex " << real << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property int observations\nend_header\n";
  char line[128];
  for (const auto& [id, p] : map.points()) {
    if (p.synthetic) continue;
    std::snprintf(line, sizeof(line), "%.6f %.6f %.6f %zu\n", p.position_in_world.x(),
                  p.position_in_world.y(), p.position_in_world.z(), p.observations.size());
    out << line;
  }
  return out.str();
}

void WriteMapBinary(const std::string& path, const frontend::Map& map) {
  BinaryArtifactWriter out(path, "VMMAP001", kMapBinaryVersion);  // streamed: the map is not copied
  ByteWriter& w = out.payload();
  PutCamera(&w, map.rig().left);
  PutCamera(&w, map.rig().right);
  PutPose(&w, map.rig().right_from_left);
  w.Put<uint64_t>(map.keyframes().size());
  for (const auto& [id, kf] : map.keyframes()) {
    w.Put<int64_t>(id.value);
    w.Put<int32_t>(kf.frame_index);
    w.Put<double>(kf.timestamp);
    PutPose(&w, kf.world_from_left);
    for (const frontend::ImageFeatures& f : kf.features) {
      w.PutVector(Flatten(f.keypoints));
      w.Put<int32_t>(f.descriptor_size);
      w.PutVector(f.descriptors);
    }
  }
  w.Put<uint64_t>(map.points().size());
  for (const auto& [id, p] : map.points()) {
    w.Put<int64_t>(id.value);
    for (int k = 0; k < 3; ++k) w.Put<double>(p.position_in_world[k]);
    w.Put<int64_t>(p.source_keyframe.value);
    w.PutVector(p.descriptor);
    w.PutVector(p.patch);
    w.Put<uint64_t>(p.observations.size());
    for (const frontend::Observation& o : p.observations) {
      w.Put<int64_t>(o.keyframe.value);
      w.Put<uint8_t>(static_cast<uint8_t>(o.camera));
      w.Put<double>(o.pixel.x());
      w.Put<double>(o.pixel.y());
    }
    w.Put<uint8_t>(p.synthetic ? 1 : 0);
  }
  out.Commit();
}

frontend::Map ReadMapBinary(const std::string& path) {
  const std::string payload = ReadBinaryArtifact(path, "VMMAP001", kMapBinaryVersion);
  ByteReader r(payload, path);
  frontend::StereoRig rig;
  rig.left = GetCamera(&r);
  rig.right = GetCamera(&r);
  rig.right_from_left = GetPose(&r);
  frontend::Map map(rig);
  // Ids are re-assigned densely in the stored order; the stored ones map onto them.
  std::map<int64_t, frontend::KeyframeId> keyframe_ids;
  const uint64_t num_keyframes = r.Get<uint64_t>();
  for (uint64_t i = 0; i < num_keyframes; ++i) {
    const int64_t stored = r.Get<int64_t>();
    frontend::Keyframe kf;
    kf.frame_index = r.Get<int32_t>();
    kf.timestamp = r.Get<double>();
    kf.world_from_left = GetPose(&r);
    for (frontend::ImageFeatures& f : kf.features) {
      f.keypoints = Unflatten(r.GetVector<double>());
      f.descriptor_size = r.Get<int32_t>();
      f.descriptors = r.GetVector<float>();
      // Readers take the descriptors as keypoints x descriptor_size rows (vocabulary tree,
      // relocalization): a file whose rows do not fit its keypoints is bad input, not a read
      // past the end later.
      if (f.descriptor_size < 0 ||
          (!f.descriptors.empty() &&
           f.descriptors.size() != f.keypoints.size() * static_cast<size_t>(f.descriptor_size)))
        ThrowInputError(path, 0,
                        "keyframe " + std::to_string(stored) + ": " + std::to_string(f.descriptors.size()) +
                            " descriptor values for " + std::to_string(f.keypoints.size()) + " keypoints x " +
                            std::to_string(f.descriptor_size) + " dimensions");
    }
    keyframe_ids[stored] = map.AddKeyframe(std::move(kf));
  }
  const uint64_t num_points = r.Get<uint64_t>();
  for (uint64_t i = 0; i < num_points; ++i) {
    r.Get<int64_t>();
    frontend::MapPoint p;
    for (int k = 0; k < 3; ++k) p.position_in_world[k] = r.Get<double>();
    const int64_t source = r.Get<int64_t>();
    if (keyframe_ids.count(source)) p.source_keyframe = keyframe_ids[source];
    p.descriptor = r.GetVector<float>();
    p.patch = r.GetVector<uint8_t>();
    const uint64_t n = r.Get<uint64_t>();
    for (uint64_t k = 0; k < n; ++k) {
      frontend::Observation o;
      const int64_t kf = r.Get<int64_t>();
      if (!keyframe_ids.count(kf)) ThrowInputError(path, 0, "observation of an unknown keyframe");
      o.keyframe = keyframe_ids[kf];
      o.camera = r.Get<uint8_t>() == 0 ? CameraSide::kLeft : CameraSide::kRight;
      o.pixel.x() = r.Get<double>();
      o.pixel.y() = r.Get<double>();
      // Map::AddPoint treats a repeated (keyframe, camera) as a broken invariant
      // (std::logic_error); in a file it is bad input (docs/fuzzing.md).
      for (const frontend::Observation& seen : p.observations) {
        if (seen.keyframe == o.keyframe && seen.camera == o.camera)
          ThrowInputError(path, 0, "map point observed twice by the same keyframe and camera");
      }
      p.observations.push_back(o);
    }
    p.synthetic = r.Get<uint8_t>() != 0;
    map.AddPoint(std::move(p));
  }
  if (!r.AtEnd()) ThrowInputError(path, 0, "trailing bytes after the map");
  return map;
}

frontend::Map MapAsStored(frontend::Map map) {
  // PutCamera stores every field of a camera; GetPose normalizes the stored quaternion again.
  frontend::StereoRig rig = map.rig();
  rig.right_from_left = Rigid3d(rig.right_from_left.rotation, rig.right_from_left.translation);
  frontend::Map stored(rig);
  std::map<frontend::KeyframeId, frontend::KeyframeId> keyframe_ids;
  std::vector<frontend::KeyframeId> old_keyframes;
  for (const auto& [id, kf] : map.keyframes()) old_keyframes.push_back(id);
  for (frontend::KeyframeId id : old_keyframes) {
    frontend::Keyframe& old = map.mutable_keyframe(id);
    frontend::Keyframe kf;
    kf.frame_index = old.frame_index;
    kf.timestamp = old.timestamp;
    kf.world_from_left = Rigid3d(old.world_from_left.rotation, old.world_from_left.translation);
    for (int side = 0; side < 2; ++side) {
      kf.features[side].keypoints = std::move(old.features[side].keypoints);
      kf.features[side].descriptors = std::move(old.features[side].descriptors);
      kf.features[side].descriptor_size = old.features[side].descriptor_size;
    }
    keyframe_ids[id] = stored.AddKeyframe(std::move(kf));
  }
  std::vector<frontend::MapPointId> old_points;
  old_points.reserve(map.points().size());
  for (const auto& [id, p] : map.points()) old_points.push_back(id);
  for (frontend::MapPointId id : old_points) {
    frontend::MapPoint& old = map.mutable_point(id);
    frontend::MapPoint p;
    p.position_in_world = old.position_in_world;
    const auto source = keyframe_ids.find(old.source_keyframe);
    if (source != keyframe_ids.end()) p.source_keyframe = source->second;
    p.descriptor = std::move(old.descriptor);
    p.patch = std::move(old.patch);
    p.observations.reserve(old.observations.size());
    for (const frontend::Observation& seen : old.observations) {
      frontend::Observation o;  // ideal_pixel is set again by AddPoint, as on reading
      o.keyframe = keyframe_ids.at(seen.keyframe);
      o.camera = seen.camera;
      o.pixel = seen.pixel;
      p.observations.push_back(o);
    }
    p.synthetic = old.synthetic;
    stored.AddPoint(std::move(p));
    // Freed as it is copied: the track stage's map and its copy are never both whole (on
    // bicocca with odometry factors that was 62 MiB more peak RSS at the end of the track stage).
    map.RemovePoint(id);
  }
  return stored;
}

void WriteKeyframesBinary(const std::string& path, const frontend::Tracker& tracker) {
  BinaryArtifactWriter out(path, "VMKEYFR1", kKeyframesBinaryVersion);
  ByteWriter& w = out.payload();
  const frontend::Map& map = tracker.map();
  std::map<int, Rigid3d> tracked;  // frame index -> keyframe pose as tracked
  for (const FrameResult& r : tracker.results()) {
    if (r.keyframe) tracked[r.index] = r.tracked_world_from_left;
  }
  w.Put<uint64_t>(map.keyframes().size());
  for (const auto& [id, kf] : map.keyframes()) {
    w.Put<int64_t>(id.value);
    w.Put<int32_t>(kf.frame_index);
    w.Put<double>(kf.timestamp);
    PutPose(&w, tracked.count(kf.frame_index) ? tracked[kf.frame_index] : kf.world_from_left);
  }
  out.Commit();
}

std::vector<TrackedKeyframe> ReadKeyframesBinary(const std::string& path) {
  const std::string payload = ReadBinaryArtifact(path, "VMKEYFR1", kKeyframesBinaryVersion);
  ByteReader r(payload, path);
  const uint64_t count = r.Get<uint64_t>();
  constexpr size_t kRecordBytes = 8 + 4 + 8 + 7 * 8;
  if (count > payload.size() / kRecordBytes) ThrowInputError(path, 0, "more keyframes than the file holds");
  std::vector<TrackedKeyframe> keyframes(count);
  for (TrackedKeyframe& kf : keyframes) {
    kf.id = r.Get<int64_t>();
    kf.frame_index = r.Get<int32_t>();
    kf.timestamp = r.Get<double>();
    kf.world_from_left = GetPose(&r);
  }
  if (!r.AtEnd()) ThrowInputError(path, 0, "trailing bytes after the keyframes");
  return keyframes;
}

}  // namespace vismap
