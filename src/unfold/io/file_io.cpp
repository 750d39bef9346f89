// Whole-file reading with transparent .gz (zlib) / .xz (liblzma) decompression, and atomic
// writing (temp file in the same folder + rename) with compression on .gz/.xz.
#include <fcntl.h>
#include <sys/stat.h>
#include <lzma.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/mesh_io.hpp"

namespace unfold::io {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) { return std::strerror(e); }

std::string lower_first(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

std::string read_raw(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(name, "cannot open file (it is a directory)");
  // A device never ends (/dev/zero, /dev/urandom) or is a terminal: no mesh comes from one.
  // Pipes and FIFOs (process substitution) are read as files are.
  if (fs::is_character_file(path, ec) || fs::is_block_file(path, ec))
    throw Error(name, "cannot read a device file (it never ends or is a terminal)");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(name, "cannot open file (" + lower_first(errno_text(errno)) + ")");
  std::string data;
  const auto size = fs::file_size(path, ec);
  if (!ec) data.reserve(static_cast<std::size_t>(size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw Error(name, "cannot read file (" + lower_first(errno_text(e)) + ")");
    }
    data.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return data;
}

// Gives zlib its next input chunk (at most max_chunk bytes) once it has used the last one.
void feed_input(z_stream& zs, const char*& next_in, std::size_t& left_in, std::size_t max_chunk) {
  if (zs.avail_in != 0 || left_in == 0) return;
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(next_in));
  zs.avail_in = static_cast<uInt>(std::min(left_in, max_chunk));
  next_in += zs.avail_in;
  left_in -= zs.avail_in;
}

}  // namespace

// zlib counts bytes in 32-bit uInt: both directions feed it at most max_chunk bytes of input and
// output at a time, so files of 4 GiB or more are neither cut short nor called truncated.
std::string detail::gunzip(std::string_view in, const std::string& name, std::size_t max_chunk) {
  std::string out;
  out.resize(std::max<std::size_t>(in.size() * 4, 1 << 16));
  z_stream zs{};
  // 15 + 32: zlib or gzip header, detected automatically.
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw Error(name, "cannot initialise zlib");
  const char* next_in = in.data();
  std::size_t left_in = in.size();  // not yet given to zlib
  std::size_t produced = 0;
  bool later_member = false;  // past the first gzip member
  for (;;) {
    feed_input(zs, next_in, left_in, max_chunk);
    if (produced == out.size()) out.resize(out.size() * 2);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = static_cast<uInt>(std::min(out.size() - produced, max_chunk));
    const uInt before = zs.avail_out;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    produced += before - zs.avail_out;
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0 && left_in == 0) break;
      // Another gzip member follows (concatenated .gz files), unless it is only zero padding.
      const char* rest = zs.avail_in > 0 ? reinterpret_cast<const char*>(zs.next_in) : next_in;
      const char* rest_end = in.data() + in.size();
      if (std::all_of(rest, rest_end, [](char c) { return c == 0; })) break;
      inflateReset(&zs);
      later_member = true;
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0 && left_in > 0) continue;  // needs the next input chunk
    if (rc == Z_BUF_ERROR && zs.avail_in == 0) {
      inflateEnd(&zs);
      throw Error(name, "corrupt gzip data (truncated file)");
    }
    if (rc == Z_BUF_ERROR && zs.avail_out == 0) continue;  // needs more output space
    const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
    // Bytes after a complete stream that do not start another one: name them as such (gzip(1)
    // ignores them with a warning; "incorrect header check" sent users looking at the start).
    const bool trailing = later_member && zs.total_out == 0 && rc == Z_DATA_ERROR;
    inflateEnd(&zs);
    if (trailing) throw Error(name, "corrupt gzip data (bytes after the end of the compressed stream are not gzip data)");
    // zlib's "incorrect header check" at the very start: the file is not compressed at all.
    if (!later_member && zs.total_out == 0 && rc == Z_DATA_ERROR && msg == "incorrect header check")
      throw Error(name, "not gzip data (the file does not start with a gzip or zlib header)");
    throw Error(name, "corrupt gzip data (" + msg + ")");
  }
  inflateEnd(&zs);
  out.resize(produced);
  return out;
}

std::string detail::gzip(std::string_view in, const std::string& name, std::size_t max_chunk) {
  z_stream zs{};
  // 15 + 16: gzip wrapper.
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error(name, "cannot initialise zlib");
  std::string out;
  out.resize(deflateBound(&zs, static_cast<uLong>(in.size())) + 64);
  const char* next_in = in.data();
  std::size_t left_in = in.size();
  std::size_t produced = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    feed_input(zs, next_in, left_in, max_chunk);
    if (produced == out.size()) out.resize(out.size() + std::max<std::size_t>(out.size() / 2, 1 << 16));
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = static_cast<uInt>(std::min(out.size() - produced, max_chunk));
    const uInt before = zs.avail_out;
    rc = deflate(&zs, left_in == 0 ? Z_FINISH : Z_NO_FLUSH);
    produced += before - zs.avail_out;
    if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) break;
  }
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw Error(name, "gzip compression failed (error " + std::to_string(rc) + ")");
  out.resize(produced);
  return out;
}

