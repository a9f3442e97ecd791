#pragma once
// OpenPose JSON keypoint files (one file per frame per camera):
//   {"version":1.3,"people":[{"person_id":[-1],"pose_keypoints_2d":[x0,y0,c0,x1,y1,c1,...],...},...]}
// Each person's pose_keypoints_2d holds x, y, confidence triplets in the detector's keypoint order
// (3 x the skeleton's keypoint count numbers). "people": [] and "people": [{}] both mean nobody
// was detected; a person object without pose_keypoints_2d is a person without body keypoints.
// OpenPose writes 0, 0, 0 for a keypoint it did not find: that is kept as is (confidence 0; the
// triangulation's likelihood threshold drops it), as Pose2Sim does.
//
// Strict: the document must be valid JSON (json_reader), "people" must be present once and be an
// array of objects, and every pose_keypoints_2d an array of exactly 3 x K numbers; otherwise a
// parse_error names the file, the line and the JSON path.

#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/scalar.hpp"
#include "mbk/core/skeleton.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/json_reader.hpp"

namespace mbk::io {

/// The people of one OpenPose file: people x keypoints x {x, y, confidence}.
struct openpose_frame {
  index_t keypoints = 0;
  /// Per person: true when it has pose_keypoints_2d (false for {}).
  std::vector<bool> has_pose;
  /// people x keypoints x 3, NaN for people without pose keypoints.
  std::vector<double> values;

  [[nodiscard]] index_t people() const noexcept { return static_cast<index_t>(has_pose.size()); }
  /// keypoints x 3 values of person k (row-major: x, y, confidence).
  [[nodiscard]] std::span<const double> person(index_t k) const {
    MBK_EXPECTS(k >= 0 && k < people(), "person", k, "expected 0 <= person < " + std::to_string(people()));
    return std::span<const double>(values).subspan(static_cast<std::size_t>(k * keypoints * 3),
                                                   static_cast<std::size_t>(keypoints * 3));
  }
};

/// Parses an OpenPose document for a detector whose keypoint set is `skel` into `out` (its
/// buffers are reused, so a loop over files allocates once). `source` names it in errors.
inline void parse_openpose(std::string_view text, const std::string& source, const skeleton& skel, openpose_frame& out) {
  const auto k3 = static_cast<std::size_t>(3 * skel.size());
  out.keypoints = skel.size();
  out.has_pose.clear();
  out.values.clear();
  json_reader j(text, source);
  if (j.peek() != json_reader::kind::object) j.fail("expected a JSON object with a \"people\" array");
  j.begin_object();
  bool seen_people = false;
  std::string key, person_key;
  while (j.next_member(key)) {
    if (key != "people") {
      j.skip_value();
      continue;
    }
    if (seen_people) j.fail("\"people\" given twice");
    seen_people = true;
    if (j.peek() != json_reader::kind::array) j.fail("expected an array of people");
    j.begin_array();
    while (j.next_element()) {
      if (j.peek() != json_reader::kind::object) j.fail("expected a person object");
      const std::size_t first = out.values.size();
      bool has_pose = false;
      j.begin_object();
      while (j.next_member(person_key)) {
        if (person_key != "pose_keypoints_2d") {
          j.skip_value();
          continue;
        }
        if (has_pose) j.fail("pose_keypoints_2d given twice");
        has_pose = true;
        if (j.peek() != json_reader::kind::array) j.fail("expected an array of x, y, confidence numbers");
        const std::size_t start = j.offset();
        j.begin_array();
        while (j.next_element()) out.values.push_back(j.number());
        const std::size_t found = out.values.size() - first;
        if (found != k3)
          j.fail_at(start, "expected 3 x " + std::to_string(skel.size()) + " = " + std::to_string(k3) +
                               " numbers (x, y, confidence of each " + std::string(skel.name) +
                               " keypoint), found " + std::to_string(found));
      }
      if (!has_pose) out.values.resize(first + k3, missing<double>());
      out.has_pose.push_back(has_pose);
    }
  }
  j.end();
  if (!seen_people) throw parse_error(source, 1, "people", "missing: expected a \"people\" array");
}

/// Parses an OpenPose document (see the overload that reuses buffers).
[[nodiscard]] inline openpose_frame parse_openpose(std::string_view text, const std::string& source, const skeleton& skel) {
  openpose_frame f;
  parse_openpose(text, source, skel, f);
  return f;
}

/// Reads an OpenPose JSON file (mbk::io_error when unreadable, mbk::parse_error when malformed).
[[nodiscard]] inline openpose_frame read_openpose(const std::filesystem::path& path, const skeleton& skel) {
  return parse_openpose(read_file_bytes(path).view(), path.string(), skel);
}

}  // namespace mbk::io
