#pragma once
// A ChArUco calibration board: a checkerboard whose white squares carry ArUco markers, so that
// each inner corner is identified and a partly visible (occluded, cut by the image border) board
// still gives usable corners. No OpenCV here: the geometry and the dictionary names are what the
// CLI and the file formats need; detection is mbk/opencv/charuco_detection.hpp.
//
// The board has `squares_x` x `squares_y` squares (not inner corners) of side `square`, with
// markers of side `marker` (< square) from the predefined dictionary `dictionary`. Its
// (squares_x - 1) x (squares_y - 1) inner corners are numbered row by row, as OpenCV's
// CharucoBoard numbers them: corner id = y (squares_x - 1) + x sits at ((x + 1) s, (y + 1) s, 0)
// in the board frame (OpenCV's chessboardCorners).
//
// On the ground. The inner corners form a checkerboard (inner_chessboard()) whose corner i is
// ChArUco corner id i, shifted by (s, s, 0); a ChArUco board lying face up defines the world frame
// as that checkerboard does (chessboard.hpp): origin at corner 0, X along the first row, Z or Y
// up. Unlike a checkerboard, the ids fix the origin whatever the camera's view, partial or turned.

#include <array>
#include <span>
#include <string>
#include <string_view>

#include "mbk/calibration/chessboard.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk::calibration {

/// OpenCV's predefined ArUco dictionaries, in the order of cv::aruco::PREDEFINED_DICTIONARY_NAME
/// (the index is the enum value).
inline constexpr std::array<std::string_view, 21> aruco_dictionary_names{
    "DICT_4X4_50",     "DICT_4X4_100",       "DICT_4X4_250",       "DICT_4X4_1000",       "DICT_5X5_50",
    "DICT_5X5_100",    "DICT_5X5_250",       "DICT_5X5_1000",      "DICT_6X6_50",         "DICT_6X6_100",
    "DICT_6X6_250",    "DICT_6X6_1000",      "DICT_7X7_50",        "DICT_7X7_100",        "DICT_7X7_250",
    "DICT_7X7_1000",   "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10",
    "DICT_APRILTAG_36h11"};

/// Number of markers in each dictionary of aruco_dictionary_names.
inline constexpr std::array<int, 21> aruco_dictionary_sizes{50, 100, 250, 1000, 50, 100, 250, 1000, 50,  100, 250,
                                                            1000, 50, 100, 250, 1000, 1024, 30, 35, 2320, 587};

/// "DICT_4X4_50, DICT_4X4_100, ..." for error messages.
[[nodiscard]] inline std::string aruco_dictionary_list() {
  std::string s;
  for (std::string_view n : aruco_dictionary_names) (s += s.empty() ? "" : ", ") += n;
  return s;
}

/// Index of `name` in aruco_dictionary_names (the OpenCV enum value); throws mbk::invalid_argument
/// naming the valid dictionaries when it is unknown.
[[nodiscard]] inline int aruco_dictionary_id(std::string_view name) {
  for (std::size_t i = 0; i < aruco_dictionary_names.size(); ++i)
    if (aruco_dictionary_names[i] == name) return static_cast<int>(i);
  throw_invalid_argument("dictionary", std::string(name), "one of " + aruco_dictionary_list());
}

struct charuco_board {
  int squares_x = 0;    ///< squares along a row
  int squares_y = 0;    ///< squares down a column
  double square = 0.0;  ///< side of a square, metres
  double marker = 0.0;  ///< side of a marker, metres (< square)
  std::string dictionary = "DICT_4X4_50";

  /// Throws mbk::invalid_argument unless the board has at least 3 x 3 squares (2 x 2 inner
  /// corners), 0 < marker < square, a known dictionary, and enough markers in it for the
  /// board's white squares.
  void validate() const {
    MBK_EXPECTS(squares_x >= 3 && squares_y >= 3, "board", std::to_string(squares_x) + "x" + std::to_string(squares_y),
                "expected at least 3x3 squares");
    MBK_EXPECTS(square > 0 && square < 1e6, "square", square, "expected a positive square size in metres");
    MBK_EXPECTS(marker > 0 && marker < square, "marker", marker, "expected a marker size in metres, below the square size");
    const int id = aruco_dictionary_id(dictionary);
    MBK_EXPECTS(markers() <= aruco_dictionary_sizes[static_cast<std::size_t>(id)], "board",
                std::to_string(squares_x) + "x" + std::to_string(squares_y),
                "at most " + std::to_string(aruco_dictionary_sizes[static_cast<std::size_t>(id)]) + " markers for " +
                    dictionary + " (the board needs " + std::to_string(markers()) + ")");
  }

  [[nodiscard]] index_t corners() const noexcept { return index_t{squares_x - 1} * index_t{squares_y - 1}; }
  /// Markers on the board: one per white square, half the squares rounded down.
  [[nodiscard]] int markers() const noexcept { return squares_x * squares_y / 2; }

  /// Board-frame position of inner corner `id` (see the header comment).
  [[nodiscard]] Vec3<double> corner_point(int id) const {
    MBK_EXPECTS(id >= 0 && id < corners(), "corner id", id, "expected 0 .. " + std::to_string(corners() - 1));
    return {double(id % (squares_x - 1) + 1) * square, double(id / (squares_x - 1) + 1) * square, 0.0};
  }

  /// The checkerboard of the inner corners (see the header comment).
  [[nodiscard]] chessboard inner_chessboard() const noexcept { return {squares_x - 1, squares_y - 1, square}; }

  /// World-frame positions of corners `ids` (one row each) of the board lying face up on the
  /// ground: inner_chessboard()'s world points of the same corners.
  [[nodiscard]] RowsX3<double> world_points(std::span<const int> ids, up_axis up) const {
    const Mat3<double> R = chessboard::board_to_world(up);
    const Vec3<double> origin(square, square, 0.0);  // corner 0 in the ChArUco board frame
    RowsX3<double> W(static_cast<index_t>(ids.size()), 3);
    for (std::size_t k = 0; k < ids.size(); ++k) W.row(static_cast<index_t>(k)) = (R * (corner_point(ids[k]) - origin)).transpose();
    return W;
  }
};

}  // namespace mbk::calibration