namespace {

std::string lzma_error_text(lzma_ret rc) {
  switch (rc) {
    case LZMA_FORMAT_ERROR: return "not in xz format";
    case LZMA_DATA_ERROR: return "compressed data is corrupt";
    case LZMA_BUF_ERROR: return "truncated file";
    case LZMA_MEM_ERROR: return "out of memory";
    case LZMA_MEMLIMIT_ERROR: return "memory limit reached";
    case LZMA_OPTIONS_ERROR: return "unsupported options";
    case LZMA_UNSUPPORTED_CHECK: return "unsupported integrity check";
    default: return "liblzma error " + std::to_string(static_cast<int>(rc));
  }
}

std::string unxz(const std::string& in, const std::string& name) {
  lzma_stream zs = LZMA_STREAM_INIT;
  lzma_ret rc = lzma_stream_decoder(&zs, UINT64_MAX, LZMA_CONCATENATED);
  if (rc != LZMA_OK) throw Error(name, "cannot initialise liblzma (" + lzma_error_text(rc) + ")");
  std::string out;
  out.resize(std::max<std::size_t>(in.size() * 6, 1 << 16));
  zs.next_in = reinterpret_cast<const uint8_t*>(in.data());
  zs.avail_in = in.size();
  std::size_t produced = 0;
  for (;;) {
    if (produced == out.size()) out.resize(out.size() * 2);
    zs.next_out = reinterpret_cast<uint8_t*>(out.data() + produced);
    zs.avail_out = out.size() - produced;
    const std::size_t before = zs.avail_out;
    rc = lzma_code(&zs, LZMA_FINISH);
    produced += before - zs.avail_out;
    if (rc == LZMA_STREAM_END) break;
    if (rc == LZMA_OK) continue;
    if (rc == LZMA_BUF_ERROR && zs.avail_out == 0) continue;
    lzma_end(&zs);
    throw Error(name, "corrupt xz data (" + lzma_error_text(rc) + ")");
  }
  lzma_end(&zs);
  out.resize(produced);
  return out;
}

std::string xz(std::string_view in, const std::string& name) {
  std::string out;
  out.resize(lzma_stream_buffer_bound(in.size()));
  std::size_t pos = 0;
  const lzma_ret rc = lzma_easy_buffer_encode(6, LZMA_CHECK_CRC64, nullptr, reinterpret_cast<const uint8_t*>(in.data()),
                                              in.size(), reinterpret_cast<uint8_t*>(out.data()), &pos, out.size());
  if (rc != LZMA_OK) throw Error(name, "xz compression failed (" + lzma_error_text(rc) + ")");
  out.resize(pos);
  return out;
}

/// Writes all of bytes to fd; 0 or the errno of the failed write.
int write_all(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, std::min<std::size_t>(left, 1 << 30));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

/// Bytes of the target's name that a temp file's name keeps: with ".tmp.PID.N" around them they
/// stay below NAME_MAX (255).
constexpr std::size_t kTempNameStem = 200;

/// Writes bytes to a fresh temp file next to target; returns its path. Throws (leaving nothing
/// behind) on failure.
// A fresh name beside `target` for a file of its own: hidden, ".NAME.KIND.PID.N", NAME cut to
// kTempNameStem bytes so that the name fits the file system's limit whenever the target's does
// (it failed after the work for names near 255 bytes, which check_output_path had let through).
fs::path sibling_name(const fs::path& target, const char* kind) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string stem = target.filename().string();
  if (stem.size() > kTempNameStem) {
    stem.resize(kTempNameStem);
    // Not inside a UTF-8 character (file systems that check names refuse a broken one).
    while (!stem.empty() && (static_cast<unsigned char>(stem.back()) & 0xC0) == 0x80) stem.pop_back();
    if (!stem.empty() && (static_cast<unsigned char>(stem.back()) & 0x80) != 0) stem.pop_back();
  }
  return dir / ("." + stem + "." + kind + "." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1)));
}

