#include "core/common/files.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/common/errors.h"

namespace fs = std::filesystem;

namespace densereward {

std::string shipped_file(const std::string& relative) {
  std::vector<fs::path> tried;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&shipped_file), &info) != 0 && info.dli_fname != nullptr)
    tried.push_back(fs::path(info.dli_fname).parent_path() / ".." / "share" / "densereward" / relative);
  tried.push_back(fs::path(DENSEREWARD_SOURCE_DIR) / relative);
  for (const fs::path& p : tried) {
    std::error_code ec;
    if (fs::exists(p, ec)) return fs::weakly_canonical(p, ec).string();
  }
  return "";
}

std::string sha256_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunError("cannot read '" + path + "' to take its digest");
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    EVP_DigestUpdate(ctx, buf.data(), static_cast<size_t>(in.gcount()));
  }
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_DigestFinal_ex(ctx, md, &n);
  EVP_MD_CTX_free(ctx);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < n; ++i) {
    out += hex[md[i] >> 4];
    out += hex[md[i] & 15];
  }
  return out;
}

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw RunError("cannot open '" + path + "' to flush it to disk");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw RunError("cannot flush '" + path + "' to disk (is the disk full?)");
}

void write_bytes_durable(const std::string& path, const void* data, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError("cannot write '" + path + "': " + std::strerror(errno));
  struct stat st {};
  const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);  // only a file of ours is removed on failure
  const auto* p = static_cast<const char*>(data);
  int error = 0;
  for (std::size_t done = 0; done < size && error == 0;) {
    const ssize_t n = ::write(fd, p + done, size - done);
    if (n > 0) done += static_cast<std::size_t>(n);
    else if (n < 0 && errno != EINTR) error = errno;
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    if (regular) ::unlink(path.c_str());
    throw RunError("cannot write '" + path + "': " + std::strerror(error) + (error == ENOSPC ? " (the disk is full)" : ""));
  }
}

void write_file_atomic(const std::string& path, const std::string& text, bool durable) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw RunError("cannot write '" + path + "' (is the disk full?)");
    }
  }
  if (durable) sync_file(tmp);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw RunError("cannot write '" + path + "': " + ec.message());
}

void link_or_copy(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::remove(to, ec);
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw RunError("cannot copy '" + from + "' to '" + to + "': " + ec.message());
}

bool write_all(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

double resident_mb(int pid) {
  std::ifstream in(pid == 0 ? std::string("/proc/self/statm") : "/proc/" + std::to_string(pid) + "/statm");
  long size = 0, resident = 0;
  in >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

std::string signal_name(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

void reserve_room(const std::string& path, std::uintmax_t bytes, const std::string& what) {
  const std::string room = path + ".room";
  const int fd = ::open(room.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError("cannot write " + what + ": " + std::strerror(errno));
  const int r = ::fallocate(fd, 0, 0, static_cast<off_t>(bytes));
  const int e = errno;
  ::close(fd);
  ::unlink(room.c_str());
  if (r != 0 && e != EOPNOTSUPP && e != ENOSYS)
    throw RunError("cannot write " + what + ": no room for its " + std::to_string((bytes + (1u << 20) - 1) >> 20) +
                   " MB (" + std::strerror(e) + "; is the disk full?)");
}

}  // namespace densereward
