#pragma once
// Writing OpenPose JSON keypoint files, the inverse of io/openpose.hpp's reader.
//
// One file per camera per frame, named as OpenPose names them (`<stem>_<frame, 12 digits>_keypoints
// .json`), holding {"version":1.3,"people":[{"person_id":[-1],"pose_keypoints_2d":[x,y,c,...],
// "face_keypoints_2d":[],"hand_left_keypoints_2d":[],"hand_right_keypoints_2d":[],
// "pose_keypoints_3d":[],"face_keypoints_3d":[],"hand_left_keypoints_3d":[],
// "hand_right_keypoints_3d":[]}]}. A keypoint that is missing (NaN) is written as OpenPose writes
// an undetected keypoint, 0, 0, 0: the format has no other way to say it, and the reader's
// likelihood threshold drops it. A person whose keypoints are all missing is not written, so a
// frame where nobody was detected is `"people":[]`.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "mbk/core/error.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/text.hpp"

namespace mbk::io {

/// OpenPose's file name for frame `frame` of a video or image folder called `stem`.
[[nodiscard]] inline std::string openpose_file_name(std::string_view stem, index_t frame) {
  MBK_EXPECTS(frame >= 0, "frame", frame, "expected >= 0");
  char digits[24];
  std::snprintf(digits, sizeof digits, "%012lld", static_cast<long long>(frame));
  std::string name(stem);
  name.append("_").append(digits).append("_keypoints.json");
  return name;
}

/// JSON text of one frame. `people` holds people x keypoints x {x, y, confidence} values
/// (row-major); `keypoints` is the skeleton's keypoint count. Coordinates are written with the
/// shortest exact representation.
[[nodiscard]] inline std::string format_openpose(std::span<const double> people, index_t keypoints) {
  MBK_EXPECTS(keypoints > 0, "keypoints", keypoints, "expected > 0");
  const auto k3 = static_cast<std::size_t>(3 * keypoints);
  MBK_EXPECTS(people.size() % k3 == 0, "people values", people.size(), "expected a multiple of 3 x keypoints");
  std::string out = R"({"version":1.3,"people":[)";
  bool first_person = true;
  for (std::size_t p = 0; p < people.size(); p += k3) {
    const auto person = people.subspan(p, k3);
    bool any = false;
    for (std::size_t i = 0; i < k3; i += 3) any = any || (std::isfinite(person[i]) && std::isfinite(person[i + 1]));
    if (!any) continue;
    if (!first_person) out += ',';
    first_person = false;
    out += R"({"person_id":[-1],"pose_keypoints_2d":[)";
    for (std::size_t i = 0; i < k3; i += 3) {
      const bool present = std::isfinite(person[i]) && std::isfinite(person[i + 1]) && std::isfinite(person[i + 2]);
      for (std::size_t j = 0; j < 3; ++j) {
        if (i + j > 0) out += ',';
        append_double(out, present ? person[i + j] : 0.0);
      }
    }
    out += R"(],"face_keypoints_2d":[],"hand_left_keypoints_2d":[],"hand_right_keypoints_2d":[],)"
           R"("pose_keypoints_3d":[],"face_keypoints_3d":[],"hand_left_keypoints_3d":[],"hand_right_keypoints_3d":[]})";
  }
  out += "]}";
  return out;
}

/// Writes every frame of every camera of `kp` (one person) as a Pose2Sim pose folder:
/// `<pose_dir>/<camera>_json/<camera>_<frame>_keypoints.json`, creating the folders.
inline void write_openpose_trial(const std::filesystem::path& pose_dir, const Keypoints2D& kp, index_t first_frame = 0) {
  for (index_t c = 0; c < kp.cameras(); ++c) {
    const std::string& cam = kp.camera_names()[static_cast<std::size_t>(c)];
    const auto dir = pose_dir / (cam + "_json");
    std::filesystem::create_directories(dir);
    for (index_t f = 0; f < kp.frames(); ++f) {
      const auto block = kp.frame(c, f);
      const std::span<const double> values(block.data(), static_cast<std::size_t>(block.size()));
      write_file_atomically(dir / openpose_file_name(cam, first_frame + f), format_openpose(values, kp.keypoints()));
    }
  }
}

}  // namespace mbk::io