fs::path write_temp(const fs::path& target, std::string_view bytes) {
  const std::string name = target.string();
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = sibling_name(target, "tmp");
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) throw Error(name, "cannot create file (" + lower_first(errno_text(errno)) + ")");
  // A file replaced keeps its permissions (a private 0600 file became 0644 through the rename)
  // and, where the process may set it, its owner. (Other hard links to it keep the old content:
  // a rename gives the name a new file, which is what makes the write atomic.)
  struct stat old {};
  if (::stat(target.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
    // Its mode only with its owner and group: another user's group bits would apply to this
    // user's group. Where the owner cannot be kept, the file is this user's, as any new file.
    if (::fchown(fd, old.st_uid, old.st_gid) == 0) {
      if (::fchmod(fd, old.st_mode & 07777) != 0) {
        // A file system without permissions (vfat): nothing to keep.
      }
    }
  }
  int err = write_all(fd, bytes);
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw Error(name, "cannot write file (" + lower_first(errno_text(err)) + ")");
  }
  return tmp;
}

/// The file type bits (S_IFMT) of what `path` names, symlinks followed; 0 when nothing is there.
mode_t file_type(const fs::path& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? (st.st_mode & S_IFMT) : 0;
}

/// A character device (/dev/null, a terminal), a FIFO or a socket. Such targets are written
/// straight through: a rename would replace the device, or the link to it, with a plain file.
bool is_special(mode_t type) { return type != 0 && type != S_IFREG && type != S_IFDIR; }

/// Where the bytes for `path` end up: a symlink's final target (so the link stays a link),
/// otherwise `path` itself.
fs::path final_target(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
  const fs::path resolved = fs::weakly_canonical(path, ec);
  return ec ? path : resolved;
}

/// Writes bytes straight into an existing special file (no temp file, no rename).
void write_through(const fs::path& path, std::string_view bytes) {
  const std::string name = path.string();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw Error(name, "cannot open file for writing (" + lower_first(errno_text(errno)) + ")");
  const int err = write_all(fd, bytes);
  ::close(fd);
  if (err != 0) throw Error(name, "cannot write file (" + lower_first(errno_text(err)) + ")");
}

std::string maybe_compress(const fs::path& path, std::string_view bytes) {
  const std::string comp = detail::compression_suffix(path);
  if (comp == ".gz") return detail::gzip(bytes, path.string());
  if (comp == ".xz") return xz(bytes, path.string());
  return std::string(bytes);
}

}  // namespace

std::string detail::compression_suffix(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return (ext == ".gz" || ext == ".xz") ? ext : std::string();
}

std::string read_file_bytes(const fs::path& path) {
  std::string raw = read_raw(path);
  const std::string comp = detail::compression_suffix(path);
  if (comp == ".gz") return detail::gunzip(raw, path.string());
  if (comp == ".xz") return unxz(raw, path.string());
  return raw;
}

void write_files_atomic(const std::vector<std::pair<fs::path, std::string>>& files) {
  std::vector<fs::path> temps;
  std::vector<fs::path> created;  // renamed into place where no file was before
  std::vector<fs::path> targets;  // the regular files renamed onto (symlinks resolved); empty = special
  std::vector<std::pair<fs::path, fs::path>> kept;  // (hard link to a replaced file's old content, its name)
  try {
    std::vector<fs::path> paths;
    for (const auto& file : files) {
      check_output_path(file.first);  // before any temp is written
      paths.push_back(file.first);
    }
    check_distinct_outputs(paths);
    for (const auto& [path, bytes] : files) {
      const bool special = is_special(file_type(path));
      targets.push_back(special ? fs::path() : final_target(path));
      temps.push_back(special ? fs::path() : write_temp(targets.back(), maybe_compress(path, bytes)));
    }
    // Each rename is atomic. With several files, a file about to be replaced first gets a hard
    // link to its old content, so that a later failure (a rename, or the write into a special
    // file) can put every earlier file back: files that did not exist are removed again, replaced
    // ones get their old content. Special files (a device, a FIFO) are written last, straight
    // through: what went into them cannot be taken back.
    const bool several = files.size() > 1;
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (targets[i].empty()) continue;
      std::error_code ec;
      const bool existed = fs::exists(targets[i], ec);
      if (existed && several) {
        fs::path link;
        int err = EEXIST;
        for (int attempt = 0; attempt < 100 && err == EEXIST; ++attempt) {
          link = sibling_name(targets[i], "old");
          err = ::link(targets[i].c_str(), link.c_str()) == 0 ? 0 : errno;
        }
        // Where no hard link can be made (a file system without them, another user's file under
        // protected_hardlinks) the file is replaced as a single write would: only its own rename
        // is atomic.
        if (err == 0) kept.emplace_back(link, targets[i]);
      }
      if (::rename(temps[i].c_str(), targets[i].c_str()) != 0) {
        const int err = errno;
        // This file is unchanged, and its link is another name of it: renaming the link back
        // onto it would do nothing (POSIX) and leave the link behind.
        if (!kept.empty() && kept.back().second == targets[i]) {
          ::unlink(kept.back().first.c_str());
          kept.pop_back();
        }
        throw Error(files[i].first.string(), "cannot create file (" + lower_first(errno_text(err)) + ")");
      }
      temps[i].clear();
      if (!existed) created.push_back(targets[i]);
    }
    for (std::size_t i = 0; i < files.size(); ++i)
      if (targets[i].empty()) write_through(files[i].first, maybe_compress(files[i].first, files[i].second));
    for (const auto& [link, target] : kept) ::unlink(link.c_str());
  } catch (...) {
    for (const fs::path& t : temps)
      if (!t.empty()) ::unlink(t.c_str());
    for (const fs::path& c : created) ::unlink(c.c_str());
    for (const auto& [link, target] : kept) ::rename(link.c_str(), target.c_str());
    throw;
  }
}

