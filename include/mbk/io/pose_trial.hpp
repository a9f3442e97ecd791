#pragma once
// Pose2Sim trial folders: the OpenPose JSON files of every camera, read into one Keypoints2D.
//
//   <trial>/pose/cam01_json/cam01.0000.json ...           raw detections (several people)
//   <trial>/pose-associated/cam01_json/cam01.0000.json ... Pose2Sim's personAssociation output:
//                                                          the tracked person(s), same index in
//                                                          every camera ("people":[{}] if absent)
//
// - Which folder: pose-associated/ when it exists, else pose/ (or as pose_trial_options says;
//   pose_source::folder reads the camera folders of the given folder itself).
// - Cameras: one sub-folder per camera. With a calibration, folders are matched to its cameras
//   by io::match_camera_folders (exact names, normalized names, camera numbers, and as a last
//   resort natural sort order, which the result reports in `notes`); the Keypoints2D cameras are
//   then the calibration's, in its order. Without one, the cameras are the folders in natural
//   order, named after them without "_json".
// - Frames: the frame number of a file is the last digit run of its name (cam01.0042.json and
//   OpenPose's cam01_000000000042_keypoints.json are frame 42). The trial spans the smallest to
//   the largest frame number over all cameras; a frame without a file in some camera is missing
//   data there (NaN), not an error.
// - Person: people[person] of each file (0 = the associated person in pose-associated/); a file
//   with fewer people, or with {} in that place, is missing data for that frame.
// Errors (a camera without a folder, a malformed JSON file, a keypoint array whose length is not
// 3 x the skeleton's keypoint count, two files with the same frame number) are mbk::parse_error
// naming the folder or file.

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <dirent.h>
#include <sys/stat.h>

#include "mbk/camera/camera_set.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/core/skeleton.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/batch_file_reader.hpp"
#include "mbk/io/camera_matching.hpp"
#include "mbk/io/natural_sort.hpp"
#include "mbk/io/openpose.hpp"

namespace mbk::io {

/// Which detections of a trial to read.
enum class pose_source {
  automatic,   ///< pose-associated/ when it exists, else pose/
  raw,         ///< pose/
  associated,  ///< pose-associated/
  folder,      ///< the given folder itself holds the camera folders (e.g. a pose-associated/)
};

struct pose_trial_options {
  /// The detector's keypoint set (the JSON arrays hold 3 x its size numbers).
  skeleton skel = body_25b;
  pose_source source = pose_source::automatic;
  /// Index in each file's "people" array.
  index_t person = 0;
  /// Inclusive range of frame numbers to read (default: every frame found).
  std::optional<index_t> first_frame, last_frame;
  /// How the files are read (io_uring when available; the result is the same).
  batch_io io = batch_io::automatic;
};

struct pose_trial {
  /// cameras x frames x skeleton keypoints (detector order) x {x, y, confidence}.
  Keypoints2D keypoints;
  /// Frame number of keypoints frame 0.
  index_t first_frame = 0;
  /// The pose folder read and each camera's folder (in keypoints camera order).
  std::filesystem::path pose_folder;
  std::vector<std::filesystem::path> camera_folders;
  /// How folders were matched to calibration cameras (unset without a calibration).
  std::optional<camera_match_rule> matching;
  /// What a user should know: a natural-order fallback, folders left unused, frames missing in a
  /// camera.
  std::vector<std::string> notes;
};

namespace detail::pose_trial_impl {

namespace fs = std::filesystem;

/// Sub-folders of `dir` in natural order of their names, hidden ones skipped.
[[nodiscard]] inline std::vector<fs::path> sorted_folders(const fs::path& dir) {
  std::vector<std::pair<std::string, fs::path>> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::string name = it->path().filename().string();
    if (name.empty() || name.front() == '.') continue;
    if (it->is_directory(ec)) found.emplace_back(std::move(name), it->path());
  }
  if (ec) throw io_error(dir.string() + ": cannot list: " + ec.message());
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return natural_less(a.first, b.first); });
  std::vector<fs::path> out;
  out.reserve(found.size());
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

/// Names of the regular files of `dir` ending with `extension` in natural order, hidden ones
/// skipped. The type of an entry comes from readdir (d_type), so this costs no stat per file (a
/// trial has thousands); only a symbolic link, or a file system that does not report types, costs
/// an fstatat.
[[nodiscard]] inline std::vector<std::string> sorted_files(const fs::path& dir, std::string_view extension = ".json") {
  DIR* d = ::opendir(dir.c_str());
  if (!d) throw io_error(dir.string() + ": cannot list: " + std::strerror(errno));
  std::vector<std::string> out;
  for (;;) {
    errno = 0;
    const ::dirent* e = ::readdir(d);
    if (!e) break;
    const std::string_view name(e->d_name);
    if (name.empty() || name.front() == '.' || !name.ends_with(extension)) continue;
    bool regular = e->d_type == DT_REG;
    if (e->d_type == DT_LNK || e->d_type == DT_UNKNOWN) {
      struct ::stat st {};
      regular = ::fstatat(::dirfd(d), e->d_name, &st, 0) == 0 && S_ISREG(st.st_mode);
    }
    if (regular) out.emplace_back(name);
  }
  const int err = errno;
  ::closedir(d);
  if (err != 0) throw io_error(dir.string() + ": cannot list: " + std::strerror(err));
  std::sort(out.begin(), out.end(), [](const std::string& a, const std::string& b) { return natural_less(a, b); });
  return out;
}

