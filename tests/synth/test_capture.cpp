// Synthetic capture: physical consistency of the generated subject and views (feet on the floor,
// the subject in every image, pixels = projections of the ground truth, plausible occlusion),
// masks containing the visible keypoints, and determinism for a seed.
#include <catch2/catch.hpp>

#include <cmath>

#include "mbk/synth/capture.hpp"

namespace {
mbk::synth::capture_options short_capture(mbk::synth::task t) {
  mbk::synth::capture_options o;
  o.activity = t;
  o.duration = mbk::synth::task_period(t);  // one cycle
  o.fps = 10;
  return o;
}
}  // namespace

TEST_CASE("synthetic subject: feet on the floor, never below it, for every task", "[synth][capture]") {
  for (auto t : {mbk::synth::task::walk, mbk::synth::task::lean, mbk::synth::task::bend, mbk::synth::task::squat}) {
    CAPTURE(mbk::synth::task_name(t));
    const auto o = short_capture(t);
    const auto sm = mbk::synth::animate_subject(o.subject, mbk::synth::task_motion(t, o.fps, o.duration), t != mbk::synth::task::walk);
    for (mbk::index_t f = 0; f < sm.q.rows(); ++f) {
      double lowest = 1e9;
      for (auto n : {"RHeel", "LHeel", "RBigToe", "LBigToe", "RSmallToe", "LSmallToe"})
        lowest = std::min(lowest, sm.marker(f, *sm.model.find_marker(n)).y());
      REQUIRE(std::abs(lowest) < 1e-9);
      // Every marker is above the floor (nothing sinks into it).
      for (mbk::index_t m = 0; m < sm.model.num_markers(); ++m) REQUIRE(sm.marker(f, m).y() > -1e-9);
    }
    // The head stays within a plausible height band: in place, at most the stature; walking, at
    // most 5 cm above it (the body's vertical excursion in gait, Winter 2009); and the squat's
    // lowest head height is still above half of it.
    double head_max = 0, head_min = 9;
    for (mbk::index_t f = 0; f < sm.q.rows(); ++f) {
      const double h = sm.marker(f, *sm.model.find_marker("Head")).y();
      head_max = std::max(head_max, h);
      head_min = std::min(head_min, h);
    }
    CHECK(head_max <= o.subject.stature + (t == mbk::synth::task::walk ? 0.05 : 1e-6));
    CHECK(head_min > 0.5 * o.subject.stature);
  }
}

TEST_CASE("synthetic tasks: flat feet and a tilting pelvis (lumbopelvic rhythm) in the tasks done in place", "[synth][capture]") {
  // Postures people adopt: the heels and the big toes stay on the floor throughout, and the
  // trunk's inclination is shared between the pelvis and the lumbar spine (lumbar share larger
  // early in the descent than at full depth), so the ground truth has a moving pelvis_tilt.
  for (auto t : {mbk::synth::task::lean, mbk::synth::task::bend, mbk::synth::task::squat, mbk::synth::task::lift}) {
    CAPTURE(mbk::synth::task_name(t));
    auto o = short_capture(t);
    o.fps = 30;
    const auto motion = mbk::synth::task_motion(t, o.fps, o.duration);
    const auto sm = mbk::synth::animate_subject(o.subject, motion, true);
    for (mbk::index_t f = 0; f < sm.q.rows(); ++f)
      for (auto n : {"RHeel", "LHeel", "RBigToe", "LBigToe"}) {
        CAPTURE(f, n);
        REQUIRE(sm.marker(f, *sm.model.find_marker(n)).y() < 0.005);
      }
    const auto tilt = *motion.column_index("pelvis_tilt"), lumbar = *motion.column_index("lumbar_extension");
    double deepest_tilt = 0;
    mbk::index_t deepest = 0;
    for (mbk::index_t f = 0; f < motion.rows(); ++f)
      if (motion.values()(f, tilt) < deepest_tilt) deepest_tilt = motion.values()(f, tilt), deepest = f;
    CHECK(deepest_tilt < -15.0);  // anterior tilt at full depth
    // Early in the first descent (the first frame a fifth of the way down) the lumbar spine has
    // the larger share; at full depth the pelvis has at least half of it in the bend.
    const double trunk_full = motion.values()(deepest, tilt) + motion.values()(deepest, lumbar);
    for (mbk::index_t f = 0; f < deepest; ++f) {
      const double trunk = motion.values()(f, tilt) + motion.values()(f, lumbar);
      if (trunk < 0.2 * trunk_full) {
        CHECK(motion.values()(f, lumbar) / trunk > motion.values()(deepest, lumbar) / trunk_full);
        break;
      }
    }
    if (t == mbk::synth::task::bend) CHECK(motion.values()(deepest, tilt) / trunk_full >= 0.5);
  }
}

