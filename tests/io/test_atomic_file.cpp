// Atomic writes: a failed write never touches the destination nor leaves a temporary file.
// Reading: folder_reader and batch_file_reader (io_uring or plain system calls) give exact bytes.
#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/io/atomic_file.hpp"
#include "mbk/io/batch_file_reader.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {
std::size_t count_entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST_CASE("write_file_atomically replaces the file and leaves nothing else", "[io][atomic]") {
  const fs::path dir = mbk::test::temp_dir("atomic");
  const fs::path f = dir / "out.txt";
  mbk::io::write_file_atomically(f, "first");
  mbk::io::write_file_atomically(f, "second");
  CHECK(mbk::io::read_file(f) == "second");
  CHECK(count_entries(dir) == 1u);
  fs::remove_all(dir);
}

TEST_CASE("write_file_atomically fails cleanly into a missing folder or onto a folder", "[io][atomic]") {
  const fs::path dir = mbk::test::temp_dir("atomic");
  CHECK_THROWS_WITH(mbk::io::write_file_atomically(dir / "nope" / "x.txt", "x"), Catch::Contains("does not exist"));
  fs::create_directory(dir / "sub");
  CHECK_THROWS_AS(mbk::io::write_file_atomically(dir / "sub", "x"), mbk::io_error);
  CHECK(count_entries(dir) == 1u);  // only "sub": no temporary left behind
  fs::remove_all(dir);
}

TEST_CASE("read_file names the file it cannot read", "[io][atomic]") {
  CHECK_THROWS_WITH(mbk::io::read_file("/nonexistent/mbk.toml"), Catch::Contains("/nonexistent/mbk.toml"));
}

TEST_CASE("read_file_bytes maps large files and reads small ones, with the same bytes", "[io][atomic]") {
  const fs::path dir = mbk::test::temp_dir("bytes");
  // Sizes around the mapping threshold, and an empty file.
  for (const std::size_t size : {std::size_t{0}, std::size_t{1}, mbk::io::file_bytes::map_threshold - 1,
                                 mbk::io::file_bytes::map_threshold, 3 * mbk::io::file_bytes::map_threshold + 7}) {
    CAPTURE(size);
    std::string content(size, '\0');
    for (std::size_t i = 0; i < size; ++i) content[i] = static_cast<char>('a' + (i * 7919) % 26);
    const fs::path f = dir / ("f" + std::to_string(size));
    mbk::io::write_file_atomically(f, content);
    mbk::io::file_bytes bytes = mbk::io::read_file_bytes(f);
    CHECK(bytes.mapped() == (size >= mbk::io::file_bytes::map_threshold));
    CHECK(bytes.view() == content);
    mbk::io::file_bytes moved = std::move(bytes);  // the mapping or buffer moves, the text stays valid
    CHECK(moved.view() == content);
    CHECK(bytes.view().empty());
    // Replacing the file (as mbk's writers do, by rename) leaves the mapping of the old one intact.
    mbk::io::write_file_atomically(f, "replaced");
    CHECK(moved.view() == content);
  }
  fs::remove_all(dir);
}

TEST_CASE("read_file_bytes reads what is not a regular file to its end, and refuses folders", "[io][atomic]") {
  const std::string status = mbk::io::read_file("/proc/self/status");  // st_size 0, content not empty
  CHECK_THAT(status, Catch::Contains("Name:"));
  CHECK_THROWS_WITH(mbk::io::read_file_bytes("/tmp"), Catch::Contains("is a directory"));
}

TEST_CASE("atomic_file_writer: pieces appear only at commit, an abandoned write leaves the old file", "[io][atomic]") {
  const fs::path dir = mbk::test::temp_dir("atomic");
  const fs::path f = dir / "out.txt";
  mbk::io::write_file_atomically(f, "old");
  {
    mbk::io::atomic_file_writer w(f);
    w.write("new ");
    w.write("content");
    CHECK(mbk::io::read_file(f) == "old");  // not yet committed
    CHECK(count_entries(dir) == 2u);        // the file and the temporary
    w.commit();
  }
  CHECK(mbk::io::read_file(f) == "new content");
  CHECK(count_entries(dir) == 1u);
  try {
    mbk::io::atomic_file_writer w(f);
    w.write("half of a file");
    throw std::runtime_error("interrupted");  // e.g. a formatter throwing midway
  } catch (const std::runtime_error&) {
  }
  CHECK(mbk::io::read_file(f) == "new content");
  CHECK(count_entries(dir) == 1u);  // the temporary is gone
  fs::remove_all(dir);
}

