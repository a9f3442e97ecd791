// JSON reader, OpenPose files and Pose2Sim trial folders: the JSON grammar (checked against
// nlohmann_json on random documents), the people/keypoint rules, camera-folder matching, missing
// frames as NaN, and a parse_error with the file and JSON path for every malformed input.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "formats_support.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/camera_matching.hpp"
#include "mbk/io/json_reader.hpp"
#include "mbk/io/mask_trial.hpp"
#include "mbk/io/openpose.hpp"
#include "mbk/io/pose_trial.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using mbk::io::json_reader;
using mbk::test::parse_failure;

namespace {

/// Every number of a document in reading order, walked with json_reader (skip-free).
void collect_numbers(json_reader& j, std::vector<double>& out) {
  std::string key;
  switch (j.peek()) {
    case json_reader::kind::object:
      j.begin_object();
      while (j.next_member(key)) collect_numbers(j, out);
      break;
    case json_reader::kind::array:
      j.begin_array();
      while (j.next_element()) collect_numbers(j, out);
      break;
    case json_reader::kind::number: out.push_back(j.number()); break;
    case json_reader::kind::string: (void)j.string(); break;
    case json_reader::kind::boolean: (void)j.boolean(); break;
    case json_reader::kind::null: j.null(); break;
  }
}

void collect_numbers(const nlohmann::json& v, std::vector<double>& out) {
  if (v.is_number()) out.push_back(v.get<double>());
  if (v.is_structured())  // objects iterate in key order, the order dump() writes them in
    for (const auto& e : v) collect_numbers(e, out);
}

nlohmann::json random_json(std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> pick(0, depth > 4 ? 3 : 5);
  switch (pick(rng)) {
    case 0: return std::uniform_real_distribution<double>(-1e6, 1e6)(rng) * std::pow(10.0, std::uniform_int_distribution<int>(-20, 20)(rng));
    case 1: return static_cast<long long>(rng() % 100000) - 50000;
    case 2: return std::string("s\"\\/\t\u00e9\u20ac") + std::to_string(rng() % 100);
    case 3: return rng() % 3 == 0 ? nlohmann::json(nullptr) : nlohmann::json(rng() % 2 == 0);
    case 4: {
      nlohmann::json a = nlohmann::json::array();
      for (int i = 0, n = static_cast<int>(rng() % 5); i < n; ++i) a.push_back(random_json(rng, depth + 1));
      return a;
    }
    default: {
      nlohmann::json o = nlohmann::json::object();
      for (int i = 0, n = static_cast<int>(rng() % 5); i < n; ++i) o["k" + std::to_string(i)] = random_json(rng, depth + 1);
      return o;
    }
  }
}

std::string person(const std::vector<double>& values) {
  std::string s = "{\"person_id\":[-1],\"pose_keypoints_2d\":[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? "," : "") + mbk::io::format_double(values[i]);
  return s + "],\"face_keypoints_2d\":[]}";
}

/// COCO-17 keypoints of one person: k-th keypoint at (base + k, base + 100 + k) with confidence 0.5.
std::vector<double> coco_person(double base) {
  std::vector<double> v;
  for (int k = 0; k < 17; ++k) v.insert(v.end(), {base + k, base + 100 + k, 0.5});
  return v;
}

void write_text(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

mbk::CameraSet cameras_named(const std::vector<std::string>& names) {
  mbk::CameraSet cams;
  for (const auto& n : names) cams.add(mbk::Camera(n, {1920, 1080}, {1500, 1500, 960, 540, 0}, {}, {0, 0, 0}, {0, 0, 3}));
  return cams;
}

}  // namespace

TEST_CASE("json_reader reads random documents as nlohmann_json does", "[json][property]") {
  const auto seed = GENERATE(take(40, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const nlohmann::json doc = random_json(rng, 0);
  for (int indent : {-1, 2}) {
    const std::string text = doc.dump(indent);
    CAPTURE(text);
    std::vector<double> ours, theirs;
    json_reader j(text, "random.json");
    collect_numbers(j, ours);
    j.end();
    collect_numbers(doc, theirs);
    CHECK(ours == theirs);
    json_reader skip(text, "random.json");  // skipping validates the same document
    skip.skip_value();
    skip.end();
  }
}

TEST_CASE("json_reader decodes escapes and rejects what RFC 8259 forbids", "[json][bad-input]") {
  json_reader j(R"(["a\"b\\c\/\n\u00e9\ud83d\ude00"])", "s.json");
  j.begin_array();
  REQUIRE(j.next_element());
  CHECK(j.string() == "a\"b\\c/\n\xC3\xA9\xF0\x9F\x98\x80");
  json_reader raw("\"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\"", "utf8.json");  // raw UTF-8 passes through
  CHECK(raw.string() == "\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"[1,]", "trailing comma"},
      {"{\"a\":1,}", "expected a member name after ','"},
      {"[01]", "leading zero"},
      {"[1.]", "digits after '.'"},
      {"[.5]", "unexpected character '.'"},
      {"[+1]", "unexpected character '+'"},
      {"[NaN]", "unexpected character 'N'"},
      {"[1e]", "digits in the exponent"},
      {"[\"abc]", "unterminated string"},
      {"[\"a\tb\"]", "control character"},
      {"[\"\\x\"]", "invalid escape"},
      {"[\"\\ud800\"]", "unpaired UTF-16 surrogate"},
      {"[\"\xC3\"]", "invalid UTF-8"},          // truncated sequence
      {"[\"\xC0\xAF\"]", "invalid UTF-8"},      // overlong '/'
      {"[\"\xED\xA0\x80\"]", "invalid UTF-8"},  // encoded surrogate
      {"[\"\xF4\x90\x80\x80\"]", "invalid UTF-8"},  // above U+10FFFF
      {"[\"\\u12G4\"]", "invalid hex digit"},
      {"[1 2]", "expected ',' or ']'"},
      {"{\"a\" 1}", "expected ':'"},
      {"{a:1}", "member name in double quotes"},
      {"[tru]", "expected true or false"},
      {"[1] x", "after the end of the document"},
      {"", "unexpected end of document"},
      {"[1,", "unexpected end of document"},
      {std::string(300, '[') + std::string(300, ']'), "nesting deeper than 256"},
  };
  for (const auto& [text, message] : bad) {
    CAPTURE(text);
    const auto e = parse_failure([&] {
      json_reader r(text, "bad.json");
      r.skip_value();
      r.end();
    });
    CHECK(e.file() == "bad.json");
    CHECK_THAT(e.message(), Catch::Contains(message));
  }
  // Skipping accepts any number the grammar allows; reading one needs it to fit a double.
  const auto range = parse_failure([] {
    json_reader r("[1e999]", "big.json");
    r.begin_array();
    (void)r.next_element();
    (void)r.number();
  });
  CHECK_THAT(range.message(), Catch::Contains("out of the range of a double"));
  CHECK(range.field() == "[0]");
  // The error names the line and JSON path of the offending value.
  const auto e = parse_failure([] {
    json_reader r("{\"people\": [\n {\"x\": [1, 2,\n -]}]}", "p.json");
    r.skip_value();
  });
  CHECK(e.line() == 3);
  CHECK(e.field() == "people[0].x[2]");
}

TEST_CASE("OpenPose files: several people, no people, and {} as nobody", "[openpose]") {
  const auto a = coco_person(10), b = coco_person(500);
  const auto f = mbk::io::parse_openpose("{\"version\":1.3,\"people\":[" + person(a) + "," + person(b) + "]}", "two.json",
                                         mbk::coco_17);
  REQUIRE(f.people() == 2);
  CHECK(f.keypoints == 17);
  CHECK(std::equal(a.begin(), a.end(), f.person(0).begin()));
  CHECK(std::equal(b.begin(), b.end(), f.person(1).begin()));
  CHECK(mbk::io::parse_openpose("{\"version\":1.3,\"people\":[]}", "none.json", mbk::coco_17).people() == 0);
  const auto empty = mbk::io::parse_openpose("{\"people\":[{}]}", "empty.json", mbk::coco_17);
  REQUIRE(empty.people() == 1);
  CHECK_FALSE(empty.has_pose[0]);
  CHECK(std::isnan(empty.person(0)[0]));
}

TEST_CASE("malformed OpenPose files raise parse_error with the JSON path", "[openpose][bad-input]") {
  const std::string good = person(coco_person(1));
  struct bad_case {
    std::string text, field, message;
  };
  const std::vector<bad_case> cases = {
      {"{\"people\":[" + good + ",{\"pose_keypoints_2d\":[1,2,3]}]}", "people[1].pose_keypoints_2d",
       "expected 3 x 17 = 51 numbers (x, y, confidence of each coco_17 keypoint), found 3"},
      {"{\"people\":[{\"pose_keypoints_2d\":[1,2,null]}]}", "people[0].pose_keypoints_2d[2]", "expected a number"},
      {"{\"version\":1.3}", "people", "missing"},
      {"{\"people\":{}}", "people", "expected an array of people"},
      {"{\"people\":[[1,2]]}", "people[0]", "expected a person object"},
      {"{\"people\":[],\"people\":[]}", "people", "given twice"},
      {"{\"people\":[" + good.substr(0, good.size() - 1) + ",\"pose_keypoints_2d\":[]}]}", "people[0].pose_keypoints_2d",
       "given twice"},
      {"[1,2,3]", "", "expected a JSON object"},
      {"{\"people\":[" + good + "]", "people", "unexpected end of document"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.text);
    const auto e = parse_failure([&] { (void)mbk::io::parse_openpose(c.text, "f.json", mbk::coco_17); });
    CHECK(e.file() == "f.json");
    CHECK(e.field() == c.field);
    CHECK_THAT(e.message(), Catch::Contains(c.message));
  }
}

TEST_CASE("match_camera_folders: exact, normalized, numbers, then natural order", "[openpose][cameras]") {
  using mbk::io::camera_match_rule;
  auto match = [](std::vector<std::string> cams, std::vector<std::string> folders) {
    return mbk::io::match_camera_folders(cams, folders);
  };
  auto m = match({"cam_02", "cam_01"}, {"cam_01_json", "cam_02_json"});
  REQUIRE(m);
  CHECK(m->rule == camera_match_rule::exact);
  CHECK(m->folder_of == std::vector<std::size_t>{1, 0});
  m = match({"cam_01", "cam_02", "cam_10"}, {"cam10_json", "cam01_json", "cam02_json", "extra"});
  REQUIRE(m);  // Pose2Sim's demo: cam01_json vs calibration cam_01
  CHECK(m->rule == camera_match_rule::normalized);
  CHECK(m->folder_of == std::vector<std::size_t>{1, 2, 0});
  CHECK(m->unused_folders == std::vector<std::size_t>{3});
  m = match({"camera_1", "camera_2"}, {"vid02_json", "vid01_json"});
  REQUIRE(m);
  CHECK(m->rule == camera_match_rule::number);
  CHECK(m->folder_of == std::vector<std::size_t>{1, 0});
  m = match({"left", "right"}, {"b_json", "a_json"});
  REQUIRE(m);  // nothing in common: calibration order against natural folder order
  CHECK(m->rule == camera_match_rule::natural_order);
  CHECK(m->folder_of == std::vector<std::size_t>{1, 0});
  CHECK_FALSE(match({"cam_01", "cam_02", "cam_03"}, {"cam01_json", "cam02_json"}));  // a camera without folder
  m = match({"c1", "c2"}, {"x1_json", "y1_json"});  // numbers collide: not by number, by order
  REQUIRE(m);
  CHECK(m->rule == camera_match_rule::natural_order);
}

TEST_CASE("a synthetic trial: missing frames are NaN, cameras matched to the calibration", "[openpose][trial]") {
  const fs::path trial = mbk::test::temp_dir("trial");
  // Three cameras; cam02 lacks frame 1; cam03 starts at frame 1; cam01 has two people in frame 2.
  for (int c = 1; c <= 3; ++c) {
    for (int f = 0; f < 3; ++f) {
      if ((c == 2 && f == 1) || (c == 3 && f == 0)) continue;
      std::string people = person(coco_person(100 * c + f));
      if (c == 1 && f == 2) people += "," + person(coco_person(9000));
      if (c == 3 && f == 2) people = "{}";
      char name[64];
      std::snprintf(name, sizeof name, "pose/cam%02d_json/cam%02d.%04d.json", c, c, f);
      write_text(trial / name, "{\"version\":1.3,\"people\":[" + people + "]}");
    }
  }
  mbk::io::pose_trial_options opt;
  opt.skel = mbk::coco_17;
  const auto cams = cameras_named({"cam_03", "cam_01", "cam_02"});
  const mbk::io::pose_trial t = mbk::io::read_pose_trial(trial, cams, opt);
  const auto& kp = t.keypoints;
  CHECK(t.pose_folder == trial / "pose");
  CHECK(t.matching == mbk::io::camera_match_rule::normalized);
  CHECK(kp.camera_names() == std::vector<std::string>{"cam_03", "cam_01", "cam_02"});
  CHECK(kp.frames() == 3);
  CHECK(kp.keypoints() == 17);
  CHECK(kp.keypoint_names()[5] == "LShoulder");
  CHECK(t.first_frame == 0);
  CHECK(kp.at(1, 2, 4).x() == 100 + 2 + 4);  // cam01 frame 2, person 0, keypoint 4
  CHECK(kp.at(1, 2, 4).y() == 200 + 2 + 4);
  CHECK(kp.at(2, 0, 0).x() == 200);
  CHECK_FALSE(kp.present(2, 1, 0));  // cam02 frame 1: no file
  CHECK_FALSE(kp.present(0, 0, 3));  // cam03 frame 0: no file
  CHECK_FALSE(kp.present(0, 2, 3));  // cam03 frame 2: {}
  CHECK(kp.at(0, 1, 16).z() == 0.5);
  CHECK(t.notes.size() == 2);  // cam02 and cam03 each miss a frame
  SECTION("plain system calls instead of io_uring read the same trial") {
    opt.io = mbk::io::batch_io::syscalls;
    const auto plain = mbk::io::read_pose_trial(trial, cams, opt);
    CHECK(plain.keypoints.data().size() == kp.data().size());
    CHECK(std::equal(kp.data().begin(), kp.data().end(), plain.keypoints.data().begin(),
                     [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }));
    CHECK(plain.notes == t.notes);
  }
  SECTION("choosing person 1 reads the second person, missing elsewhere") {
    opt.person = 1;
    const auto p1 = mbk::io::read_pose_trial(trial, cams, opt).keypoints;
    CHECK(p1.at(1, 2, 0).x() == 9000);
    CHECK_FALSE(p1.present(1, 0, 0));
  }
  SECTION("a frame range") {
    opt.first_frame = 1;
    opt.last_frame = 1;
    const auto r = mbk::io::read_pose_trial(trial, cams, opt);
    CHECK(r.first_frame == 1);
    CHECK(r.keypoints.frames() == 1);
    CHECK(r.keypoints.at(0, 0, 0).x() == 301);
  }
  SECTION("without a calibration, folders in natural order") {
    const auto r = mbk::io::read_pose_trial(trial, opt);
    CHECK(r.keypoints.camera_names() == std::vector<std::string>{"cam01", "cam02", "cam03"});
    CHECK_FALSE(r.matching.has_value());
  }
  SECTION("calibration names unrelated to the folders: natural order, and said so") {
    const auto r = mbk::io::read_pose_trial(trial, cameras_named({"left", "middle", "right"}), opt);
    CHECK(r.matching == mbk::io::camera_match_rule::natural_order);
    CHECK_THAT(r.notes.front(), Catch::Contains("natural sort order"));
    CHECK(r.keypoints.at(0, 0, 0).x() == 100);  // "left" took cam01_json
  }
  SECTION("pose-associated/ is preferred when it exists") {
    write_text(trial / "pose-associated/cam01_json/cam01.0000.json", "{\"people\":[" + person(coco_person(7)) + "]}");
    const auto r = mbk::io::read_pose_trial(trial, opt);
    CHECK(r.pose_folder == trial / "pose-associated");
    CHECK(r.keypoints.cameras() == 1);
    opt.source = mbk::io::pose_source::raw;
    CHECK(mbk::io::read_pose_trial(trial, opt).keypoints.cameras() == 3);
  }
  fs::remove_all(trial);
}

TEST_CASE("malformed trials raise parse_error naming the folder or file", "[openpose][trial][bad-input]") {
  const fs::path trial = mbk::test::temp_dir("trial");
  mbk::io::pose_trial_options opt;
  opt.skel = mbk::coco_17;
  const std::string one = "{\"people\":[" + person(coco_person(1)) + "]}";
  write_text(trial / "pose/cam01_json/cam01.0000.json", one);
  write_text(trial / "pose/cam02_json/cam02.0000.json", one);
  SECTION("a missing camera folder") {
    const auto e = parse_failure([&] { (void)mbk::io::read_pose_trial(trial, cameras_named({"cam_01", "cam_02", "cam_03"}), opt); });
    CHECK(e.file() == (trial / "pose").string());
    CHECK(e.field() == "cam_03");
    CHECK_THAT(e.message(), Catch::Contains("missing camera folder") && Catch::Contains("cam01_json, cam02_json"));
  }
  SECTION("no pose folder at all") {
    CHECK_THAT(parse_failure([&] { (void)mbk::io::read_pose_trial(trial / "pose" / "cam01_json", opt); }).message(),
               Catch::Contains("no pose-associated/ or pose/ folder"));
    opt.source = mbk::io::pose_source::associated;
    CHECK_THAT(parse_failure([&] { (void)mbk::io::read_pose_trial(trial, opt); }).message(),
               Catch::Contains("missing pose-associated folder"));
  }
  SECTION("a keypoint array of the wrong length names the file and the JSON path") {
    write_text(trial / "pose/cam02_json/cam02.0001.json", "{\"people\":[{\"pose_keypoints_2d\":[1,2,3,4]}]}");
    const auto e = parse_failure([&] { (void)mbk::io::read_pose_trial(trial, opt); });
    CHECK(e.file() == (trial / "pose/cam02_json/cam02.0001.json").string());
    CHECK(e.field() == "people[0].pose_keypoints_2d");
    CHECK_THAT(e.message(), Catch::Contains("found 4"));
  }
  SECTION("two files with one frame number") {
    write_text(trial / "pose/cam01_json/cam01_000000000000_keypoints.json", one);
    CHECK_THAT(parse_failure([&] { (void)mbk::io::read_pose_trial(trial, opt); }).message(),
               Catch::Contains("same frame number 0"));
  }
  SECTION("a file name without a frame number") {
    write_text(trial / "pose/cam01_json/last.json", one);
    CHECK_THAT(parse_failure([&] { (void)mbk::io::read_pose_trial(trial, opt); }).message(),
               Catch::Contains("expected a frame number in the file name"));
  }
  SECTION("frame numbers absurdly far apart") {
    write_text(trial / "pose/cam01_json/cam01.999999999.json", one);
    CHECK_THAT(parse_failure([&] { (void)mbk::io::read_pose_trial(trial, opt); }).message(),
               Catch::Contains("frame numbers span"));
  }
  fs::remove_all(trial);
}

TEST_CASE("the Pose2Sim demo trial reads into 4 calibrated cameras x 100 frames x 25 keypoints", "[openpose][trial][shared]") {
  MBK_REQUIRE_SHARED("pose2sim-demo/S00_Calibration/Calib_qualisys.toml");
  const fs::path trial = mbk::test::shared_path("pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial");
  const mbk::CameraSet cams = mbk::io::read_calibration(mbk::test::shared_path("pose2sim-demo/S00_Calibration/Calib_qualisys.toml"));
  const mbk::io::pose_trial t = mbk::io::read_pose_trial(trial, cams);
  CHECK(t.pose_folder.filename() == "pose-associated");
  CHECK(t.matching == mbk::io::camera_match_rule::normalized);  // cam01_json <-> cam_01
  CHECK(t.notes.empty());
  const auto& kp = t.keypoints;
  CHECK(kp.camera_names() == cams.names());
  CHECK(kp.frames() == 100);
  CHECK(kp.keypoints() == 25);
  CHECK(t.first_frame == 0);
  // Each value is the one in the JSON file (the reader neither reorders nor converts).
  for (int c = 0; c < 4; ++c) {
    for (int f : {0, 5, 99}) {
      char name[64];
      std::snprintf(name, sizeof name, "cam%02d_json/cam%02d.%04d.json", c + 1, c + 1, f);
      const auto direct = mbk::io::read_openpose(t.pose_folder / name, mbk::body_25b);
      REQUIRE(direct.people() >= 1);
      CHECK(std::equal(direct.person(0).begin(), direct.person(0).end(), kp.frame(c, f).data()));
    }
  }
  CHECK(kp.at(1, 5, 0).x() == 563.089);  // cam02.0005.json starts with 563.089, 473.699, 0.648743
  CHECK(kp.at(1, 5, 0).z() == 0.648743);
  // Raw detections: person 0 of pose/cam01_json/cam01.0000.json starts with 505.232, 431.63.
  mbk::io::pose_trial_options raw;
  raw.source = mbk::io::pose_source::raw;
  const auto r = mbk::io::read_pose_trial(trial, cams, raw);
  CHECK(r.keypoints.at(0, 0, 0).x() == 505.232);
  CHECK(r.keypoints.at(0, 0, 0).y() == 431.63);
}

TEST_CASE("mask trials: camera folders matched as pose folders, files by frame number, bad files named",
          "[openpose][trial][masks]") {
  const fs::path trial = mbk::test::temp_dir("masks");
  const auto cams = cameras_named({"cam_02", "cam_01"});
  CHECK_FALSE(mbk::io::find_mask_trial(trial, cams).has_value());  // no masks/: the pipeline's prior
  mbk::gray_image m(4, 3);
  m(1, 2) = 255;
  for (int c = 1; c <= 2; ++c)
    for (int f = 5; f < 8; ++f) {
      if (c == 2 && f == 6) continue;
      char name[64];
      std::snprintf(name, sizeof name, "masks/cam%02d/cam%02d_%012d.png", c, c, f);
      fs::create_directories((trial / name).parent_path());
      mbk::io::write_png(trial / name, m);
    }
  write_text(trial / "masks/cam01/notes.txt", "not a mask");
  const auto t = mbk::io::find_mask_trial(trial, cams);
  REQUIRE(t.has_value());
  REQUIRE(t->cameras() == 2);
  CHECK(t->file(0, 5).filename() == "cam02_000000000005.png");  // calibration order
  CHECK(t->has(1, 6));
  CHECK_FALSE(t->has(0, 6));
  CHECK_FALSE(t->has(0, 4));
  CHECK(t->read(1, 7) == m);
  CHECK_THROWS_AS(t->read(0, 6), mbk::invalid_argument);
  // A corrupt PNG: parse_error naming the file.
  write_text(trial / "masks/cam02/cam02_000000000007.png", "\x89PNG\r\n\x1a\nbroken");
  try {
    (void)t->read(0, 7);
    FAIL("expected a parse_error");
  } catch (const mbk::parse_error& e) {
    CHECK(std::string(e.what()).find("cam02_000000000007.png") != std::string::npos);
  }
  // A camera without a folder: parse_error naming the camera.
  const auto three = cameras_named({"cam_01", "cam_02", "cam_03"});
  try {
    (void)mbk::io::find_mask_trial(trial, three);
    FAIL("expected a parse_error");
  } catch (const mbk::parse_error& e) {
    CHECK(std::string(e.what()).find("cam_03") != std::string::npos);
  }
  // Two files of one frame: parse_error.
  mbk::io::write_png(trial / "masks/cam01/cam01_b_000000000005.png", m);
  CHECK_THROWS_AS(mbk::io::find_mask_trial(trial, cams), mbk::parse_error);
}