TEST_CASE("synthetic capture: views are projections of the 3D ground truth, inside the images", "[synth][capture]") {
  auto o = short_capture(mbk::synth::task::lift);
  o.render_masks = false;
  const auto cap = mbk::synth::simulate_capture(o);
  REQUIRE(cap.keypoints3d.markers() == 25);
  long inside = 0, total = 0;
  for (mbk::index_t c = 0; c < 4; ++c)
    for (mbk::index_t f = 0; f < cap.keypoints3d.frames(); f += 5)
      for (mbk::index_t k = 0; k < 25; ++k) {
        const auto i = cap.views.index(c, f, k);
        const mbk::Vec2<double> q(cap.views.pixels[2 * i], cap.views.pixels[2 * i + 1]);
        const mbk::Vec3<double> X = mbk::zup_from_yup(cap.keypoints3d.frame(f).row(k).transpose().eval());
        REQUIRE((cap.cameras[std::size_t(c)].project(X) - q).norm() < 1e-9);
        inside += q.x() >= 0 && q.y() >= 0 && q.x() < 1920 && q.y() < 1080;
        ++total;
      }
  CHECK(inside == total);
}

TEST_CASE("synthetic capture: side cameras do not see the far side, the front camera sees the face",
          "[synth][capture]") {
  auto o = short_capture(mbk::synth::task::lean);
  o.render_masks = false;
  const auto cap = mbk::synth::simulate_capture(o);
  const auto rate = [&](mbk::index_t c, const char* name) {
    const auto k = *cap.keypoints3d.marker_index(name);
    double n = 0;
    for (mbk::index_t f = 0; f < cap.keypoints3d.frames(); ++f) n += cap.views.visible[cap.views.index(c, f, k)];
    return n / double(cap.keypoints3d.frames());
  };
  // cam03 is on the subject's left (-x world), cam04 on the right, cam01 in front, cam02 behind.
  CHECK(rate(2, "LKnee") > 0.9);
  CHECK(rate(2, "RHip") < 0.5);
  CHECK(rate(3, "RKnee") > 0.9);
  CHECK(rate(3, "LHip") < 0.5);
  CHECK(rate(0, "Nose") > 0.9);
  CHECK(rate(1, "Nose") < 0.1);
}

TEST_CASE("synthetic capture: masks hold the visible keypoints, same seed, same capture", "[synth][capture]") {
  auto o = short_capture(mbk::synth::task::bend);
  o.duration = 2.0;  // the box is picked up at 1.5 s
  long visible = 0, on_mask = 0;
  std::vector<std::vector<std::uint8_t>> first_masks;
  const auto cap = mbk::synth::simulate_capture(o, [&](mbk::index_t c, mbk::index_t f, const mbk::gray_image& m) {
    first_masks.push_back(m.pixels());
    (void)c;
    (void)f;
  });
  // Re-run and check the masks against the views of that run.
  std::size_t n = 0;
  const auto again = mbk::synth::simulate_capture(o, [&](mbk::index_t c, mbk::index_t f, const mbk::gray_image& m) {
    REQUIRE(m.pixels() == first_masks[n++]);
    for (mbk::index_t k = 0; k < 25; ++k) {
      const auto i = cap.views.index(c, f, k);
      if (!cap.views.visible[i]) continue;
      ++visible;
      on_mask += m(mbk::index_t(std::lround(cap.views.pixels[2 * i])), mbk::index_t(std::lround(cap.views.pixels[2 * i + 1]))) == 255;
    }
  });
  CHECK(n == first_masks.size());
  CHECK(visible > 0);
  // A visible keypoint is a point of the subject not hidden by the box: inside its silhouette
  // (toes and heels sit on the capsule surface, so allow a few on the outline).
  CHECK(double(on_mask) / double(visible) > 0.97);
  CHECK(std::equal(cap.detections.data().begin(), cap.detections.data().end(), again.detections.data().begin(),
                   [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }));
  REQUIRE_FALSE(cap.box.centre.empty());
}
