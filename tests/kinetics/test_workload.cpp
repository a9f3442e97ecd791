// Workload outputs: REBA, RULA, the revised NIOSH lifting equation and the L5/S1 disc load.
#include <catch2/catch.hpp>

#include <cmath>

#include "mbk/workload/lumbar_load.hpp"
#include "mbk/workload/niosh_lifting.hpp"
#include "mbk/workload/reba.hpp"
#include "mbk/workload/rula.hpp"

using namespace mbk;
using namespace mbk::workload;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
// A table transcribed correctly is non-decreasing along each of its indices (a worse posture never
// lowers the score): a check that catches swapped rows and typos.
template <class Table>
bool non_decreasing_rows(const Table& t) {
  for (const auto& row : t)
    for (std::size_t j = 1; j < row.size(); ++j)
      if (row[j] < row[j - 1]) return false;
  for (std::size_t i = 1; i < t.size(); ++i)
    for (std::size_t j = 0; j < t[i].size(); ++j)
      if (t[i][j] < t[i - 1][j]) return false;
  return true;
}
}  // namespace

TEST_CASE("REBA tables are monotone in every body-part score") {
  for (const auto& neck : reba_tables::table_a) CHECK(non_decreasing_rows(neck));
  for (std::size_t t = 0; t < 5; ++t)
    for (std::size_t l = 0; l < 4; ++l) {
      CHECK(reba_tables::table_a[1][t][l] >= reba_tables::table_a[0][t][l]);
      CHECK(reba_tables::table_a[2][t][l] >= reba_tables::table_a[1][t][l]);
    }
  for (const auto& lower : reba_tables::table_b) CHECK(non_decreasing_rows(lower));
  CHECK(non_decreasing_rows(reba_tables::table_c));
  CHECK(reba_tables::table_c[11][11] == 12);
}

TEST_CASE("RULA tables are monotone in every body-part score") {
  for (const auto& upper : rula_tables::table_a) CHECK(non_decreasing_rows(upper));
  CHECK(non_decreasing_rows(rula_tables::table_c));
  // table_b columns interleave (trunk, legs): monotone along trunk for each legs score.
  for (const auto& row : rula_tables::table_b)
    for (std::size_t t = 1; t < 6; ++t)
      for (std::size_t l = 0; l < 2; ++l) CHECK(row[2 * t + l] >= row[2 * (t - 1) + l]);
}

TEST_CASE("REBA worked example: bending to lift a 12 kg box from the floor") {
  // Posture: trunk 70 deg flexed and twisted, neck 25 deg flexed, both feet down with knees 40 deg
  // flexed, upper arm 50 deg flexed, elbow 30 deg flexed, wrist 20 deg flexed; 12 kg load, fair
  // handles, large-range posture change. By the published ranges:
  //   trunk 4 + 1 (twist) = 5; neck 2; legs 1 + 1 (knees 30-60) = 2 -> table A [5][2][2] = 7;
  //   load > 10 kg: +2 -> score A 9;
  //   upper arm 3; lower arm 2; wrist 2 -> table B [2][3][2] = 5; fair coupling +1 -> score B 6;
  //   table C [9][6] = 10; activity +1 (rapid large changes) -> REBA 11, very high risk.
  reba_posture p;
  p.trunk_flexion = 70;
  p.trunk_twisted_or_side_bent = true;
  p.neck_flexion = 25;
  p.knee_flexion = 40;
  p.upper_arm_flexion = 50;
  p.elbow_flexion = 30;
  p.wrist_flexion = 20;
  const reba_body_scores s = reba_scores_from_posture(p);
  CHECK(s.trunk == 5);
  CHECK(s.neck == 2);
  CHECK(s.legs == 2);
  CHECK(s.upper_arm == 3);
  CHECK(s.lower_arm == 2);
  CHECK(s.wrist == 2);
  reba_task task;
  task.load_kg = 12;
  task.coupling = coupling::fair;
  task.rapid_changes = true;
  const reba_result r = reba(s, task);
  CHECK(r.table_a == 7);
  CHECK(r.score_a == 9);
  CHECK(r.table_b == 5);
  CHECK(r.score_b == 6);
  CHECK(r.table_c == 10);
  CHECK(r.score == 11);
  CHECK(r.action_level == 4);
  CHECK(reba_action_text(r.action_level) == "very high risk, implement change");
}