TEST_CASE("folder_reader reads files by name and names the one it cannot read", "[io][atomic]") {
  const fs::path dir = mbk::test::temp_dir("folder");
  mbk::io::write_file_atomically(dir / "a.json", std::string(100000, 'a'));  // grows the buffer
  mbk::io::write_file_atomically(dir / "b.json", "b");
  fs::create_directory(dir / "c.json");
  mbk::io::folder_reader r(dir);
  CHECK(r.read("a.json") == std::string(100000, 'a'));
  CHECK(r.read("b.json") == "b");  // the buffer is reused: only what this file holds
  CHECK(r.read("a.json").size() == 100000u);
  CHECK_THROWS_WITH(r.read("missing.json"), Catch::Contains((dir / "missing.json").string()));
  CHECK_THROWS_WITH(r.read("c.json"), Catch::Contains("is a directory"));
  CHECK_THROWS_AS(mbk::io::folder_reader(dir / "nope"), mbk::io_error);
  fs::remove_all(dir);
}

TEST_CASE("unsynced atomic writes replace the file whole, like synced ones", "[io][atomic]") {
  // durability only decides whether commit() waits for the disk: the visible result is the same.
  const fs::path dir = mbk::test::temp_dir("unsynced");
  mbk::io::write_file_atomically(dir / "f.txt", "first", mbk::io::durability::unsynced);
  mbk::io::write_file_atomically(dir / "f.txt", std::string(70000, 'x'), mbk::io::durability::unsynced);
  CHECK(mbk::io::read_file(dir / "f.txt") == std::string(70000, 'x'));
  CHECK(count_entries(dir) == 1u);
  {
    mbk::io::atomic_file_writer w(dir / "g.txt", mbk::io::durability::unsynced);
    w.write("never committed");
  }
  CHECK(!fs::exists(dir / "g.txt"));
  CHECK(count_entries(dir) == 1u);
  fs::remove_all(dir);
}

TEST_CASE("batch_file_reader gives every file's exact bytes in order, through io_uring or not", "[io][batch]") {
  // Random folders: more files than one batch, sizes from 0 to past a slot's buffer (the plain
  // path re-reads those), exactly one buffer long. Both modes must give the written bytes.
  const auto seed = GENERATE(take(6, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const fs::path dir = mbk::test::temp_dir("batch");
  const std::size_t slot = mbk::io::batch_file_reader::slot_bytes;
  const std::size_t count = std::uniform_int_distribution<std::size_t>(1, 3 * mbk::io::batch_file_reader::batch_files)(rng);
  std::vector<std::string> names, contents;
  for (std::size_t i = 0; i < count; ++i) {
    const int kind = std::uniform_int_distribution<int>(0, 9)(rng);
    const std::size_t size = kind == 0   ? 0
                             : kind == 1 ? slot
                             : kind == 2 ? slot + std::uniform_int_distribution<std::size_t>(1, 3 * slot)(rng)
                                         : std::uniform_int_distribution<std::size_t>(1, 4000)(rng);
    std::string text(size, '\0');
    for (auto& ch : text) ch = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    names.push_back("f" + std::to_string(i) + ".json");
    contents.push_back(text);
    mbk::io::write_file_atomically(dir / names.back(), text);
  }
  for (const auto mode : {mbk::io::batch_io::automatic, mbk::io::batch_io::syscalls}) {
    mbk::io::batch_file_reader reader(mode);
    std::size_t next = 0, wrong = 0;
    reader.read_folder(dir, names, [&](std::size_t i, std::string_view bytes) {
      wrong += i != next++ || bytes != contents[i];
    });
    CHECK(next == count);
    CHECK(wrong == 0u);
    if (mode == mbk::io::batch_io::syscalls) CHECK(!reader.uses_io_uring());
  }
  fs::remove_all(dir);
}

TEST_CASE("batch_file_reader names the file it cannot read, and propagates what visit throws", "[io][batch]") {
  const fs::path dir = mbk::test::temp_dir("batch_bad");
  mbk::io::write_file_atomically(dir / "a.json", "a");
  fs::create_directory(dir / "d.json");
  for (const auto mode : {mbk::io::batch_io::automatic, mbk::io::batch_io::syscalls}) {
    mbk::io::batch_file_reader reader(mode);
    auto ignore = [](std::size_t, std::string_view) {};
    const std::vector<std::string> missing = {"a.json", "missing.json"}, folder = {"a.json", "d.json"};
    CHECK_THROWS_WITH(reader.read_folder(dir, missing, ignore),
                      Catch::Contains((dir / "missing.json").string()) && Catch::Contains("cannot open"));
    CHECK_THROWS_WITH(reader.read_folder(dir, folder, ignore), Catch::Contains("is a directory"));
    CHECK_THROWS_AS(reader.read_folder(dir / "nope", missing, ignore), mbk::io_error);
    const std::vector<std::string> one = {"a.json"};
    CHECK_THROWS_AS(reader.read_folder(dir, one, [](std::size_t, std::string_view) { throw std::logic_error("x"); }),
                    std::logic_error);
    // The reader is still usable after errors.
    std::string got;
    reader.read_folder(dir, one, [&](std::size_t, std::string_view b) { got = b; });
    CHECK(got == "a");
  }
  fs::remove_all(dir);
}