[[nodiscard]] inline fs::path pose_folder(const fs::path& trial, pose_source source) {
  std::error_code ec;
  const fs::path associated = trial / "pose-associated", raw = trial / "pose";
  switch (source) {
    case pose_source::raw:
      if (!fs::is_directory(raw, ec)) throw parse_error(raw.string(), 0, "", "missing pose folder");
      return raw;
    case pose_source::associated:
      if (!fs::is_directory(associated, ec)) throw parse_error(associated.string(), 0, "", "missing pose-associated folder");
      return associated;
    case pose_source::folder:
      if (!fs::is_directory(trial, ec)) throw parse_error(trial.string(), 0, "", "missing pose folder");
      return trial;
    case pose_source::automatic: break;
  }
  if (fs::is_directory(associated, ec)) return associated;
  if (fs::is_directory(raw, ec)) return raw;
  throw parse_error(trial.string(), 0, "", "no pose-associated/ or pose/ folder: expected a Pose2Sim trial folder");
}

struct camera_files {
  std::vector<index_t> frame;     // frame number of each file
  std::vector<std::string> name;  // file names in natural order
};

/// The files of `folder` ending with `extension` and the frame number in each name (its last
/// digit run); a name without one, or two files of one frame, is a parse_error.
[[nodiscard]] inline camera_files list_frames(const fs::path& folder, std::string_view extension = ".json") {
  camera_files out;
  out.name = sorted_files(folder, extension);
  for (const auto& name : out.name) {
    // The stem: every listed name ends with the extension.
    const auto n = detail::camera_match::last_number(std::string_view(name).substr(0, name.size() - extension.size()));
    if (!n || *n > 1'000'000'000'000ULL)
      throw parse_error((folder / name).string(), 0, "", "expected a frame number in the file name (its last digit run)");
    out.frame.push_back(static_cast<index_t>(*n));
  }
  // Two files with one frame number would make the frame order ambiguous.
  std::vector<std::size_t> order(out.frame.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return out.frame[a] < out.frame[b]; });
  for (std::size_t i = 1; i < order.size(); ++i)
    if (out.frame[order[i]] == out.frame[order[i - 1]])
      throw parse_error((folder / out.name[order[i]]).string(), 0, "",
                        "same frame number " + std::to_string(out.frame[order[i]]) + " as " + out.name[order[i - 1]]);
  return out;
}

[[nodiscard]] inline std::string join_names(const std::vector<fs::path>& paths) {
  std::string s;
  for (const auto& p : paths) s += (s.empty() ? "" : ", ") + p.filename().string();
  return s.empty() ? "none" : s;
}

/// Reads the chosen cameras' folders into a trial (cameras named `names`, folder per camera).
[[nodiscard]] inline pose_trial read_cameras(pose_trial trial, std::vector<std::string> names,
                                             const pose_trial_options& opt) {
  MBK_EXPECTS(opt.person >= 0, "person", opt.person, "expected an index >= 0");
  if (opt.first_frame && opt.last_frame)
    MBK_EXPECTS(*opt.first_frame <= *opt.last_frame, "last_frame", *opt.last_frame, "expected >= first_frame");
  std::vector<camera_files> files;
  index_t lo = std::numeric_limits<index_t>::max(), hi = std::numeric_limits<index_t>::min();
  std::size_t most = 0;
  for (const auto& folder : trial.camera_folders) {
    files.push_back(list_frames(folder));
    for (index_t f : files.back().frame) {
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
    most = std::max(most, files.back().frame.size());
  }
  if (opt.first_frame) lo = *opt.first_frame;
  if (opt.last_frame) hi = *opt.last_frame;
  const index_t frames = hi < lo ? 0 : hi - lo + 1;
  // Frame numbers far apart with few files would allocate for nothing: refuse instead.
  if (frames > static_cast<index_t>(100 * most + 100000))
    throw parse_error(trial.pose_folder.string(), 0, "",
                      "frame numbers span " + std::to_string(frames) + " frames for at most " + std::to_string(most) +
                          " files per camera");
  std::vector<std::string> keypoint_names;
  for (const auto& k : opt.skel.keypoints) keypoint_names.emplace_back(k.name);
  trial.keypoints = Keypoints2D(std::move(names), std::move(keypoint_names), frames);
  trial.first_frame = frames > 0 ? lo : 0;
  openpose_frame parsed;
  // One io_uring instance for all cameras (batch_file_reader.hpp); the files of a camera are read
  // in batches and parsed in natural order.
  batch_file_reader reader(opt.io);
  std::vector<std::string> file_names;
  std::vector<index_t> frame_of;
  std::string source;
  for (std::size_t c = 0; c < files.size(); ++c) {
    file_names.clear();
    frame_of.clear();
    for (std::size_t i = 0; i < files[c].name.size(); ++i) {
      const index_t f = files[c].frame[i] - lo;
      if (f < 0 || f >= frames) continue;
      file_names.push_back(files[c].name[i]);
      frame_of.push_back(f);
    }
    const std::string prefix = (trial.camera_folders[c] / "").string();
    reader.read_folder(trial.camera_folders[c], file_names, [&](std::size_t i, std::string_view bytes) {
      source.assign(prefix).append(file_names[i]);  // the file's path, for errors (buffer reused)
      parse_openpose(bytes, source, opt.skel, parsed);
      if (opt.person >= parsed.people() || !parsed.has_pose[static_cast<std::size_t>(opt.person)]) return;
      const auto src = parsed.person(opt.person);
      auto dst = trial.keypoints.frame(static_cast<index_t>(c), frame_of[i]);
      std::copy(src.begin(), src.end(), dst.data());
    });
    const auto read = static_cast<index_t>(file_names.size());
    if (read < frames)
      trial.notes.push_back(trial.keypoints.camera_names()[c] + ": " + std::to_string(frames - read) + " of " +
                            std::to_string(frames) + " frames have no file (missing data)");
  }
  return trial;
}

}  // namespace detail::pose_trial_impl