TEST_CASE("REBA: neutral standing is the minimum score, range boundaries go to the lower score") {
  const reba_result r = reba(reba_scores_from_posture(reba_posture{}), reba_task{});
  CHECK(r.score == 1);
  CHECK(r.action_level == 0);
  reba_posture p;
  p.trunk_flexion = 20;  // boundary of "0-20": 2, not 3
  p.neck_flexion = -5;   // extension: 2
  p.upper_arm_flexion = -25;  // extension beyond 20: 2
  p.elbow_flexion = 100;  // 60-100: 1
  p.wrist_flexion = -15;  // 15 extension: 1
  p.knee_flexion = 70;
  p.sitting = true;       // knees do not count when sitting
  const auto s = reba_scores_from_posture(p);
  CHECK(s.trunk == 2);
  CHECK(s.neck == 2);
  CHECK(s.upper_arm == 2);
  CHECK(s.lower_arm == 1);
  CHECK(s.wrist == 1);
  CHECK(s.legs == 1);
  CHECK(reba_load_score(4.99, false) == 0);
  CHECK(reba_load_score(5, false) == 1);
  CHECK(reba_load_score(10, true) == 2);
  CHECK(reba_load_score(10.5, true) == 3);
  CHECK_THROWS_AS(reba(reba_body_scores{6, 1, 1, 1, 1, 1}, reba_task{}), mbk::invalid_argument);
  CHECK_THROWS_AS(reba_load_score(std::nan(""), false), mbk::invalid_argument);
}

TEST_CASE("RULA worked example: a seated assembly task") {
  // Upper arm 50 deg flexed and abducted; elbow 110 deg, reaching across the midline; wrist 10 deg
  // extended and deviated, twisted near the end of range; neck 15 deg; trunk 10 deg; feet
  // supported; 3 kg held statically, static arm posture. By the published ranges:
  //   upper arm 3 + 1 = 4; lower arm 2 + 1 = 3; wrist 2 + 1 = 3; twist 2 -> table A [4][3][3][2] = 5;
  //   muscle +1, force (2-10 kg static) +2 -> score C 8;
  //   neck 2; trunk 2; legs 1 -> table B [2][2][1] = 2; force +2 -> score D 4;
  //   table C [8][4] = 7 -> action level 4.
  rula_posture p;
  p.upper_arm_flexion = 50;
  p.upper_arm_abducted = true;
  p.elbow_flexion = 110;
  p.arm_across_midline_or_out_to_side = true;
  p.wrist_flexion = -10;
  p.wrist_deviated = true;
  p.wrist_twist_near_end_of_range = true;
  p.neck_flexion = 15;
  p.trunk_flexion = 10;
  const auto s = rula_scores_from_posture(p);
  CHECK(s.upper_arm == 4);
  CHECK(s.lower_arm == 3);
  CHECK(s.wrist == 3);
  CHECK(s.wrist_twist == 2);
  CHECK(s.neck == 2);
  CHECK(s.trunk == 2);
  CHECK(s.legs == 1);
  rula_task task;
  task.load_kg = 3;
  task.pattern = rula_load_pattern::static_or_repeated;
  task.arm_muscle_use = true;
  const auto r = rula(s, task);
  CHECK(r.table_a == 5);
  CHECK(r.score_c == 8);
  CHECK(r.table_b == 2);
  CHECK(r.score_d == 4);
  CHECK(r.score == 7);
  CHECK(r.action_level == 4);
  // Neutral posture, no load: grand score 1, acceptable.
  const auto neutral = rula(rula_scores_from_posture(rula_posture{}), rula_task{});
  CHECK(neutral.score == 1);
  CHECK(neutral.action_level == 1);
  CHECK(rula_force_score(1.9, rula_load_pattern::static_or_repeated) == 0);
  CHECK(rula_force_score(12, rula_load_pattern::intermittent) == 3);
  CHECK(rula_force_score(0.5, rula_load_pattern::shock) == 3);
  rula_posture ext;
  ext.neck_flexion = -3;
  CHECK(rula_scores_from_posture(ext).neck == 4);
}

TEST_CASE("NIOSH lifting equation: the ideal lift gives RWL = LC = 23 kg") {
  const auto r = niosh_lifting_equation(lift_task{}, 23.0);
  CHECK_THAT(r.rwl_kg, WithinRel(23.0, 1e-12));
  CHECK_THAT(r.li, WithinRel(1.0, 1e-12));
}

