#pragma once
// The --pose DIR of the subcommands that read a trial's 2D keypoints (mbk triangulate, mbk calib
// refine): a folder of camera folders is read as it is, a trial folder through its
// pose-associated/ or pose/; camera folders are matched to the calibration by
// io::read_pose_trial's rule, and its notes (fallbacks, unused folders) go to stderr.

#include <filesystem>
#include <iostream>
#include <system_error>

#include "mbk/camera/camera_set.hpp"
#include "mbk/core/skeleton.hpp"
#include "mbk/io/pose_trial.hpp"

namespace mbk::cli {

[[nodiscard]] inline io::pose_trial read_pose_input(const std::filesystem::path& dir, const CameraSet& cams,
                                                    const skeleton& sk, int person) {
  io::pose_trial_options po;
  po.skel = sk;
  po.person = person;
  std::error_code ec;
  po.source = std::filesystem::is_directory(dir / "pose-associated", ec) || std::filesystem::is_directory(dir / "pose", ec)
                  ? io::pose_source::automatic
                  : io::pose_source::folder;
  io::pose_trial trial = io::read_pose_trial(dir, cams, po);
  for (const auto& note : trial.notes) std::cerr << "note: " << note << "\n";
  return trial;
}

}  // namespace mbk::cli