/// Reads a trial folder without a calibration: one camera per sub-folder, in natural order.
[[nodiscard]] inline pose_trial read_pose_trial(const std::filesystem::path& trial_dir, const pose_trial_options& opt = {}) {
  namespace d = detail::pose_trial_impl;
  pose_trial trial;
  trial.pose_folder = d::pose_folder(trial_dir, opt.source);
  trial.camera_folders = d::sorted_folders(trial.pose_folder);
  if (trial.camera_folders.empty())
    throw parse_error(trial.pose_folder.string(), 0, "", "no camera folders (expected one sub-folder per camera)");
  std::vector<std::string> names;
  for (const auto& f : trial.camera_folders)
    names.emplace_back(detail::camera_match::without_json_suffix(f.filename().string()));
  return d::read_cameras(std::move(trial), std::move(names), opt);
}

/// The sub-folders of `dir` matched to calibration cameras (match_camera_folders' rules): one
/// folder per camera in the calibration's order, the rule that matched, and notes (natural-order
/// matching, folders left unused). A camera without a folder is a parse_error naming it.
struct camera_subfolders {
  std::vector<std::filesystem::path> folders;
  camera_match_rule rule = camera_match_rule::exact;
  std::vector<std::string> notes;
};
[[nodiscard]] inline camera_subfolders match_camera_subfolders(const std::filesystem::path& dir,
                                                               const std::vector<std::string>& camera_names) {
  namespace d = detail::pose_trial_impl;
  const auto folders = d::sorted_folders(dir);
  std::vector<std::string> folder_names;
  for (const auto& f : folders) folder_names.push_back(f.filename().string());
  const auto m = match_camera_folders(camera_names, folder_names);
  if (!m) {
    // Name the first camera that has no folder of its own under the normalized rule.
    std::string lacking = camera_names.empty() ? "" : camera_names.front();
    for (const auto& c : camera_names) {
      const auto key = detail::camera_match::normalized(c);
      if (std::none_of(folder_names.begin(), folder_names.end(),
                       [&](const std::string& f) { return detail::camera_match::normalized(f) == key; })) {
        lacking = c;
        break;
      }
    }
    throw parse_error(dir.string(), 0, lacking,
                      "missing camera folder: no folder matches calibration camera '" + lacking + "' (" +
                          std::to_string(camera_names.size()) + " cameras, folders: " + d::join_names(folders) + ")");
  }
  camera_subfolders out;
  out.rule = m->rule;
  for (std::size_t idx : m->folder_of) out.folders.push_back(folders[idx]);
  if (m->rule == camera_match_rule::natural_order)
    out.notes.push_back("camera folders matched to the calibration by natural sort order: no names matched");
  for (std::size_t idx : m->unused_folders)
    out.notes.push_back("folder " + folders[idx].filename().string() + " matches no calibration camera (ignored)");
  return out;
}

/// Reads a trial folder for the cameras of a calibration: Keypoints2D camera c is cams[c].
[[nodiscard]] inline pose_trial read_pose_trial(const std::filesystem::path& trial_dir, const CameraSet& cams,
                                                const pose_trial_options& opt = {}) {
  namespace d = detail::pose_trial_impl;
  pose_trial trial;
  trial.pose_folder = d::pose_folder(trial_dir, opt.source);
  std::vector<std::string> camera_names = cams.names();
  auto matched = match_camera_subfolders(trial.pose_folder, camera_names);
  trial.matching = matched.rule;
  trial.camera_folders = std::move(matched.folders);
  trial.notes = std::move(matched.notes);
  return d::read_cameras(std::move(trial), std::move(camera_names), opt);
}

}  // namespace mbk::io
