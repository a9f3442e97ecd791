#pragma once
// Atomic file output and whole-file input.
//
// Every mbk writer goes through write_file_atomically() or atomic_file_writer (for output written
// in pieces): the content is written to a temporary file in the destination folder, flushed to
// disk, then renamed over the destination. rename(2) within one file system is atomic, so a
// reader (or a crash, or a full disk) never sees a truncated output, and a failed run leaves any
// previous file untouched.

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mbk/core/error.hpp"

namespace mbk::io {

/// A file's bytes: a read-only mapping of the file for large regular files, otherwise a buffer
/// that was not zero-filled first. Inputs of tens of MB are parsed in place; reading them into
/// fresh memory costs a page fault per 4 KiB page touched by read(2) (on this project's VMs that
/// is most of the time of reading a 38 MB TRC file), while MAP_POPULATE maps the page-cache pages
/// in one call. A mapped file must not be truncated while it is read (SIGBUS); mbk's writers
/// replace files by rename(2), which leaves an open mapping of the old file intact.
class file_bytes {
 public:
  /// Files at least this large are mapped rather than read.
  static constexpr std::size_t map_threshold = std::size_t{1} << 20;

  file_bytes() = default;
  /// The first `size` bytes of `buffer`.
  file_bytes(std::unique_ptr<char[]> buffer, std::size_t size) noexcept : buffer_(std::move(buffer)), size_(size) {}
  /// Takes ownership of a mapping of `size` bytes made by mmap(2) (unmapped on destruction).
  [[nodiscard]] static file_bytes adopt_mapping(char* mapping, std::size_t size) noexcept {
    file_bytes out;
    out.mapped_ = mapping;
    out.size_ = size;
    return out;
  }
  file_bytes(const file_bytes&) = delete;
  file_bytes& operator=(const file_bytes&) = delete;
  file_bytes(file_bytes&& o) noexcept
      : buffer_(std::move(o.buffer_)), mapped_(std::exchange(o.mapped_, nullptr)), size_(std::exchange(o.size_, 0)) {}
  file_bytes& operator=(file_bytes&& o) noexcept {
    if (this != &o) {
      unmap();
      buffer_ = std::move(o.buffer_);
      mapped_ = std::exchange(o.mapped_, nullptr);
      size_ = std::exchange(o.size_, 0);
    }
    return *this;
  }
  ~file_bytes() { unmap(); }

