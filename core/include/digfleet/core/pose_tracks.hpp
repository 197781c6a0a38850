#pragma once
// Ground-truth 2-D pose tracks of a dataset's clips: `poses.f32` beside `manifest.jsonl`, one
// track per manifest line in order. The generator writes them (it knows every joint); the
// training cache maps them into the crops for pose supervision (TrainConfig::pose_loss_weight).
//
// File layout, little-endian: the magic "DGFP", then uint32 version (1), clips, frames and
// keypoints, then float32 x, y for [clip][frame][keypoint] in image pixels (top-left origin), NaN
// past a clip's last frame.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet {

// The keypoints of a pose track, in this order: the generator's joints, then both index
// fingertips. "Left" is the performer's left.
enum PoseKeypoint : int {
  kPosePelvis,
  kPoseChest,
  kPoseNeck,
  kPoseHead,
  kPoseShoulderL,
  kPoseElbowL,
  kPoseWristL,
  kPoseShoulderR,
  kPoseElbowR,
  kPoseWristR,
  kPoseHipL,
  kPoseKneeL,
  kPoseAnkleL,
  kPoseToeL,
  kPoseHipR,
  kPoseKneeR,
  kPoseAnkleR,
  kPoseToeR,
  kPoseFingertipL,
  kPoseFingertipR,
  kPoseKeypointCount
};

// The keypoint that a left-right mirror image shows in place of `k` (left and right swap). Pure.
constexpr int mirrored_keypoint(int k) {
  constexpr std::array<std::array<int, 2>, 8> pairs = {{{kPoseShoulderL, kPoseShoulderR},
                                                        {kPoseElbowL, kPoseElbowR},
                                                        {kPoseWristL, kPoseWristR},
                                                        {kPoseHipL, kPoseHipR},
                                                        {kPoseKneeL, kPoseKneeR},
                                                        {kPoseAnkleL, kPoseAnkleR},
                                                        {kPoseToeL, kPoseToeR},
                                                        {kPoseFingertipL, kPoseFingertipR}}};
  for (const auto& [left, right] : pairs) {
    if (k == left) return right;
    if (k == right) return left;
  }
  return k;
}

struct PoseTracks {
  int clips = 0;
  int frames = 0;
  int keypoints = kPoseKeypointCount;
  std::vector<float> xy;  // [clip][frame][keypoint][x, y], pixels; NaN where absent

  std::size_t offset(int clip, int frame, int keypoint) const {
    return ((static_cast<std::size_t>(clip) * frames + frame) * keypoints + keypoint) * 2;
  }
  static PoseTracks absent(int clips, int frames, int keypoints = kPoseKeypointCount) {
    PoseTracks t{clips, frames, keypoints, {}};
    t.xy.assign(static_cast<std::size_t>(clips) * frames * keypoints * 2,
                std::numeric_limits<float>::quiet_NaN());
    return t;
  }
};

inline constexpr char kPoseTracksMagic[4] = {'D', 'G', 'F', 'P'};
inline constexpr std::uint32_t kPoseTracksVersion = 1;

inline Status write_pose_tracks(const std::filesystem::path& file, const PoseTracks& tracks) {
  if (tracks.xy.size() !=
      static_cast<std::size_t>(tracks.clips) * tracks.frames * tracks.keypoints * 2) {
    return Error{file.string() + ": pose tracks of the wrong size"};
  }
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    const std::uint32_t header[4] = {kPoseTracksVersion, static_cast<std::uint32_t>(tracks.clips),
                                     static_cast<std::uint32_t>(tracks.frames),
                                     static_cast<std::uint32_t>(tracks.keypoints)};
    out.write(kPoseTracksMagic, 4);
    out.write(reinterpret_cast<const char*>(header), sizeof(header));
    out.write(reinterpret_cast<const char*>(tracks.xy.data()),
              static_cast<std::streamsize>(tracks.xy.size() * sizeof(float)));
    if (!out) return Error{partial.string() + ": write failed"};
  }
  std::error_code ec;
  std::filesystem::rename(partial, file, ec);
  if (ec) return Error{file.string() + ": " + ec.message()};
  return Status::success();
}

inline Result<PoseTracks> read_pose_tracks(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": cannot open pose tracks"};
  char magic[4] = {};
  std::uint32_t header[4] = {};
  if (!in.read(magic, 4) || std::memcmp(magic, kPoseTracksMagic, 4) != 0 ||
      !in.read(reinterpret_cast<char*>(header), sizeof(header))) {
    return Error{file.string() + ": not a DiG-Fleet pose tracks file"};
  }
  if (header[0] != kPoseTracksVersion) {
    return Error{file.string() + ": pose tracks version " + std::to_string(header[0]) + " is not " +
                 std::to_string(kPoseTracksVersion)};
  }
  if (header[2] == 0 || header[2] > 100000 || header[3] == 0 || header[3] > 1000 ||
      header[1] > 10000000) {
    return Error{file.string() + ": implausible pose tracks shape in the header"};
  }
  PoseTracks tracks = PoseTracks::absent(static_cast<int>(header[1]), static_cast<int>(header[2]),
                                         static_cast<int>(header[3]));
  if (!in.read(reinterpret_cast<char*>(tracks.xy.data()),
               static_cast<std::streamsize>(tracks.xy.size() * sizeof(float))) ||
      in.peek() != std::char_traits<char>::eof()) {
    return Error{file.string() + ": truncated or overlong pose tracks"};
  }
  return tracks;
}

}  // namespace digfleet
