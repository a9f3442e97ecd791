#pragma once
// Silhouette masks of a trial: `masks/<camera>/*.png` (one binary person mask per camera and
// frame, nonzero where the subject is; what `mbk synth` writes), camera folders matched to the
// calibration as the pose folders are (io/pose_trial.hpp: exact, normalized, number, natural
// order) and files aligned by the frame number in their names (the last digit run, as for the
// OpenPose JSON files). The index is listed once; masks are read on demand (a 1080p PNG is
// decoded in milliseconds, and a fit needs a few frames of a long trial).

#include <filesystem>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "mbk/camera/camera_set.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/image.hpp"
#include "mbk/io/png.hpp"
#include "mbk/io/pose_trial.hpp"

namespace mbk::io {

class mask_trial {
 public:
  /// Indexes `folder` (its camera sub-folders) for the cameras of a calibration.
  mask_trial(const std::filesystem::path& folder, const CameraSet& cams) : folder_(folder) {
    auto matched = match_camera_subfolders(folder, cams.names());
    camera_folders_ = std::move(matched.folders);
    notes_ = std::move(matched.notes);
    for (const auto& f : camera_folders_) {
      const auto listed = detail::pose_trial_impl::list_frames(f, ".png");
      auto& index = files_.emplace_back();
      for (std::size_t i = 0; i < listed.name.size(); ++i) index.emplace(listed.frame[i], listed.name[i]);
    }
  }

  [[nodiscard]] const std::filesystem::path& folder() const noexcept { return folder_; }
  [[nodiscard]] index_t cameras() const noexcept { return static_cast<index_t>(camera_folders_.size()); }
  [[nodiscard]] const std::vector<std::string>& notes() const noexcept { return notes_; }

  /// True when camera c has a mask for frame number `frame`.
  [[nodiscard]] bool has(index_t c, index_t frame) const {
    return files_[static_cast<std::size_t>(c)].contains(frame);
  }
  /// The file of camera c for frame number `frame` (empty when there is none).
  [[nodiscard]] std::filesystem::path file(index_t c, index_t frame) const {
    const auto& index = files_[static_cast<std::size_t>(c)];
    const auto it = index.find(frame);
    return it == index.end() ? std::filesystem::path() : camera_folders_[static_cast<std::size_t>(c)] / it->second;
  }
  /// Reads the mask of camera c, frame number `frame` (a parse_error naming the file when it is
  /// malformed; an mbk::invalid_argument when there is no such file, see has()).
  [[nodiscard]] gray_image read(index_t c, index_t frame) const {
    const auto path = file(c, frame);
    MBK_EXPECTS(!path.empty(), "mask frame", frame, "expected a frame with a mask file (see mask_trial::has)");
    return read_png(path);
  }

 private:
  std::filesystem::path folder_;
  std::vector<std::filesystem::path> camera_folders_;
  std::vector<std::unordered_map<index_t, std::string>> files_;
  std::vector<std::string> notes_;
};

/// The masks of trial folder `trial` (its `masks/` sub-folder) for a calibration, or nullopt when
/// the trial has no `masks/` folder.
[[nodiscard]] inline std::optional<mask_trial> find_mask_trial(const std::filesystem::path& trial, const CameraSet& cams) {
  std::error_code ec;
  if (!std::filesystem::is_directory(trial / "masks", ec)) return std::nullopt;
  return mask_trial(trial / "masks", cams);
}

}  // namespace mbk::io