TEST_CASE("NIOSH lifting equation: multipliers and a worked lift") {
  // H = 40 cm, V = 30 cm, D = 60 cm, A = 30 deg, 3 lifts / min for 1-2 h, fair coupling, 15 kg:
  //   HM = 25/40 = 0.625; VM = 1 - 0.003 x 45 = 0.865; DM = 0.82 + 4.5/60 = 0.895;
  //   AM = 1 - 0.0032 x 30 = 0.904; FM (3/min, 1-2 h, V < 75) = 0.79; CM (fair, V < 75) = 0.95;
  //   RWL = 23 x 0.625 x 0.865 x 0.895 x 0.904 x 0.79 x 0.95 = 7.7361... kg; LI = 15 / RWL.
  lift_task t{40, 30, 60, 30, 3, lift_duration::moderate_duration, coupling::fair};
  const auto r = niosh_lifting_equation(t, 15.0);
  CHECK_THAT(r.hm, WithinRel(0.625, 1e-12));
  CHECK_THAT(r.vm, WithinRel(0.865, 1e-12));
  CHECK_THAT(r.dm, WithinRel(0.895, 1e-12));
  CHECK_THAT(r.am, WithinRel(0.904, 1e-12));
  CHECK_THAT(r.fm, WithinRel(0.79, 1e-12));
  CHECK_THAT(r.cm, WithinRel(0.95, 1e-12));
  const double rwl = 23 * 0.625 * 0.865 * 0.895 * 0.904 * 0.79 * 0.95;
  CHECK_THAT(r.rwl_kg, WithinRel(rwl, 1e-12));
  CHECK_THAT(r.li, WithinRel(15.0 / rwl, 1e-12));
  // Out-of-range geometry zeroes the multipliers.
  CHECK(niosh_lifting_equation(lift_task{64, 75, 25, 0}, 10).hm == 0.0);
  CHECK(niosh_lifting_equation(lift_task{25, 176, 25, 0}, 10).vm == 0.0);
  CHECK(niosh_lifting_equation(lift_task{25, 75, 176, 0}, 10).dm == 0.0);
  CHECK(niosh_lifting_equation(lift_task{25, 75, 25, 136}, 10).am == 0.0);
  CHECK(std::isinf(niosh_lifting_equation(lift_task{64, 75, 25, 0}, 10).li));
  // Frequency table: rows at and between the tabulated frequencies, V >= 75 column, > 15 / min.
  CHECK(niosh_frequency_multiplier(0.1, lift_duration::short_duration, 30) == 1.00);
  CHECK(niosh_frequency_multiplier(2.5, lift_duration::short_duration, 30) == 0.88);
  CHECK(niosh_frequency_multiplier(9, lift_duration::long_duration, 30) == 0.00);
  CHECK(niosh_frequency_multiplier(9, lift_duration::long_duration, 80) == 0.15);
  CHECK(niosh_frequency_multiplier(15, lift_duration::short_duration, 80) == 0.28);
  CHECK(niosh_frequency_multiplier(16, lift_duration::short_duration, 80) == 0.00);
  CHECK_THROWS_AS(niosh_lifting_equation(lift_task{-1, 75, 25, 0}, 10), mbk::invalid_argument);
}

TEST_CASE("L5/S1 single-equivalent-muscle model: hand-computed compression and shear") {
  // Extensor moment 150 N m, joint force on the upper body 400 N along the spine and 120 N
  // anterior: muscle force 150 / 0.05 = 3000 N; compression 400 + 3000 = 3400 N, exactly the NIOSH
  // action limit (zone 1); AP shear 120 N.
  const auto r = lumbar_disc_load(Vector3d(120, 400, -10), Vector3d(0, 0, 150));
  CHECK_THAT(r.muscle_force, WithinRel(3000.0, 1e-12));
  CHECK_THAT(r.compression, WithinRel(3400.0, 1e-12));
  CHECK_THAT(r.shear_anteroposterior, WithinRel(120.0, 1e-12));
  CHECK_THAT(r.shear_lateral, WithinRel(-10.0, 1e-12));
  CHECK(r.niosh_zone == 1);
  // Abdominal pressure (Chaffin): P = 1e-4 (43 - 0.36 x 60) 150^1.8 mmHg, F_A = P x 133.322 Pa x
  // 0.0465 m^2, muscle (150 - 0.11 F_A) / 0.05, compression 400 + muscle - F_A.
  lumbar_model m;
  m.abdominal_pressure = abdominal_pressure_model::chaffin;
  const auto c = lumbar_disc_load(Vector3d(120, 400, 0), Vector3d(0, 0, 150), m, 60.0);
  const double P = 1e-4 * (43 - 0.36 * 60) * std::pow(150.0, 1.8), FA = P * 133.322 * 0.0465;
  CHECK_THAT(c.abdominal_pressure, WithinRel(P, 1e-12));
  CHECK_THAT(c.abdominal_force, WithinRel(FA, 1e-12));
  CHECK_THAT(c.compression, WithinRel(400 + (150 - 0.11 * FA) / 0.05 - FA, 1e-12));
  CHECK(c.compression < r.compression);
  // A flexor moment is not carried by the extensor: no muscle force, reported as unbalanced.
  const auto f = lumbar_disc_load(Vector3d(0, 300, 0), Vector3d(0, 0, -20));
  CHECK(f.muscle_force == 0.0);
  CHECK_THAT(f.unbalanced_flexor_moment, WithinRel(20.0, 1e-12));
  CHECK(f.niosh_zone == 0);
  // 310 / 0.05 + 300 = 6500 N > 6400 N; 300 N m gives 6300 N, still zone 1.
  CHECK(lumbar_disc_load(Vector3d(0, 300, 0), Vector3d(0, 0, 310)).niosh_zone == 2);
  CHECK(lumbar_disc_load(Vector3d(0, 300, 0), Vector3d(0, 0, 300)).niosh_zone == 1);
  // Missing data stays missing.
  const auto n = lumbar_disc_load(Vector3d(0, std::nan(""), 0), Vector3d(0, 0, 100));
  CHECK(std::isnan(n.compression));
  CHECK(n.niosh_zone == -1);
}