void write_file_atomic(const fs::path& path, std::string_view bytes) { write_files_atomic({{path, std::string(bytes)}}); }

void check_output_path(const fs::path& path) {
  const std::string name = path.string();
  auto fail = [&](const std::string& why) { throw Error(name, "cannot create file (" + why + ")"); };
  if (path.filename().empty()) fail("no file name");
  if (path.filename().string().size() > NAME_MAX) fail(lower_first(errno_text(ENAMETOOLONG)));
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail("it is a directory");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) fail(lower_first(errno_text(ENOENT)));
  if (!fs::is_directory(st)) fail(lower_first(errno_text(ENOTDIR)));
  if (::access(dir.c_str(), W_OK | X_OK) != 0) fail(lower_first(errno_text(errno)));
  if (const mode_t type = file_type(path); is_special(type)) {  // written straight through
    // Opening a FIFO to probe it would hand its reader an end of file; a device is probed.
    if (type == S_IFIFO) return;
    const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) fail(lower_first(errno_text(errno)));
    ::close(fd);
    return;
  }
  // access() says yes to root everywhere, also where no file can be made (/proc, a read-only
  // mount): create and remove a probe where the temp file will go, so such a path fails here,
  // before the command's work and before any of its other outputs is written.
  const fs::path target = final_target(path);
  const fs::path target_dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path probe = target_dir / (".unfold-probe." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno != EEXIST) fail(lower_first(errno_text(errno)));
    return;  // another thread of this process probes the same folder right now: it is writable
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void check_distinct_outputs(const std::vector<fs::path>& paths, const std::vector<fs::path>& inputs) {
  for (const fs::path& out : paths) {
    if (is_special(file_type(out))) continue;
    for (const fs::path& in : inputs) {
      std::error_code ec;
      if (fs::equivalent(out, in, ec))
        throw Error(out.string(), "cannot write an output over an input of this command (" + in.string() + ")");
    }
  }
  std::vector<std::pair<fs::path, std::size_t>> resolved;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(paths[i], ec).lexically_normal();
    fs::path r = fs::weakly_canonical(absolute, ec);
    resolved.emplace_back(ec ? absolute : r, i);
  }
  for (std::size_t a = 0; a < resolved.size(); ++a)
    for (std::size_t b = a + 1; b < resolved.size(); ++b)
      if (resolved[a].first == resolved[b].first)
        throw Error(paths[resolved[b].second].string(),
                    "cannot write two outputs to one file (" + paths[resolved[a].second].string() + " is the other)");
}

void check_output_folder(const fs::path& dir, const std::vector<std::string>& files) {
  const std::string name = dir.string();
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(dir, ec)) && !fs::exists(dir, ec))
    throw Error(name, "cannot create folder (a broken symbolic link of that name is in the way)");
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw Error(name, "cannot create folder (a file of that name is in the way)");
    for (const std::string& f : files) check_output_path(dir / f);
    return;
  }
  // The nearest existing ancestor is where the first missing folder would be made: it must be a
  // folder that takes one (a probe folder is made and removed: root passes access() also on a
  // read-only mount).
  fs::path ancestor = fs::absolute(dir, ec).lexically_normal().parent_path();
  while (ancestor.has_relative_path() && !fs::exists(ancestor, ec)) ancestor = ancestor.parent_path();
  if (!fs::is_directory(ancestor, ec))
    throw Error(name, "cannot create folder (" + ancestor.string() + " is not a folder)");
  const fs::path probe = ancestor / (".unfold-probe." + std::to_string(::getpid()));
  if (::mkdir(probe.c_str(), 0700) != 0) {
    if (errno == EEXIST) return;  // another thread of this process probes the same folder right now
    throw Error(name, "cannot create folder (" + lower_first(errno_text(errno)) + ")");
  }
  ::rmdir(probe.c_str());
}

void create_output_folder(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(dir.string(), "cannot create folder (a file of that name is in the way)");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string(), "cannot create folder (" + lower_first(ec.message()) + ")");
}

}  // namespace unfold::io