  [[nodiscard]] std::string_view view() const noexcept { return {mapped_ ? mapped_ : buffer_.get(), size_}; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool mapped() const noexcept { return mapped_ != nullptr; }

 private:
  void unmap() noexcept {
    if (mapped_) ::munmap(mapped_, size_);
    mapped_ = nullptr;
  }

  std::unique_ptr<char[]> buffer_;
  char* mapped_ = nullptr;
  std::size_t size_ = 0;
};

/// Reads a whole file. Throws mbk::io_error naming the file when it cannot be read. A regular file
/// of at least file_bytes::map_threshold bytes is mapped (one open, fstat, mmap, close); a smaller
/// one costs one open, fstat, read and close, with the buffer sized from fstat (the file as it was
/// when opened); anything else (a pipe, /proc) is read until its end.
[[nodiscard]] inline file_bytes read_file_bytes(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw io_error(path.string() + ": cannot open for reading: " + std::strerror(errno));
  auto fail = [&](const char* what, int err) {
    ::close(fd);
    throw io_error(path.string() + ": " + what + (err ? std::string(": ") + std::strerror(err) : std::string()));
  };
  struct ::stat st {};
  if (::fstat(fd, &st) != 0) fail("cannot read", errno);
  if (S_ISDIR(st.st_mode)) fail("is a directory, expected a file", 0);
  const bool sized = S_ISREG(st.st_mode) && st.st_size > 0;
  if (sized && static_cast<std::size_t>(st.st_size) >= file_bytes::map_threshold) {
    const auto size = static_cast<std::size_t>(st.st_size);
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (m != MAP_FAILED) {
      ::close(fd);
      return file_bytes::adopt_mapping(static_cast<char*>(m), size);
    }  // a file system without mmap: read it below
  }
  std::size_t capacity = sized ? static_cast<std::size_t>(st.st_size) : std::size_t{1} << 16;
  auto buffer = std::make_unique_for_overwrite<char[]>(capacity);
  std::size_t size = 0;
  for (;;) {
    if (size == capacity) {
      if (sized) break;
      auto bigger = std::make_unique_for_overwrite<char[]>(capacity * 2);
      std::memcpy(bigger.get(), buffer.get(), size);
      buffer = std::move(bigger);
      capacity *= 2;
    }
    const ssize_t n = ::read(fd, buffer.get() + size, capacity - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("read error", errno);
    }
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return {std::move(buffer), size};
}

/// Reads many files of one folder, each by its name relative to the folder (opened once, so the
/// kernel does not walk the whole path per file), into one buffer that keeps its capacity (no
/// allocation per file). For trials of thousands of small files.
class folder_reader {
 public:
  explicit folder_reader(std::filesystem::path dir) : dir_(std::move(dir)) {
    dirfd_ = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirfd_ < 0) throw io_error(dir_.string() + ": cannot open folder: " + std::strerror(errno));
  }
  folder_reader(const folder_reader&) = delete;
  folder_reader& operator=(const folder_reader&) = delete;
  ~folder_reader() { ::close(dirfd_); }

  /// The bytes of file `name` of the folder, valid until the next read(). mbk::io_error naming
  /// the file when it cannot be read. `regular` says that the folder's listing gave `name` as a
  /// regular file (readdir's d_type, no stat needed): then a read(2) that returns less than it was
  /// asked for is the end of the file, and the read that would return 0 is saved (a quarter of
  /// the system calls of a trial). Linux interrupts a read of a regular file only by a fatal
  /// signal, so such a read is short only at the end of the file.
  [[nodiscard]] std::string_view read(const std::string& name, bool regular = false) {
    const int fd = ::openat(dirfd_, name.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw io_error((dir_ / name).string() + ": cannot open for reading: " + std::strerror(errno));
    std::size_t got = 0;
    for (;;) {
      if (got == buffer_.size()) buffer_.resize(std::max<std::size_t>(buffer_.size() * 2, std::size_t{1} << 16));
      const std::size_t asked = buffer_.size() - got;
      const ssize_t n = ::read(fd, buffer_.data() + got, asked);
      if (n < 0) {
        if (errno == EINTR) continue;
        const int err = errno;
        ::close(fd);
        throw io_error((dir_ / name).string() + (err == EISDIR ? ": is a directory, expected a file" : ": read error: " + std::string(std::strerror(err))));
      }
      if (n == 0) break;
      got += static_cast<std::size_t>(n);
      if (regular && static_cast<std::size_t>(n) < asked) break;
    }
    ::close(fd);
    return {buffer_.data(), got};
  }

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return dir_; }

 private:
  std::filesystem::path dir_;
  int dirfd_ = -1;
  std::string buffer_;
};

/// Reads a whole file into a string (see read_file_bytes).
[[nodiscard]] inline std::string read_file(const std::filesystem::path& path) {
  return std::string(read_file_bytes(path).view());
}

/// What a committed atomic write survives. Either way a reader never sees a truncated or
/// half-written file: the content goes to a temporary file that rename(2) puts in place whole.
enum class durability {
  /// fsync(2) before rename(2) (the default): once commit() returns, the new content survives a
  /// power loss or a kernel crash too.
  synced,
  /// rename(2) without fsync: a run that is killed or fails still leaves the previous file or the
  /// complete new one (the rename happens only after the last write, and rename is atomic), but
  /// after a power loss or kernel crash within the next few seconds (the kernel's writeback
  /// delay) the file may be the previous one, or, on a file system that does not write a
  /// renamed file's data before the rename (ext4 mounted noauto_da_alloc, and others), empty.
  /// For outputs that can be made again; it saves the fsync, which waits for the disk and costs
  /// the writing process the flush of the data (NPY numbers in docs/performance.md).
  unsynced,
};

/// A file written in pieces that appears at its path only when commit() succeeds: the pieces go
/// to a temporary file in the destination folder, which commit() flushes to disk (fsync) and
/// renames over the destination. rename(2) within one file system is atomic, so a reader (or a
/// crash, or a full disk) never sees a truncated output, and a failed or abandoned write (an
/// exception before commit()) removes the temporary and leaves any previous file untouched.
/// With durability::unsynced, commit() skips the fsync (see durability).
class atomic_file_writer {
 public:
  explicit atomic_file_writer(std::filesystem::path path, durability d = durability::synced)
      : path_(std::move(path)), durability_(d) {
    namespace fs = std::filesystem;
    const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw io_error(path_.string() + ": folder " + dir.string() + " does not exist");
    if (fs::is_directory(path_, ec)) throw io_error(path_.string() + ": is a directory, expected a file name");
    static std::atomic<unsigned> counter{0};
    tmp_ = dir / ("." + path_.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                  std::to_string(++counter));
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0)
      throw io_error(path_.string() + ": cannot create a temporary file in " + dir.string() + ": " + std::strerror(errno));
  }
  atomic_file_writer(const atomic_file_writer&) = delete;
  atomic_file_writer& operator=(const atomic_file_writer&) = delete;
  ~atomic_file_writer() { abandon(); }

  /// Appends bytes to the temporary file.
  void write(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("write failed", errno);
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
  }

  /// Flushes the temporary file to disk (unless unsynced) and renames it over the destination.
  void commit() {
    if (durability_ == durability::synced && ::fsync(fd_) != 0) fail("write failed", errno);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("write failed", errno);
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot rename the temporary file into place", errno);
    committed_ = true;
  }

 private:
  void abandon() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  [[noreturn]] void fail(const char* what, int err) {
    abandon();
    committed_ = true;  // nothing left to clean up
    throw io_error(path_.string() + ": " + what + ": " + std::strerror(err));
  }

  std::filesystem::path path_, tmp_;
  durability durability_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Replaces `path` by `content` atomically (atomic_file_writer: temporary file in the same folder,
/// fsync unless unsynced, rename). Throws mbk::io_error naming the file on any failure; the
/// temporary file is removed then.
inline void write_file_atomically(const std::filesystem::path& path, std::string_view content,
                                  durability d = durability::synced) {
  atomic_file_writer out(path, d);
  out.write(content);
  out.commit();
}

}  // namespace mbk::io
